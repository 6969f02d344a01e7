"""Outputs that cannot be half-written or clobbered (issue 13 items 7-8).

The reproducers: a killed run (SIGTERM, SIGKILL) left hidden 0-byte temporary files
in ``figures/``, SIGTERM was not handled, a run killed over an earlier one left the
old ``tables.json`` beside new figures; every command replaced same-named outputs,
including an edited fit and a read-only ``flutter.json``; output folders were named
after the case's ``name``, so two files with one name overwrote each other.
``benchmarks/adversarial.py`` kills runs 20 times at random moments.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from indicial._support import files as _files
from indicial.cli.entry import main

_SCRIPT = Path(sys.executable).with_name("indicial")
COMMAND = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "indicial.cli"]

CASE = """
name = "deck"
rho = 1.25
[section]
m = 3.81
I = 0.037
f_heave = 5.87
f_torsion = 8.30
zeta_heave = 0.0018
zeta_torsion = 0.0028
B = 0.375
[model]
type = "thin_airfoil"
[simulate]
U = 10.0
t_end = 0.5
x0 = { alpha = 0.01 }
"""


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if _files.TMP_MARK in p.name]


# ----------------------------------------------------------------- Batch


def test_a_batch_that_fails_writes_nothing(tmp_path):
    (tmp_path / "a.csv").write_text("old")
    with pytest.raises(RuntimeError), _files.Batch() as batch:
        batch.text(tmp_path / "a.csv", "new")
        batch.text(tmp_path / "b.csv", "new")
        raise RuntimeError("killed while drawing")
    assert (tmp_path / "a.csv").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


def test_sigterm_during_a_commit_waits_for_the_commit(tmp_path):
    """SIGTERM arriving while files are put in place is held until all are in place."""
    from indicial.cli.entry import _signals_as_interrupts

    batch = _files.Batch()
    for n in range(5):
        batch.text(tmp_path / f"f{n}.txt", str(n))
    with pytest.raises(KeyboardInterrupt), _signals_as_interrupts():
        batch.commit(before=lambda: os.kill(os.getpid(), signal.SIGTERM))
        time.sleep(0.2)  # (not reached:) the held signal is delivered when the commit ends
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"f{n}.txt" for n in range(5)]


def test_sweep_removes_only_dead_processes_temporaries(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (tmp_path / "figures").mkdir()
    stale = tmp_path / "figures" / f".fig.png{_files.TMP_MARK}{dead}-abcd"
    live = tmp_path / f".x.csv{_files.TMP_MARK}{os.getpid()}-abcd"
    stale.write_text("")
    live.write_text("")
    assert _files.sweep(tmp_path) == [stale]
    assert live.exists() and not stale.exists()


# ----------------------------------------------------------------- folders and --force


def test_default_folder_is_named_after_the_case_file(tmp_path, monkeypatch, capsys):
    """Two case files with the same 'name' get two folders."""
    monkeypatch.chdir(tmp_path)
    for stem in ("one", "two"):
        (tmp_path / f"{stem}.toml").write_text(CASE)
        assert main(["simulate", f"{stem}.toml"]) == 0
    assert sorted(p.name for p in (tmp_path / "indicial-output").iterdir()) == [
        "simulate-one", "simulate-two"]


def test_default_folder_is_named_by_command_and_case(tmp_path, monkeypatch, capsys):
    """Issue 21 item 21: two commands on one case get two folders (not deck/, deck-2/),
    named <command>-<case file's stem>; a second run of one command moves aside."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "deck.toml").write_text(CASE + "[flutter]\nU_max = 30.0\nn_grid = 20\n")
    assert main(["simulate", "deck.toml"]) == 0
    assert main(["flutter", "deck.toml", "--method", "state-space"]) == 0
    root = tmp_path / "indicial-output"
    assert sorted(p.name for p in root.iterdir()) == ["flutter-deck", "simulate-deck"]
    assert (root / "flutter-deck" / "flutter.json").is_file()
    assert (root / "simulate-deck" / "response.json").is_file()
    assert main(["simulate", "deck.toml"]) == 0
    assert "writing to indicial-output/simulate-deck-2" in capsys.readouterr().err
    assert (root / "simulate-deck-2" / "response.json").is_file()


def test_default_folders_of_buffeting_and_fit_are_named_by_command_and_case():
    """buffeting by the case file's stem or the shipped name (not the case's 'name'), fit
    by its data file's stem."""
    from indicial.cli._output import case_folder

    assert case_folder("buffeting", "iabse-1.1a").as_posix() == "indicial-output/buffeting-iabse-1.1a"
    assert case_folder("buffeting", "my/bridge.toml").as_posix() == "indicial-output/buffeting-bridge"
    assert case_folder("fit", "data/deck.csv").as_posix() == "indicial-output/fit-deck"


def test_earlier_result_is_kept(tmp_path, monkeypatch, capsys):
    """Default folder: the new run goes beside; --out: an error; --force replaces."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "deck.toml").write_text(CASE)
    assert main(["simulate", "deck.toml"]) == 0
    first = tmp_path / "indicial-output" / "simulate-deck"
    edited = first / "response.json"
    edited.write_text("{}\n")
    edited.chmod(0o444)  # read-only, as the reproducer's flutter.json
    assert main(["simulate", "deck.toml"]) == 0
    err = capsys.readouterr().err
    assert "holds an earlier result (kept; --force replaces it): writing to" in err
    assert edited.read_text() == "{}\n"
    assert (tmp_path / "indicial-output" / "simulate-deck-2" / "response.json").is_file()

    assert main(["simulate", "deck.toml", "--out", str(first)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"indicial simulate: error: --out {str(first)!r} holds the result "
                          f"of an earlier run (manifest.json, response.json")
    assert err.endswith("give --force to replace it, or another --out")
    assert edited.read_text() == "{}\n"

    assert main(["simulate", "deck.toml", "--out", str(first), "--force"]) == 0
    assert json.loads(edited.read_text())["case"] == "deck"


def test_force_removes_files_of_the_replaced_result(tmp_path, monkeypatch, capsys):
    """--force over a fit with other groups: the old model file goes with its result."""
    import numpy as np

    from indicial import presets
    from indicial.cases.derivative_csv import write_flutter_derivatives

    monkeypatch.chdir(tmp_path)
    fd = presets.BLUFF_MODEL_1.derivatives(np.linspace(2.0, 12.0, 8))
    data = write_flutter_derivatives(tmp_path / "d.csv", fd, convention="scanlan")
    out = tmp_path / "fit"
    assert main(["fit", str(data), "--groups", "1", "--n-starts", "1", "--out", str(out)]) == 0
    assert (out / "model-groups-1.toml").is_file()
    assert main(["fit", str(data), "--groups", "1", "--n-starts", "1", "--out", str(out)]) == 2
    assert main(["fit", str(data), "--groups", "1,1,1,1", "--n-starts", "1", "--out",
                 str(out), "--force"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["fit.json", "fit.png", "manifest.json", "model-groups-1-1-1-1.toml"]


def test_manifest_records_inputs_versions_time_and_files(tmp_path, monkeypatch, capsys):
    import hashlib

    import indicial

    monkeypatch.chdir(tmp_path)
    (tmp_path / "deck.toml").write_text(CASE)
    assert main(["simulate", "deck.toml", "--U", "9"]) == 0
    out = tmp_path / "indicial-output" / "simulate-deck"
    m = json.loads((out / "manifest.json").read_text())
    assert m["command"] == "indicial simulate"
    assert m["inputs"]["options"]["U"] == 9.0
    assert m["inputs"]["case_text"] == CASE
    assert m["inputs"]["case_sha256"] == hashlib.sha256(CASE.encode()).hexdigest()
    assert m["versions"]["indicial"] == indicial.__version__ and "numpy" in m["versions"]
    assert m["started"] <= m["finished"] and m["finished"].endswith("+00:00")
    listed = {e["file"]: e for e in m["files"]}
    assert sorted(listed) == ["response.csv", "response.json", "response.png"]
    for name, e in listed.items():
        assert e["sha256"] == hashlib.sha256((out / name).read_bytes()).hexdigest()


# ----------------------------------------------------------------- signals (subprocess)


def _start(args, cwd):
    return subprocess.Popen(COMMAND + [str(a) for a in args], cwd=cwd, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _wait_for(proc, text: str, timeout: float = 120.0) -> str:
    """Read stderr until ``text`` appears (the run is then under way)."""
    seen = ""
    t0 = time.monotonic()
    while text not in seen:
        line = proc.stderr.readline()
        if not line or time.monotonic() - t0 > timeout:
            break
        seen += line
    return seen


@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 128 + signal.SIGTERM),
                                         (signal.SIGINT, 130)])
def test_signal_during_reproduce_leaves_the_earlier_result_whole(tmp_path, sig, status):
    """SIGTERM is handled like Ctrl-C; the earlier tables stay beside their own figures."""
    out = tmp_path / "r"
    out.mkdir()
    (out / "tables.json").write_text('{"old": true}\n')
    proc = _start(["reproduce", "--out", out, "--force"], tmp_path)
    assert "Fig" in _wait_for(proc, "Figs. 6-8")  # figures are being drawn
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == status, err
    assert "Traceback" not in err and "no output was half-written" in err
    assert sorted(p.name for p in out.iterdir()) == ["tables.json"]
    assert (out / "tables.json").read_text() == '{"old": true}\n'
    assert _temporaries(tmp_path) == []


def test_sigkill_during_reproduce_leaves_no_temporary(tmp_path):
    out = tmp_path / "r"
    proc = _start(["reproduce", "--out", out], tmp_path)
    assert "Fig. 4" in _wait_for(proc, "Fig. 4:")
    proc.kill()
    proc.communicate(timeout=60)
    assert _temporaries(tmp_path) == []
    assert not (out / "tables.json").exists() and not (out / "figures").exists()


def test_an_interrupt_swallowed_by_a_finaliser_still_stops_the_run():
    """Python only prints (with a traceback) a KeyboardInterrupt raised in __del__; the
    command line raises the signal again so that the run stops, quietly."""
    import gc

    from indicial.cli.entry import _signals_as_interrupts

    class Finaliser:
        def __del__(self):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt), _signals_as_interrupts():
        Finaliser()
        gc.collect()
        for _ in range(1000):  # the re-raised signal is handled between bytecodes
            time.sleep(0.001)


# ----------------------------------------------------------------- issue 21 items 9-11


def _tree(folder: Path) -> dict:
    """Every file and folder under ``folder`` (hidden ones too), with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


def test_a_run_into_a_folder_in_use_is_refused(tmp_path, monkeypatch, capsys):
    """A long run (here: a claim, as buffeting makes at its start) holds its --out:
    a flutter or simulate run into it meanwhile, even with --force, is refused in one
    line and neither writes nor deletes anything there."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "deck.toml").write_text(CASE)
    out = _files.claim(tmp_path / "out", names=("buffeting.json",))
    try:
        before = _tree(out)
        for argv in (["simulate", "deck.toml"], ["flutter", "deck.toml", "--n-grid", "20"]):
            assert main([*argv, "--out", str(out), "--force"]) == 2
            err = capsys.readouterr().err
            assert err == (f"indicial {argv[0]}: error: --out {str(out)!r} is in use by another "
                           f"run (process {os.getpid()}); wait for it to finish, or give "
                           f"another --out\n")
            assert _tree(out) == before
        batch = _files.Batch()
        batch.text(out / "buffeting.json", "{}\n")
        _files.finish_run(batch, out, "buffeting", {})
    finally:
        _files.release(out)
    assert sorted(_tree(out)) == ["buffeting.json", "manifest.json"]
    assert main(["simulate", "deck.toml", "--out", str(out)]) == 2  # an earlier result
    assert "holds the result of an earlier run" in capsys.readouterr().err


def test_a_full_disk_with_force_keeps_the_earlier_result(tmp_path, monkeypatch, capsys):
    """A write that fails part-way (the disk is full) under --force: the earlier result
    and its manifest stay as they were, and the error names the file."""
    out = tmp_path / "out"
    study = ["study", "streamlined", "--scheduler", "loop", "--no-progress", "--out", str(out)]
    assert main([*study, "--vary", "rho=1.2"]) == 0
    before = _tree(out)
    write, calls = _files._write_new, []

    def full_disk(path, content):
        calls.append(path)
        if len(calls) == 2:
            write(path, content[:100])
            raise OSError(28, "No space left on device")
        write(path, content)

    monkeypatch.setattr(_files, "_write_new", full_disk)
    assert main([*study, "--vary", "rho=1.3", "--force"]) == 2
    err = capsys.readouterr().err.splitlines()[-1]
    assert err == (f"indicial study: error: [Errno 28] cannot write "
                   f"{str(out / 'study.json')!r}: No space left on device; no file was "
                   f"replaced")
    assert _tree(out) == before


@pytest.mark.parametrize("argv", [
    ["buffeting", "iabse-1.1a", "--U", "15", "--nodes", "0"],  # --nodes on a section
    ["buffeting", "iabse-1.1a", "--U", "1e6"],                 # above the onset
    ["study", "streamlined", "--vary", "rho=1.2", "--scheduler", "nope"],
    ["bench", "--case", "nope"],
    ["simulate", "bluff-2", "--t-end", "0.1", "INTERRUPT"],    # Ctrl-C during the run
], ids=lambda a: " ".join(a[:3]))
def test_a_failed_run_leaves_no_folder(tmp_path, monkeypatch, capsys, argv):
    """A run that fails after its folder was made removes the folders it made, and
    leaves one that was there before (empty or not) as it was."""
    if argv[-1] == "INTERRUPT":
        from indicial.analysis import response

        def interrupted(*args, **kwargs):
            raise KeyboardInterrupt

        monkeypatch.setattr(response, "simulate", interrupted)
        argv = argv[:-1]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    status = 130 if argv[0] == "simulate" else 2
    for out in ("new/sub/out", "empty"):
        assert main([*argv, "--out", out]) == status
        assert "Traceback" not in capsys.readouterr().err
        assert sorted(_tree(tmp_path)) == ["empty"]
