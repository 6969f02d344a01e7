"""The paper's Tables 4 and 10, recomputed (what ``indicial reproduce`` prints).

Rows (a) are p-k analyses with Theodorsen's flat-plate derivatives, rows (c) and
(d) the onset of the indicial models from the eigenvalues of the state-space model.
Rows (b) used the raw measured derivatives of Matsumoto et al. (1996), which the
paper does not print, and the wind-tunnel rows are measurements: neither can be
computed here, and the output says so.
"""

from __future__ import annotations

import csv
import io
from dataclasses import asdict, dataclass

import numpy as np

from ..cases import presets


@dataclass(frozen=True)
class ReproducedRow:
    """A published row next to what this library computes for it."""

    table: int
    row: str
    method: str
    paper_U: float
    paper_f: float
    paper_U_red: float
    U: float | None
    f: float | None
    U_red: float | None
    dU: float | None  # relative difference (computed - paper) / paper
    df: float | None
    how: str  # what was computed, or why nothing was


def _flat_plate():
    from ..aero.derivatives import flat_plate_derivatives

    return flat_plate_derivatives(np.linspace(0.5, 60.0, 600))


def _row(published, result, how):
    if result is None or not result.found:
        return ReproducedRow(
            published.table, published.row, published.method, published.U, published.f,
            published.U_red, None, None, None, None, None,
            how if result is None else f"{how}: {result.message}",
        )
    return ReproducedRow(
        published.table, published.row, published.method, published.U, published.f,
        published.U_red, result.U, result.f, result.U_red,
        (result.U - published.U) / published.U, (result.f - published.f) / published.f, how,
    )


def compute_tables(rho: float = presets.RHO) -> list[ReproducedRow]:
    """Every row of the paper's Tables 4 and 10, computed where possible.

    Parameters
    ----------
    rho : float
        Air density [kg/m^3]; the paper's tables are reproduced with 1.25.
    """
    from ..analysis.flutter import eigen_flutter, flutter_onset

    fd = _flat_plate()
    not_printed = (
        "not computable: needs the raw measured derivatives of Matsumoto et al. (1996), "
        "which the paper does not print"
    )
    measured = "measurement (Righi 2003), not a computation"
    t4 = {r.row: r for r in presets.TABLE_4}
    t10 = {r.row: r for r in presets.TABLE_10}
    s12, s5 = presets.STREAMLINED_SECTION, presets.BLUFF_SECTION
    return [
        _row(t4["a"], eigen_flutter(s12, fd, rho), "p-k, Theodorsen flat-plate derivatives"),
        _row(t4["b"], None, not_printed),
        _row(t4["c"], flutter_onset(s12, presets.STREAMLINED_MODEL, rho),
             "state-space eigenvalues, Tables 2-3"),
        _row(t4["d"], None, measured),
        _row(t10["a"], eigen_flutter(s5, fd, rho), "p-k, Theodorsen flat-plate derivatives"),
        _row(t10["b"], None, not_printed),
        _row(t10["c"], flutter_onset(s5, presets.BLUFF_MODEL_1, rho),
             "state-space eigenvalues, Tables 6-7"),
        _row(t10["d"], flutter_onset(s5, presets.BLUFF_MODEL_2, rho),
             "state-space eigenvalues, Tables 8-9"),
        _row(t10["e"], None, measured),
    ]


def _fmt(x, spec):
    if x is None:
        width = "".join(c for c in spec.split(".")[0] if c.isdigit())
        return format("-", f">{width}") if width else "-"
    return format(x, spec)


def _pct(x) -> str:
    """A relative difference as ``+0.7%`` in 7 characters; ``-`` alone when absent."""
    return f"{'-':>7}" if x is None else f"{100 * x:+6.1f}%"


def format_table(rows: list[ReproducedRow]) -> str:
    """The rows as a fixed-width text table."""
    out = io.StringIO()
    head = (
        f"{'row':<6} {'method':<44} {'paper U':>8} {'U':>8} {'dU':>7}  "
        f"{'paper f':>7} {'f':>7} {'df':>7}"
    )
    table = None
    for r in rows:
        if r.table != table:
            table = r.table
            title = "B/D = 12.5" if table == 4 else "B/D = 5"
            out.write(f"\nTable {table} ({title}), U [m/s], f [Hz]\n{head}\n{'-' * len(head)}\n")
        out.write(
            f"({r.row})    {r.method:<44} {r.paper_U:8.2f} {_fmt(r.U, '8.2f')} "
            f"{_pct(r.dU)}  {r.paper_f:7.2f} {_fmt(r.f, '7.2f')} {_pct(r.df)}\n"
        )
        if r.U is None:
            out.write(f"       {r.how}\n")
    return out.getvalue()


def to_csv(rows: list[ReproducedRow]) -> str:
    """The rows as CSV, one column per field of :class:`ReproducedRow` (empty for None)."""
    buf = io.StringIO()
    fields = list(asdict(rows[0]))
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})
    return buf.getvalue()
