"""``indicial reproduce``: the paper's Tables 4 and 10 (and figures), recomputed.

The tables come from :func:`indicial.workflows.reproduce.compute_tables`, the figures
from :func:`indicial.workflows.figures.draw_figures`; they are written together with a
``manifest.json`` into ``--out`` (:mod:`indicial.cli._output`).
"""

from __future__ import annotations

import argparse
import time

from . import _options, _output

DEFAULT_OUT = "indicial-output/reproduce"
#: the files a reproduce run writes besides its figures
OUTPUTS = ("tables.csv", "tables.json", "figures")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``indicial reproduce``."""
    from ..cases import presets

    parser.add_argument(
        "--out", default=None,
        help="folder for the tables (CSV, JSON), figures and a manifest.json (default: "
             f"{DEFAULT_OUT}, or {DEFAULT_OUT}-2, ... beside an earlier result)",
    )
    parser.add_argument("--force", action="store_true",
                        help="replace an earlier result in --out (default: keep it)")
    parser.add_argument(
        "--rho", type=_options.positive, default=presets.RHO,
        help="air density [kg/m^3] (default: %(default)s, which reproduces the paper)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--no-figures", dest="figures", action="store_false",
                        help="skip redrawing the paper's figures (into OUT/figures)")


def run(args: argparse.Namespace) -> int:
    """Run ``indicial reproduce``; returns the exit status."""
    from dataclasses import asdict

    from .._support import checks as _checks
    from .._support import files as _files
    from ..workflows.reproduce import compute_tables, format_table, to_csv

    started = time.time()
    _checks.plausible_as("rho", "--rho", args.rho)
    out = _output.claim(args, OUTPUTS, DEFAULT_OUT)
    rows = compute_tables(args.rho)
    data = {"rho": args.rho, "rows": [asdict(r) for r in rows]}
    batch = _files.Batch()  # tables and figures appear together, or not at all
    if getattr(args, "figures", True):
        from ..workflows.figures import draw_figures

        data["figures"] = [str(p) for p in draw_figures(
            out / "figures", progress=lambda m: _output.progress("reproduce", m),
            batch=batch)]
    batch.text(out / "tables.csv", to_csv(rows))
    batch.json(out / "tables.json", data)
    _output.finish(batch, out, "reproduce", _output.inputs(args), started)
    _output.emit(args, data, [format_table(rows),
                              f"wrote {out / 'tables.csv'} and {out / 'tables.json'}"])
    return 0
