"""Output files are written whole or not at all."""

import errno
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from indicial._support import files as _files


def test_write_text_replaces_whole(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("old")
    _files.write_text(p, "new,content\n")
    assert p.read_text() == "new,content\n"
    assert [f.name for f in tmp_path.iterdir()] == ["t.csv"]


def test_failed_write_leaves_nothing_behind(tmp_path):
    p = tmp_path / "t.json"
    p.write_text("{}")
    with pytest.raises(TypeError):
        _files.write_json(p, {"x": object()})  # not serialisable: fails before writing
    with pytest.raises(RuntimeError):
        with _files._replacing(p) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("interrupted")
    assert p.read_text() == "{}"  # the old file is intact
    assert [f.name for f in tmp_path.iterdir()] == ["t.json"]  # no temporary left


def test_output_dir_must_be_a_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(ValueError, match="exists and is not a folder"):
        _files.output_dir(f)
    assert _files.output_dir(tmp_path / "a" / "b").is_dir()


def _strict_loads(text):
    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_json_is_strict_nan_and_inf_become_null(tmp_path, capsys):
    """RFC 8259 JSON has no NaN/Infinity; undefined values (a fit's standard error) are null."""
    import argparse

    from indicial.cli._output import emit as _emit

    data = {"se": float("nan"), "U": np.float64(np.inf), "a": np.array([1.0, -np.inf]),
            "ok": 2.5, "n": np.int64(3)}
    expected = {"se": None, "U": None, "a": [1.0, None], "ok": 2.5, "n": 3}
    _files.write_json(tmp_path / "d.json", data)
    assert _strict_loads((tmp_path / "d.json").read_text()) == expected
    _emit(argparse.Namespace(json=True), data, [])  # what --json prints on stdout
    assert _strict_loads(capsys.readouterr().out) == expected


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_files_honour_the_umask(tmp_path, umask):
    """New files get 0666 & ~umask like any other program's, not mkstemp's 0600."""
    import os

    old = os.umask(umask)
    try:
        paths = [_files.write_text(tmp_path / "a.csv", "x\n"),
                 _files.write_json(tmp_path / "b.json", {})]
    finally:
        os.umask(old)
    for p in paths:
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_output_dir_that_cannot_be_made_is_a_value_error(tmp_path):
    """A parent that is a file (or any OSError of mkdir) is one ValueError naming --out."""
    (tmp_path / "afile").write_text("")
    with pytest.raises(ValueError, match=r"--out '.*afile/sub' cannot be created: Not a dir"):
        _files.output_dir(tmp_path / "afile" / "sub")


# ----------------------------------------------------------------- claims (issue 21, item 9)

_CLAIM = """
import os, sys
from indicial._support.files import claim
try:
    claim(sys.argv[1])
except ValueError as err:
    print(err)
    sys.exit(2)
"""


def _claim_in_another_process(folder, then=""):
    """Claim ``folder`` in a new process (which then runs ``then``); its result."""
    return subprocess.run([sys.executable, "-c", _CLAIM + then, str(folder)],
                          capture_output=True, text=True, timeout=60)


def test_a_second_claim_is_refused_while_the_first_holds_the_folder(tmp_path):
    """Two runs into one --out: the second is refused (in this process and in another)
    until the first ends; then the folder is free (and gone: the claim made it, and
    nothing was written)."""
    out = tmp_path / "out"
    assert _files.claim(out) == out
    try:
        with pytest.raises(ValueError, match=rf"^--out {str(out)!r} is in use by another run "
                                             rf"\(process {os.getpid()}\); wait for it to "
                                             rf"finish, or give another --out$"):
            _files.claim(out, force=True)
        other = _claim_in_another_process(out)
        assert other.returncode == 2
        assert other.stdout.strip() == (f"--out {str(out)!r} is in use by another run "
                                        f"(process {os.getpid()}); wait for it to finish, or "
                                        f"give another --out")
    finally:
        _files.release(out)
    assert not out.exists()
    assert _claim_in_another_process(out).returncode == 0


def test_the_lock_of_a_dead_run_does_not_block(tmp_path):
    """A killed run leaves its lock file; the next claim takes it over at once."""
    out = tmp_path / "out"
    assert _claim_in_another_process(out, "os._exit(0)").returncode == 0
    assert (out / _files.LOCK).is_file()  # left, but no longer locked
    _files.claim(out)
    _files.release(out)
    assert list(out.iterdir()) == []  # the lock file goes; the folder was there before


def test_forked_workers_do_not_keep_the_folder_locked(tmp_path):
    """A worker forked by a run that dies must not hold its folder (issue 21 item 12)."""
    out = tmp_path / "out"
    then = ("pid = os.fork()\nif pid == 0:\n    os.dup2(os.open(os.devnull, os.O_RDWR), 1)\n"
            "    os.dup2(1, 2)\n    import time; time.sleep(60)\nprint(pid)\nos._exit(0)")
    child = int(_claim_in_another_process(out, then).stdout)
    try:
        _files.claim(out)  # the parent is gone; its forked child lives on
        _files.release(out)
    finally:
        os.kill(child, 9)


def test_a_default_folder_in_use_moves_aside(tmp_path):
    out = tmp_path / "deck"
    _files.claim(out)
    try:
        assert _files.claim(out, explicit=False) == tmp_path / "deck-2"
        _files.release(tmp_path / "deck-2")
    finally:
        _files.release(out)
    assert list(tmp_path.iterdir()) == []  # both made by their claims, and left empty


def test_where_files_cannot_be_locked_a_warning_says_so(tmp_path, monkeypatch):
    import fcntl

    def no_locks(fd, operation):
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    with pytest.warns(UserWarning, match=r"cannot be locked here .*No locks available.*: "
                                         r"another run into the same folder"):
        out = _files.claim(tmp_path / "out")
    _files.release(out)


# ----------------------------------------------------------------- a full disk (item 10)


def _result(folder, files, force=False):
    """Claim ``folder`` and write ``files`` (name -> text) with a manifest."""
    out = _files.claim(folder, names=list(files), force=force)
    batch = _files.Batch()
    for name, text in files.items():
        batch.text(out / name, text)
    return _files.finish_run(batch, out, "test", {}, argv=["test"])


def _snapshot(folder):
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
            for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize("failing", [1, 2, 4])  # the first file, the second, the manifest
def test_a_full_disk_with_force_keeps_the_earlier_result(tmp_path, monkeypatch, failing):
    """--force on a full disk: the earlier files and manifest stay as they were, no
    temporary file is left, and the folder is free again."""
    out = tmp_path / "out"
    _result(out, {"a.csv": "old a\n", "b.csv": "old b\n", "sub/c.csv": "old c\n"})
    before = _snapshot(out)
    write, calls = _files._write_new, []

    def full_disk(path, content):
        calls.append(path)
        if len(calls) == failing:
            write(path, content[: len(content) // 2])  # part of it, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        write(path, content)

    monkeypatch.setattr(_files, "_write_new", full_disk)
    with pytest.raises(OSError, match=r"cannot write '.*': No space left on device; no file "
                                      r"was replaced"):
        _result(out, {"a.csv": "new a\n", "b.csv": "new b\n", "new/d.csv": "new d\n"},
                force=True)
    assert _snapshot(out) == before
    monkeypatch.undo()
    _result(out, {"a.csv": "new a\n"}, force=True)  # not locked: the claim ended
    assert sorted(_snapshot(out)) == ["a.csv", "manifest.json", "sub"]


@pytest.mark.parametrize("failing", [1, 3, 4])
def test_a_rename_that_fails_puts_the_earlier_files_back(tmp_path, monkeypatch, failing):
    """Also a failure while the new files are renamed in leaves the earlier result."""
    out = tmp_path / "out"
    _result(out, {"a.csv": "old a\n", "b.csv": "old b\n"})
    before = _snapshot(out)
    rename, calls = os.rename, []

    def failing_rename(src, dst):
        if _files.TMP_MARK in os.path.basename(src):  # a new file put in place
            calls.append(dst)
            if len(calls) == failing:
                raise OSError(errno.EIO, os.strerror(errno.EIO))
        rename(src, dst)

    monkeypatch.setattr(os, "rename", failing_rename)
    with pytest.raises(OSError, match="Input/output error"):
        _result(out, {"a.csv": "new a\n", "c.csv": "new c\n", "b.csv": "new b\n"}, force=True)
    monkeypatch.undo()
    assert _snapshot(out) == before


def test_sweep_puts_back_the_earlier_files_of_an_unfinished_commit(tmp_path):
    """A SIGKILL while the new files were renamed in: the earlier ones go back (a new
    file was still waiting); once all new files were in place, the earlier go."""
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (tmp_path / "a.csv").write_text("new")
    (tmp_path / f".a.csv{_files.OLD_MARK}{dead}-0001").write_text("old")
    (tmp_path / f".manifest.json{_files.OLD_MARK}{dead}-0002").write_text("old manifest")
    (tmp_path / f".manifest.json{_files.TMP_MARK}{dead}-0003").write_text("new manifest")
    _files.sweep(tmp_path)
    assert _snapshot(tmp_path) == {"a.csv": b"old", "manifest.json": b"old manifest"}
    (tmp_path / f".a.csv{_files.OLD_MARK}{dead}-0004").write_text("older")
    _files.sweep(tmp_path)
    assert _snapshot(tmp_path) == {"a.csv": b"old", "manifest.json": b"old manifest"}


# ----------------------------------------------------------------- failed runs (item 11)


def test_a_failed_run_leaves_no_folder_it_created(tmp_path):
    existing = tmp_path / "existing"
    existing.mkdir()
    for folder in (tmp_path / "a" / "b" / "c", existing):
        with pytest.raises(KeyboardInterrupt), _files.run_scope():
            _files.claim(folder)
            _files.output_dir(tmp_path / "bench" / "out")
            raise KeyboardInterrupt  # Ctrl-C, or any error of the run
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing"]
    assert list(existing.iterdir()) == []
