"""Signals during start-up and worker processes that die with their parent (issue 21
items 12 and 14).

``benchmarks/adversarial.py`` checks the same from outside: signals at several delays
after a command starts, and a SIGKILL of a study on Dask's processes scheduler.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# A child that sends itself ``SIG`` when the import of ``TARGET`` begins (the moment
# of a signal 0.2-0.45 s after start, made exact), then runs ``indicial flutter``.
_KICK = textwrap.dedent("""
    import importlib.abc, os, signal, sys

    TARGET, SIG, OUT = sys.argv[1], getattr(signal, sys.argv[2]), sys.argv[3]


    class Kick(importlib.abc.MetaPathFinder):
        done = False

        def find_spec(self, name, path, target=None):
            if name == TARGET and not Kick.done:
                Kick.done = True
                os.kill(os.getpid(), SIG)
            return None


    sys.meta_path.insert(0, Kick())
    from indicial.cli.entry import main

    sys.exit(main(["flutter", "iabse-1.1a", "--no-plot", "--out", OUT]))
""")


@pytest.mark.parametrize("target, sig", [
    ("secrets", "SIGINT"),  # imported by indicial._support.files: inside its import
    ("secrets", "SIGTERM"),
    ("numpy", "SIGTERM"),  # the heavy imports of the command's module
    ("datetime", "SIGTERM"),  # NumPy's C extension turns the interrupt into an ImportError
    ("datetime", "SIGINT"),
])
def test_a_signal_during_the_imports_exits_with_its_status_and_one_line(tmp_path, target,
                                                                         sig):
    out = subprocess.run([sys.executable, "-c", _KICK, target, sig, str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=60)
    signum = getattr(signal, sig)
    assert out.returncode == 128 + signum, out.stderr
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("indicial flutter: "), out.stderr
    assert not (tmp_path / "o").exists()


def test_the_console_script_keeps_its_handlers_after_the_run(monkeypatch):
    """As the console script (no argv) a signal after the run exits with its status,
    not a traceback of the interpreter's shutdown; called with argv (a test, a
    program) the caller's handlers are given back."""
    from indicial.cli import entry

    sigs = [s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s]
    before = {s: signal.getsignal(s) for s in sigs}
    with pytest.raises(SystemExit):  # argparse's --version exits
        entry.main(["--version"])
    assert {s: signal.getsignal(s) for s in sigs} == before
    monkeypatch.setattr(sys, "argv", ["indicial", "--version"])
    try:
        with pytest.raises(SystemExit):
            entry.main()
        assert all(signal.getsignal(s) is entry._exit_now for s in sigs)
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)


_SWALLOW = textwrap.dedent("""
    import os, signal, sys, time, types

    from indicial.cli import entry

    command = types.ModuleType("swallowing_command")
    command.add_arguments = lambda parser: None


    def run(args):
        try:  # the interrupt is swallowed, as an interrupted import's can be
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)
        except BaseException:
            pass
        time.sleep(30)  # the run goes on ...
        return 0


    command.run = run
    sys.modules[command.__name__] = command
    entry.COMMANDS["swallow"] = (command.__name__, "swallows the interrupt")
    sys.exit(entry.main(["swallow"]))
""")


def test_a_signal_whose_interrupt_is_swallowed_still_stops_the_run():
    out = subprocess.run([sys.executable, "-c", _SWALLOW], capture_output=True, text=True,
                         timeout=20)
    assert out.returncode == 143, out.stderr
    assert out.stderr.strip().splitlines() == [
        "indicial swallow: stopped by signal 15; no output was half-written"]


# A child that starts a grandchild made to die with it, prints the grandchild's pid
# and waits to be killed.
_ORPHAN = textwrap.dedent("""
    import os, sys, time

    from indicial._support import orphans

    parent = os.getpid()
    pid = os.fork()
    if pid == 0:
        if sys.argv[1] == "watchdog":
            orphans.POLL = 0.05
            orphans._watch(parent)  # the watchdog alone (no prctl)
        else:
            orphans.die_with_parent(parent)
        time.sleep(60)
        os._exit(0)
    print(pid, flush=True)
    time.sleep(60)
""")


def _alive(pid: int) -> bool:
    """``pid`` runs (a zombie waiting for init to reap it is dead)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc, uses fork")
@pytest.mark.parametrize("how", ["prctl", "watchdog"])
def test_a_worker_dies_with_its_parent_killed_by_sigkill(how):
    proc = subprocess.Popen([sys.executable, "-c", _ORPHAN, how], stdout=subprocess.PIPE,
                            text=True)
    worker = int(proc.stdout.readline())
    try:
        assert _alive(worker)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        t0 = time.monotonic()
        while _alive(worker) and time.monotonic() - t0 < 10:
            time.sleep(0.02)
        assert not _alive(worker)
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
        if _alive(worker):
            os.kill(worker, signal.SIGKILL)


def test_the_processes_scheduler_starts_workers_that_die_with_the_study(monkeypatch):
    pytest.importorskip("dask")
    import dask

    from indicial._support.orphans import die_with_parent
    from indicial.workflows import studies

    seen = {}

    def compute(*tasks, **options):
        seen.update(options)
        return tuple(t.compute(scheduler="sync") for t in tasks)

    monkeypatch.setattr(dask, "compute", compute)
    out = studies.study(_square, [{"x": 2.0}, {"x": 3.0}], scheduler="processes")
    assert [r["y"] for r in out.rows] == [4.0, 9.0]
    assert seen["scheduler"] == "processes"
    assert seen["initializer"].func is die_with_parent
    assert seen["initializer"].args == (os.getpid(),)


def _square(sample):
    return {"y": sample["x"] ** 2}
