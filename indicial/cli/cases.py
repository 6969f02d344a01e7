"""``indicial cases``: the shipped cases, one of them in full, or a copy to start one's own.

``indicial cases`` (or ``cases list``) prints every shipped case with its kind, its
one-line description and what its source published (the case files' own
``[published]`` / ``[bridge.published]`` keys, :mod:`indicial.cases.catalogue`);
``indicial cases show NAME`` prints the case file's path and text and the files it
references; ``indicial cases copy NAME DIR`` (or ``--copy NAME DIR``) copies the case
file and the files it references (mode shapes, flutter derivatives) into ``DIR``, never
over an earlier copy or result there unless ``--force``, with a ``manifest.json``
(:mod:`indicial._support.files`).
"""

from __future__ import annotations

import argparse
import os
import time

from . import _output

ACTIONS = ("list", "show", "copy")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``indicial cases``."""
    parser.add_argument("action", nargs="?", choices=ACTIONS, default="list",
                        help="list the shipped cases (default), show one, or copy one")
    parser.add_argument("name", nargs="?", default=None, metavar="NAME",
                        help="show, copy: a shipped case's name (or a case file)")
    parser.add_argument("folder", nargs="?", default=None, metavar="DIR",
                        help="copy: the folder to copy the case's files into")
    parser.add_argument("--copy", nargs=2, default=None, metavar=("NAME", "DIR"),
                        help="the same as 'copy NAME DIR'")
    parser.add_argument("--force", action="store_true",
                        help="copy: replace files of an earlier copy or result in DIR "
                             "(default: keep them, and copy nothing)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON document instead of the text")


def run(args: argparse.Namespace) -> int:
    """Run ``indicial cases``; returns the exit status."""
    from .._support.errors import UserError

    action, name, folder = args.action, args.name, args.folder
    if args.copy is not None:
        if action != "list" or name is not None:
            raise UserError(f"--copy NAME DIR: give either 'copy NAME DIR' or --copy NAME "
                            f"DIR, not also {' '.join(x for x in (action, name, folder) if x)}")
        action, (name, folder) = "copy", args.copy
    if action == "list":
        if name is not None:
            raise UserError(f"'indicial cases' lists the cases and takes no NAME (got "
                            f"{name!r}); 'indicial cases show {name}' shows one")
        return _list(args)
    if name is None:
        raise UserError(f"'indicial cases {action}' needs the NAME of a case (list them with "
                        f"'indicial cases')")
    if action == "show":
        if folder is not None:
            raise UserError(f"'indicial cases show {name}' takes no DIR (got {folder!r}); "
                            f"'indicial cases copy {name} {folder}' copies it")
        return _show(args, name)
    if folder is None:
        raise UserError(f"'indicial cases copy {name}' needs the DIR to copy into (e.g. "
                        f"'indicial cases copy {name} my-{name}')")
    return _copy(args, name, folder)


def _list(args) -> int:
    """Every shipped case on one line: name, kind, published values, description."""
    from ..cases.catalogue import case_summaries, published_text

    rows = case_summaries()
    width = max(len(r["name"]) for r in rows)
    lines = [f"{len(rows)} shipped cases; any command takes one of these names or a path "
             f"to your own case file",
             f"  {'name':<{width}}  {'kind':<15}  published: where  /  description"]
    for r in rows:
        lines.append(f"  {r['name']:<{width}}  {r['kind']:<15}  {published_text(r['published'])}")
        lines.append(f"  {'':<{width}}  {'':<15}  {r['description']}")
    lines.append("'indicial cases show NAME' prints a case file; 'indicial cases copy NAME DIR' "
                 "copies it (and its data files) to start your own")
    _output.emit(args, {"cases": rows}, lines)
    return 0


def _show(args, name: str) -> int:
    """The case file's path and text, and the files it references."""
    from ..cases.catalogue import case_files, case_summary, published_text

    summary = case_summary(name)
    files = case_files(name)
    text = files[0].read_text(encoding="utf-8")
    data = {**summary, "files": [str(f) for f in files], "text": text}
    lines = [f"# {files[0]}", text.rstrip("\n"), "",
             f"# published: {published_text(summary['published'])}"]
    if len(files) > 1:
        lines.append(f"# references: {', '.join(str(f) for f in files[1:])}")
    lines.append(f"# to start your own: indicial cases copy {name} DIR")
    _output.emit(args, data, lines)
    return 0


def _copy(args, name: str, folder: str) -> int:
    """The case file and the files it references into ``folder``, under their names."""
    from .._support import files as _files
    from ..cases.catalogue import case_files

    started = time.time()
    files = case_files(name)
    base = files[0].parent
    names = [os.path.relpath(f, base) for f in files]
    out = _files.claim(folder, names=names, force=args.force, explicit=True, option="DIR")
    batch = _files.Batch()
    copied = [batch.data(out / n, f.read_bytes()) for n, f in zip(names, files)]
    used = {"options": {"name": name, "folder": str(folder), "force": args.force},
            "case_file": str(files[0]), "source_files": [str(f) for f in files]}
    _output.finish(batch, out, "cases copy", used, started)
    data = {"case": name, "source": [str(f) for f in files],
            "files": [str(f) for f in copied] + [str(out / _files.MANIFEST)]}
    lines = [f"copied {name}: {', '.join(str(f) for f in copied)} (and {_files.MANIFEST})",
             f"edit {copied[0]}, then e.g. 'indicial flutter {copied[0]}'"]
    _output.emit(args, data, lines)
    return 0
