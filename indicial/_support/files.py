"""Writing output files whole or not at all, and never over a result by accident.

* Every output is prepared in memory and put in place by a rename from a hidden
  temporary file beside it (:class:`Batch`); a killed run leaves the earlier files
  as they were and no temporary file (:func:`sweep` removes any a SIGKILL left).
* A command's results go to one folder (:func:`claim`): an earlier result there is
  kept unless ``--force``; the default folder moves aside to ``<name>-2``, ...
* Each folder gets a ``manifest.json`` (:func:`manifest`): the command, its inputs
  (with the case file's text and SHA-256), the version of indicial and its
  dependencies, the time, and every file written with its size and SHA-256.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import secrets
import signal
from pathlib import Path


def output_dir(path) -> Path:
    """Create (if needed) and return the output folder ``path``.

    Raises
    ------
    ValueError
        If ``path`` exists and is not a folder, cannot be created (a parent is a
        file, permission denied, ...) or is not writable; the message names it.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {str(out)!r} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"--out {str(out)!r} cannot be created: "
                         f"{err.strerror or type(err).__name__}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"--out {str(out)!r} is not writable")
    return out


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: Marks the hidden temporary files of an output being put in place:
#: ``.<name>.indicial-tmp-<pid>-<random>``; :func:`sweep` removes those of dead processes.
TMP_MARK = ".indicial-tmp-"


def _temp_path(path: Path) -> Path:
    return path.parent / f".{path.name}{TMP_MARK}{os.getpid()}-{secrets.token_hex(4)}"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # someone else's live process
    return True


def sweep(folder) -> list[Path]:
    """Remove temporary files left in ``folder`` (and its subfolders) by killed runs.

    Only files named by this module (:data:`TMP_MARK`) whose process is gone are
    removed; another run's files in progress are left alone.

    Returns
    -------
    list of Path
        The files removed.
    """
    folder = Path(folder)
    removed = []
    if not folder.is_dir():
        return removed
    for p in folder.rglob(f"*{TMP_MARK}*"):
        pid = p.name.rsplit(TMP_MARK, 1)[1].split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            with contextlib.suppress(OSError):
                p.unlink()
                removed.append(p)
    return removed


@contextlib.contextmanager
def _replacing(path: Path):
    """Yield a hidden temporary path beside ``path``; on success it replaces ``path``.

    The file gets the mode of an ordinary new file, ``0o666 & ~umask`` (``mkstemp``
    alone would leave it ``0o600``); on any exception (``KeyboardInterrupt`` too, which
    SIGTERM raises in the command line) the temporary file is removed.
    """
    tmp = _temp_path(path)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


_HOLD = {"depth": 0, "pending": []}


def holding() -> bool:
    """Whether files are being put in place (a signal handler should :func:`defer`)."""
    return _HOLD["depth"] > 0


def defer(signum: int) -> None:
    """Remember a signal that arrived while files were put in place; it is re-raised
    (its handler called) when the last of them is in place."""
    _HOLD["pending"].append(signum)


@contextlib.contextmanager
def _signals_held():
    """Signals deferred while files are put in place, so none is left half-replaced.

    The command line's handlers of SIGINT, SIGTERM and SIGHUP (:mod:`indicial.cli.entry`)
    call :func:`defer` while :func:`holding`; the first deferred signal's handler runs
    on exit. (Blocking the signals with ``pthread_sigmask`` would not do: a signal
    sent to the process reaches any thread that does not block it, such as BLAS's.)
    """
    _HOLD["depth"] += 1
    try:
        yield
    finally:
        _HOLD["depth"] -= 1
        if _HOLD["depth"] == 0 and _HOLD["pending"]:
            signum = _HOLD["pending"][0]
            _HOLD["pending"].clear()
            handler = signal.getsignal(signum)
            if callable(handler):
                handler(signum, None)


class Batch:
    """Outputs prepared in memory and put in place together by :meth:`commit`.

    Nothing touches the disk before :meth:`commit`, which writes each file to a
    hidden temporary file beside it and renames it into place, with SIGINT, SIGTERM
    and SIGHUP deferred meanwhile (under the command line's handlers): a run killed before the commit leaves the earlier
    result as it was, with no temporary file (a SIGKILL, which cannot be held, during
    the commit's few milliseconds can leave one, which the next run's :func:`sweep`
    removes).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from indicial._support.files import Batch
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with Batch() as batch:
    ...     _ = batch.text(folder / "a.csv", "x\\n1\\n")
    ...     _ = batch.json(folder / "a.json", {"x": 1})
    >>> sorted(p.name for p in folder.iterdir())
    ['a.csv', 'a.json']
    """

    def __init__(self):
        self._staged: dict[Path, bytes] = {}
        self.written: list[Path] = []

    def __enter__(self) -> Batch:
        return self

    def __exit__(self, kind, value, tb) -> None:
        if kind is None:
            self.commit()
        else:
            self._staged.clear()

    def __contains__(self, path) -> bool:
        return Path(path) in self._staged

    @property
    def paths(self) -> list[Path]:
        """The files staged so far, in order."""
        return list(self._staged)

    def data(self, path, content: bytes) -> Path:
        """Stage ``content`` for ``path``."""
        path = Path(path)
        self._staged[path] = bytes(content)
        return path

    def text(self, path, text: str) -> Path:
        """Stage a text file (UTF-8, line endings as given)."""
        return self.data(path, text.encode("utf-8"))

    def json(self, path, data) -> Path:
        """Stage strict indented JSON (:func:`dumps_json`)."""
        return self.text(path, dumps_json(data))

    def figure(self, fig, path, **kwargs) -> Path:
        """Stage a matplotlib figure (the format follows the suffix)."""
        path = Path(path)
        buf = io.BytesIO()
        fig.savefig(buf, format=path.suffix.lstrip(".") or "png", **kwargs)
        return self.data(path, buf.getvalue())

    def commit(self, before=None) -> list[Path]:
        """Put every staged file in place (parents created); returns them.

        ``before``, if given, is called first under the held signals (to remove an
        earlier manifest, say).
        """
        staged, self._staged = self._staged, {}
        with _signals_held():
            if before is not None:
                before()
            for path, content in staged.items():
                path.parent.mkdir(parents=True, exist_ok=True)
                with _replacing(path) as tmp:
                    with open(tmp, "wb") as fh:
                        fh.write(content)
                self.written.append(path)
        return list(staged)


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (a temporary file, then a rename)."""
    with Batch() as batch:
        batch.text(path, text)
    return Path(path)


def strict(data):
    """``data`` with every NaN or infinite float replaced by ``None`` (JSON ``null``).

    Dicts, lists and tuples are walked; numpy scalars and arrays become Python numbers
    and lists. Anything else is returned as is.

    Examples
    --------
    >>> strict({"a": float("nan"), "b": [1.0, float("inf")], "c": "x"})
    {'a': None, 'b': [1.0, None], 'c': 'x'}
    """
    if isinstance(data, dict):
        return {k: strict(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [strict(v) for v in data]
    if hasattr(data, "tolist") and type(data).__module__ == "numpy":
        return strict(data.tolist())
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def dumps_json(data) -> str:
    """Strict, indented JSON for ``data`` (NaN and infinities as ``null``), with a newline."""
    return json.dumps(strict(data), indent=2, allow_nan=False) + "\n"


def write_json(path, data) -> Path:
    """Write ``data`` as strict indented JSON (:func:`dumps_json`), atomically."""
    return write_text(path, dumps_json(data))


def save_figure(fig, path, **kwargs) -> Path:
    """Save a matplotlib figure atomically (the format follows the suffix)."""
    with Batch() as batch:
        batch.figure(fig, path, **kwargs)
    return Path(path)


# --------------------------------------------------------------------------- runs

MANIFEST = "manifest.json"


def holds_result(folder, names=()) -> list[str]:
    """The files of an earlier result in ``folder``: its manifest and any of ``names``."""
    folder = Path(folder)
    found = [n for n in (MANIFEST, *names) if (folder / n).exists()]
    return found


def claim(folder, *, names=(), force: bool = False, explicit: bool = True,
          option: str = "--out") -> Path:
    """The folder a run writes into, never over an earlier result by accident.

    Parameters
    ----------
    folder : str or Path
        Where the results would go.
    names : sequence of str
        The files the run writes (relative to ``folder``): any of them, or a
        ``manifest.json``, found there marks an earlier result.
    force : bool
        Replace an earlier result.
    explicit : bool
        ``folder`` was given by the user (``--out``): an earlier result there is an
        error without ``force``. A default folder instead moves aside to the first
        free ``<folder>-2``, ``<folder>-3``, ...
    option : str
        The option's name, for messages.

    Returns
    -------
    Path
        The folder, created; stale temporary files of killed runs removed from it.

    Raises
    ------
    ValueError
        If ``folder`` is not a usable folder, or holds an earlier result that
        ``force`` does not allow to replace.
    """
    out = Path(folder)
    if not force:
        found = holds_result(out, names)
        if found and explicit:
            shown = ", ".join(found[:3]) + (", ..." if len(found) > 3 else "")
            raise ValueError(f"{option} {str(out)!r} holds the result of an earlier run "
                             f"({shown}); give --force to replace it, or another {option}")
        n = 2
        base = out
        while found:
            out = base.with_name(f"{base.name}-{n}")
            found = holds_result(out, names)
            n += 1
    out = output_dir(out)
    sweep(out)
    return out


def _sha256(data: bytes) -> str:
    import hashlib

    return hashlib.sha256(data).hexdigest()


def manifest(command: str, inputs: dict, files, folder, *, started: float | None = None,
             argv=None) -> dict:
    """The record of a run: command, inputs, versions, time and files (with SHA-256).

    Parameters
    ----------
    command : str
        ``"flutter"``, ``"simulate"``, ...
    inputs : dict
        What the run used (options, the case file ...): any JSON-able values. Each
        ``"<x>_file"`` entry naming a readable file gets ``"<x>_sha256"``, and
        ``"case_file"`` its text as ``"case_text"``.
    files : dict of Path to bytes, or sequence of Path
        The files written and their contents (or paths to read them from), hashed.
    folder : Path
        The output folder; file names are given relative to it.
    started : float, optional
        ``time.time()`` at the start of the run.
    argv : sequence of str, optional
        The command line (default ``sys.argv``).
    """
    import datetime
    import platform
    import sys

    from .. import __version__

    def stamp(t):
        return datetime.datetime.fromtimestamp(t, datetime.timezone.utc).isoformat(
            timespec="seconds")

    versions = {"indicial": __version__, "python": platform.python_version()}
    for name in ("numpy", "scipy", "control", "matplotlib"):
        module = sys.modules.get(name)
        if module is not None:
            versions[name] = getattr(module, "__version__", "?")
    inputs = dict(inputs)
    for key, value in list(inputs.items()):
        if not (key.endswith("_file") and isinstance(value, str) and value):
            continue
        try:
            raw = Path(value).read_bytes()
        except OSError:
            continue
        inputs[f"{key[:-5]}_sha256"] = _sha256(raw)
        if key == "case_file":  # small, and what the run really read
            inputs["case_text"] = raw.decode("utf-8", errors="replace")
    folder = Path(folder)
    listed = []
    items = files.items() if isinstance(files, dict) else ((f, None) for f in files)
    for f, data in items:
        f = Path(f)
        if data is None:
            try:
                data = f.read_bytes()
            except OSError:
                continue
        rel = os.path.relpath(f, folder)
        listed.append({"file": rel, "bytes": len(data), "sha256": _sha256(data)})
    import time

    now = time.time()
    return {
        "command": f"indicial {command}",
        "argv": list(sys.argv if argv is None else argv),
        "inputs": inputs,
        "versions": versions,
        "started": stamp(started if started is not None else now),
        "finished": stamp(now),
        "files": listed,
    }


def finish_run(batch: Batch, folder, command: str, inputs: dict, *, started=None,
               argv=None) -> list[Path]:
    """Commit ``batch`` into ``folder`` and write its manifest; returns the files.

    The manifest is the batch's last file, so it appears with the outputs it lists;
    the earlier ``manifest.json`` is removed first, and files it listed that this run
    does not write are removed after (they belonged to the result replaced).
    """
    folder = Path(folder)
    old = folder / MANIFEST
    previous = []
    if old.is_file():
        with contextlib.suppress(OSError, ValueError, TypeError, KeyError):
            previous = [folder / e["file"] for e in json.loads(old.read_text())["files"]]

    def forget():
        with contextlib.suppress(FileNotFoundError):
            old.unlink()

    batch.json(old, manifest(command, inputs, dict(batch._staged), folder, started=started,
                             argv=argv))
    files = batch.commit(before=forget)
    for stale in previous:
        inside = os.path.commonpath([folder.resolve(), stale.resolve()]) == str(folder.resolve())
        if inside and stale not in files and stale.name != MANIFEST:
            with contextlib.suppress(OSError):
                stale.unlink()
    return files
