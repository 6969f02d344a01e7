"""The ``indicial`` command line.

Subcommands come from :data:`COMMANDS`: each names its own module, which defines
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only when
their subcommand runs, so ``indicial --help`` does not import python-control.

A user error (:class:`UserError`, any :class:`ValueError`: bad file, bad value, a run
too large for memory) prints one line
``indicial <command>: error: ...`` and exits with status 2; no traceback. SIGTERM (and
SIGHUP) are handled like SIGINT (Ctrl-C): the run stops, nothing half-written is left
(:mod:`indicial._support.files`), and the status is 128 + the signal's number. A warning
(an implausible air density, a run at rest) is one line ``indicial <command>:
warning: ...``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import warnings

from .._support.errors import UserError

#: subcommand -> (module, one-line help)
COMMANDS = {
    "cases": ("indicial.cli.cases", "list the shipped cases and their published results; show one, or copy it to start your own"),
    "reproduce": ("indicial.cli.reproduce", "reproduce the paper's Tables 4 and 10 (and figures)"),
    "flutter": ("indicial.cli.flutter", "flutter onset and damping/frequency against U for a case file"),
    "simulate": ("indicial.cli.simulate", "time history of a case at one wind speed, to CSV and a plot"),
    "fit": ("indicial.cli.fit", "fit an indicial model to flutter derivatives, written as a case file"),
    "bench": ("indicial.cli.bench", "benchmark the paper's full-history solver against the recursive engine"),
    "study": ("indicial.cli.study", "flutter onsets (or another analysis) over a parameter grid or Monte Carlo samples, on Dask"),
    "buffeting": ("indicial.cli.buffeting", "buffeting RMS and PSD of a case at wind speeds: spectral, covariance (Lyapunov), time"),
}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line ``<prog>: error: ...``, status 2.

    argparse's own ``error`` prints the whole usage block first, which buries the
    message; ``--help`` still shows the usage.
    """

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog="indicial",
        description="Aeroelastic analysis of bridge deck sections with indicial functions.",
    )
    parser.add_argument("--version", action="version", version=f"indicial {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_) in COMMANDS.items():
        sub.add_parser(name, help=help_, description=help_, add_help=False)
    return parser


class _Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised like Ctrl-C's KeyboardInterrupt."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _stop(signum, frame):
    # No import here: a signal that comes while indicial._support.files is itself being
    # imported would find it partially initialised (an AttributeError and a traceback
    # instead of the quiet stop); a module not yet (fully) imported holds no files.
    files = sys.modules.get("indicial._support.files")
    holding = getattr(files, "holding", None)
    if holding is not None and hasattr(files, "defer") and holding():
        files.defer(signum)  # files are being put in place: stop when they all are
        return
    _RECEIVED.append(signum)
    _again(signum)
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise _Stopped(signum)


#: The signals received during the current :func:`main`: an error raised after one is
#: the signal's doing (a C extension's import turns the interrupt into an ImportError).
_RECEIVED: list[int] = []
#: The pending re-deliveries of :func:`_again`, cleared (disarmed) when main ends.
_PENDING: list = []
_PENDING_LOCK = __import__("threading").Lock()
#: Seconds after which a signal whose interrupt was swallowed is delivered again.
AGAIN = 0.25


def _again(signum: int) -> None:
    """Deliver ``signum`` again in :data:`AGAIN` seconds unless main has ended by then.

    The interrupt a handler raises can be swallowed: ``try: import x except
    ImportError`` around an import it interrupted, a C extension that clears it. The run
    would go on as if no signal had come; delivered again, it stops at the next chance.
    """
    import os
    import threading

    def fire():
        with _PENDING_LOCK:
            if timer in _PENDING:
                _PENDING.remove(timer)
                os.kill(os.getpid(), signum)

    timer = threading.Timer(AGAIN, fire)
    timer.daemon = True
    with _PENDING_LOCK:
        _PENDING.append(timer)
    timer.start()


def _disarm() -> None:
    """Cancel the pending re-deliveries and forget the signals received."""
    with _PENDING_LOCK:
        for timer in _PENDING:
            timer.cancel()
        _PENDING.clear()
    _RECEIVED.clear()


_SIGNALS = tuple(sig for sig in (signal.SIGINT, getattr(signal, "SIGTERM", None),
                                   getattr(signal, "SIGHUP", None)) if sig is not None)


def _exit_now(signum, frame):
    """A signal after the run (the console script's last moments): the status it asks for,
    no traceback."""
    import os

    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(128 + signum)


def _set_handlers(handler) -> dict:
    """``handler`` for SIGINT, SIGTERM and SIGHUP; returns the ones replaced (none
    outside the main thread, where signals cannot be handled)."""
    previous = {}
    for sig in _SIGNALS:
        try:
            previous[sig] = signal.signal(sig, handler)
        except (ValueError, OSError):  # not the main thread
            pass
    return previous


@contextlib.contextmanager
def _signals_as_interrupts(restore: bool = True):
    """SIGINT raises KeyboardInterrupt, SIGTERM and SIGHUP :class:`_Stopped` (one too),
    while inside; none of them while output files are put in place.

    With ``restore=False`` (the console script) the handlers are not given back on
    the way out: a signal after the run exits at once with ``128 + signum``
    (:func:`_exit_now`) rather than with a traceback of the interpreter's shutdown.
    """
    hook = sys.unraisablehook

    def unraisable(info):
        # An interrupt raised inside a finaliser (__del__, a weakref callback) is only
        # printed, with a traceback, and the run goes on: raise the signal again, so
        # that it stops the run outside the finaliser.
        if isinstance(info.exc_value, KeyboardInterrupt):
            import os
            import threading

            signum = getattr(info.exc_value, "signum", signal.SIGINT)
            threading.Timer(0.01, os.kill, (os.getpid(), signum)).start()
            return
        hook(info)

    sys.unraisablehook = unraisable
    previous = _set_handlers(_stop)
    try:
        yield
    finally:
        sys.unraisablehook = hook
        for sig, handler in previous.items():
            signal.signal(sig, handler if restore else _exit_now)


@contextlib.contextmanager
def _one_line_warnings(prog: str):
    """Warnings shown as ``<prog>: warning: <message>``, each once."""
    shown = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        key = text.split(" = ", 1)[-1]  # a case file's 'key = v' and the engine's 'v'
        if key in shown:
            return
        shown.add(key)
        print(f"{prog}: warning: {text}", file=sys.stderr, flush=True)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    The signals are handled before anything else is done (this module imports only
    the standard library's light modules; NumPy, SciPy and python-control come with
    the command's module): a SIGINT, SIGTERM or SIGHUP at any moment from here on ends
    with one line and the status ``128 + signum`` (130, 143, 129), never a traceback;
    as the console script (``argv`` None) also one that comes after the run. Before
    this function runs, only the interpreter's own start-up and the import of this
    small package are exposed.
    """
    console = argv is None
    _disarm()
    with _signals_as_interrupts(restore=not console):
        prog = "indicial"
        try:
            argv = list(sys.argv[1:] if argv is None else argv)
            prog = f"indicial {argv[0]}" if argv and argv[0] in COMMANDS else "indicial"
            return _main(argv, prog)
        except BaseException as err:  # noqa: B036 - an interrupt in any disguise
            # Ctrl-C, a _Stopped of SIGTERM or SIGHUP, or an error raised because one
            # came (an ImportError of an interrupted import)
            if isinstance(err, SystemExit) or not (isinstance(err, KeyboardInterrupt)
                                                   or _RECEIVED):
                raise
            _set_handlers(signal.SIG_IGN)  # stopping already: a second signal is ignored
            signum = getattr(err, "signum", None) or (_RECEIVED or [signal.SIGINT])[-1]
            if signum == signal.SIGINT:
                print(f"{prog}: interrupted; no output was half-written", file=sys.stderr)
            else:
                print(f"{prog}: stopped by signal {signum}; no output was half-written",
                      file=sys.stderr)
            return 128 + signum
        finally:
            _disarm()


def _main(argv: list[str], prog: str) -> int:
    parser = _parser()
    # Parse the subcommand first, then build only its own parser (lazy imports).
    if not argv or argv[0] not in COMMANDS:
        parser.parse_args(argv)  # handles --help, --version, unknown commands
        parser.print_help(sys.stderr)  # no subcommand: a usage error
        return 2
    name = argv[0]
    module_name, help_ = COMMANDS[name]
    module = importlib.import_module(module_name)
    sub = _Parser(prog=prog, description=help_)
    module.add_arguments(sub)
    args = sub.parse_args(argv[1:])
    from .._support import files as _files

    try:  # run_scope: the output folders are released, and a failed run's removed
        with _one_line_warnings(prog), _files.run_scope():
            return int(module.run(args) or 0)
    except (UserError, ValueError, OSError, ArithmeticError, MemoryError):
        if _RECEIVED:  # raised because a signal came: the signal's status, in main
            raise
        return _report(prog, sys.exc_info()[1])


def _report(prog: str, err: BaseException) -> int:
    """One line for a user error, overflow or lack of memory; status 2."""
    if isinstance(err, (ValueError, OSError)):  # OSError: unwritable --out, disk full
        print(f"{prog}: error: {_one_line(err)}", file=sys.stderr)
        return 2
    if isinstance(err, ArithmeticError):  # OverflowError of a value like f_torsion = 1e200
        print(f"{prog}: error: the numbers overflow ({type(err).__name__}: {_one_line(err)}); "
              f"check the magnitudes of the case's values", file=sys.stderr)
        return 2
    command = prog.split(" ", 1)[-1]
    hint = MEMORY_HINTS.get(command, "a smaller run")
    print(f"{prog}: error: out of memory; {hint}", file=sys.stderr)
    return 2


#: What makes each command's run smaller, for the out-of-memory message (its own options)
MEMORY_HINTS = {
    "simulate": "shorten the run (--t-end), take a larger step (--dt) or thin it "
                "(--keep-every)",
    "flutter": "sweep fewer wind speeds (--n-grid)",
    "buffeting": "shorten the record (--duration) or take a larger step (--dt) of the "
                 "time method, or use --method spectral,covariance",
    "study": "run fewer samples (--samples, fewer --vary values)",
    "bench": "give shorter runs (--lengths, --stream-steps, --convergence-t-end)",
}


def _one_line(err: BaseException) -> str:
    """An error's message on one line (an OSError without a text gets its class)."""
    text = " ".join(str(err).split()) or type(err).__name__
    return text


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
