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
