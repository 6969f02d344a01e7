"""Measured flutter derivatives in the Politecnico di Milano notation.

:func:`read_polimi_derivatives` reads the notation ``h1*..h6*``, ``a1*..a6*``,
``p1*..p6*`` against ``V* = V/(f B)`` (the IABSE TG3.1 benchmark's tables) and converts
it to the library's 18 derivatives (the convention of :mod:`indicial.cases.bridges`).

The Polimi conversion
---------------------
The benchmark's source (``knutankv/wawi``) first maps the Polimi values to Scanlan-type
values (``v = V*/(2 pi)``): ``H1w = -v h1``, ``H2w = -v h2``, ``H3w = v^2 h3``,
``H4w = (pi/2) h4``, ``H5w = -v h5``, ``H6w = (pi/2) h6``, the same for ``a -> A``, and
for the drag ``P5w = -v p1``, ``P2w = -v p2``, ``P3w = v^2 p3``, ``P6w = (pi/2) p4``,
``P1w = -v p5``, ``P4w = (pi/2) p6``. Those enter its force model on the DoF
``(y lateral, z UP, theta)``::

    Kae = q_w [[P4, P6, -B P3], [H6, H4, -B H3], [-B A6, -B A4, B^2 A3]]
    Cae = c_w [[P1, P5, -B P2], [H5, H1, -B H2], [-B A5, -B A1, B^2 A2]]

With ``p = y``, ``y_lib = -z`` and ``alpha = s theta`` (``T = diag(1, -1, s)``) this is the
library's model with

    P4 = P4w, P6 = -P6w, P3 = -s P3w, H6 = -H6w, H4 = H4w, H3 = s H3w,
    A6 = -s A6w, A4 = s A4w, A3 = A3w, P1 = P1w, P5 = -P5w, P2 = -s P2w,
    H5 = -H5w, H1 = H1w, H2 = s H2w, A5 = -s A5w, A1 = s A1w, A2 = A2w.

``s = -1`` (``theta="nose-down"``, the default) is what the data say: both decks' tables
have ``a1 > 0`` and ``h3 > 0``, which give ``A1* > 0`` and ``H3* < 0`` (the signs of a
flat plate and of streamlined boxes) only with ``s = -1``; the source's own flat-plate
formulas are written the same way (its ``H3 = 2 pi (F v - G/4) v`` is minus Theodorsen's
``H3*``), and BB3's ``h3`` tends to the static ``dCl`` at high ``V*`` so that
``H3* -> -dCl v^2``, the quasi-steady value for a lift slope ``dCl > 0``. So the
source's ``theta`` is ``rx`` by the right-hand rule with the wind along ``+y``, which is
nose-down. ``theta="nose-up"`` (``s = +1``) negates A1, A4, A5, A6, H2, H3, P2, P3: the
benchmark's "BB3 flip".

Each Polimi value is interpolated linearly in ``V*`` on its own points (linear in ``v``
is linear in ``V*``) and held constant outside them (the source's ``interp1d(kind=
"linear", fill_value=(first, last))``), then converted at the reduced velocity asked for.
That the source interpolates the Polimi values, not the converted ones, is inferred
from the data: on step 1.1c it gives 72.21 m/s against the published 72.3, where linear
interpolation of the converted values at the table points gives 70.87 (the SB table is
5 apart in ``V*`` and flutter sits between 10 and 15). The converted values are
piecewise quadratic, so the returned table samples them at every table point and at
most ``step`` (1 %) apart in between (linear between samples). Outside the table the
library's table would extrapolate linearly: ``pad=(lo, hi)`` extends the samples
(geometric grid) to ``lo`` and ``hi`` with the end Polimi values held, as the source.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from ..aero.derivatives import ALL_NAMES, FlutterDerivatives
from .errors import _choice, _fail

#: Torsion conventions of the source's ``theta`` in :func:`read_polimi_derivatives`.
THETA_CONVENTIONS = {"nose-down": -1.0, "nose-up": 1.0}

# Polimi letter+index -> the source's Scanlan-type name, and the factor in v = V*/(2 pi).
_POLIMI_TARGET = {
    **{f"h{i}": f"H{i}" for i in range(1, 7)},
    **{f"a{i}": f"A{i}" for i in range(1, 7)},
    "p1": "P5", "p2": "P2", "p3": "P3", "p4": "P6", "p5": "P1", "p6": "P4",
}
_POLIMI_FACTOR = {
    1: lambda v: -v, 2: lambda v: -v, 3: lambda v: v * v,
    4: lambda v: np.full_like(v, math.pi / 2), 5: lambda v: -v,
    6: lambda v: np.full_like(v, math.pi / 2),
}
# library value = sign * source value; "s" marks a factor of s (the theta sign).
_TO_LIBRARY = {
    "P4": (1, 0), "P6": (-1, 0), "P3": (-1, 1), "H6": (-1, 0), "H4": (1, 0), "H3": (1, 1),
    "A6": (-1, 1), "A4": (1, 1), "A3": (1, 0), "P1": (1, 0), "P5": (-1, 0), "P2": (-1, 1),
    "H5": (-1, 0), "H1": (1, 0), "H2": (1, 1), "A5": (-1, 1), "A1": (1, 1), "A2": (1, 0),
}


def polimi_to_library(name: str, v, value, theta: str = "nose-down") -> tuple[str, np.ndarray]:
    """One Polimi derivative at ``v = V*/(2 pi)`` as ``(library name, library values)``.

    Examples
    --------
    >>> polimi_to_library("a1", 1.0, 1.0)[0]
    'A1'
    >>> float(polimi_to_library("a1", 1.0, 1.0)[1])   # a1 > 0 -> A1* > 0 (nose-down theta)
    1.0
    >>> float(polimi_to_library("h3", 1.0, 1.0)[1])   # h3 > 0 -> H3* < 0
    -1.0
    """
    key = name.lower().rstrip("*")
    _choice("", "Polimi derivative", key, tuple(_POLIMI_TARGET))
    s = THETA_CONVENTIONS[_choice("", "theta convention", theta, tuple(THETA_CONVENTIONS))]
    target = _POLIMI_TARGET[key]
    v = np.asarray(v, dtype=float)
    wawi = _POLIMI_FACTOR[int(key[1])](v) * np.asarray(value, dtype=float)
    sign, with_s = _TO_LIBRARY[target]
    return target, sign * (s if with_s else 1.0) * wawi


def _polimi_table(path_or_table, deck):
    """``(where, {polimi name: (Vstar array, value array)})`` from a file or a mapping."""
    if isinstance(path_or_table, (str, Path)):
        path = Path(path_or_table)
        where = str(path)
        try:
            text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is not text
        except (OSError, UnicodeDecodeError) as err:
            _fail(where, f"cannot be read: {err}")
        if path.suffix.lower() == ".json":
            try:
                data = json.loads(text)
            except json.JSONDecodeError as err:
                _fail(where, f"not valid JSON: {err}")
            return where, _deck_of(where, data, deck)
        return where, _polimi_csv(where, text, deck)
    if isinstance(path_or_table, dict):
        return "<table>", _deck_of("<table>", path_or_table, deck)
    _fail("", f"path_or_table must be a path or a mapping, got {type(path_or_table).__name__}")


def _deck_of(where, data, deck):
    if not isinstance(data, dict) or not data:
        _fail(where, "expected a mapping {deck: {name: [[Vstar...], [values...]]}} or "
                     "{name: [[Vstar...], [values...]]}")
    if not all(isinstance(t, dict) for t in data.values()):
        table = data  # no deck level
    else:
        if deck is None:
            if len(data) != 1:
                _fail(where, f"holds decks {', '.join(sorted(data))}: pass deck=")
            deck = next(iter(data))
        if deck not in data:
            _fail(where, f"unknown deck {deck!r}; valid: {', '.join(sorted(data))}")
        table = data[deck]
    out = {}
    for name, pair in table.items():
        key = str(name).lower().rstrip("*")
        _choice(where, "Polimi derivative", key, tuple(_POLIMI_TARGET))
        try:
            x, y = (np.asarray(c, dtype=float) for c in pair)
        except (TypeError, ValueError):
            _fail(where, f"{name}: expected [[Vstar...], [values...]]")
        out[key] = (x, y)
    return out


def _polimi_csv(where, text, deck):
    rows = [r for r in csv.reader(io.StringIO(text)) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        _fail(where, "has no header line")
    header = [h.strip() for h in rows[0]]
    need = ("deck", "derivative_polimi")
    if not all(n in header for n in need) or "value" not in header or not any(
            h.lower().startswith("vstar") for h in header):
        _fail(where, f"header must have columns deck, derivative_polimi, Vstar=V/(fB), value; "
                     f"got {', '.join(header)}")
    i_deck, i_name, i_val = header.index("deck"), header.index("derivative_polimi"), \
        header.index("value")
    i_vs = next(i for i, h in enumerate(header) if h.lower().startswith("vstar"))
    i_v = next((i for i, h in enumerate(header) if h.lower().startswith("v=")), None)
    if len(rows) < 2:
        _fail(where, "has a header but no data rows (one row per deck, derivative and V*)")
    decks = sorted({r[i_deck] for r in rows[1:]})
    if deck is None:
        if len(decks) != 1:
            _fail(where, f"holds decks {', '.join(decks)}: pass deck=")
        deck = decks[0]
    if deck not in decks:
        _fail(where, f"unknown deck {deck!r}; valid: {', '.join(decks)}")
    out: dict[str, tuple[list, list]] = {}
    for line, r in enumerate(rows[1:], start=2):
        if r[i_deck] != deck:
            continue
        try:
            vs, val = float(r[i_vs]), float(r[i_val])
        except (ValueError, IndexError):
            _fail(where, f"row {line}: Vstar and value must be numbers, got {r!r}")
        if i_v is not None:
            try:
                v = float(r[i_v])
            except (ValueError, IndexError):
                _fail(where, f"row {line}: column {header[i_v]} must be a number "
                             f"(Vstar/(2 pi) = {vs / (2 * math.pi):.8g}), got "
                             f"{r[i_v] if i_v < len(r) else 'nothing'!r}")
            if abs(v - vs / (2 * math.pi)) > 1e-6 * max(1.0, vs):
                _fail(where, f"row {line}: v = {r[i_v]} is not Vstar/(2 pi) = "
                             f"{vs / (2 * math.pi):.8g}")
        key = r[i_name].strip().lower().rstrip("*")
        _choice(where, "Polimi derivative", key, tuple(_POLIMI_TARGET))
        out.setdefault(key, ([], []))
        out[key][0].append(vs)
        out[key][1].append(val)
    return {k: (np.array(x), np.array(y)) for k, (x, y) in out.items()}


def read_polimi_derivatives(path_or_table, deck: str | None = None,
                            theta: str = "nose-down", *, pad=None,
                            step: float = 0.01) -> FlutterDerivatives:
    """Measured derivatives in the Politecnico di Milano notation, in the library's convention.

    Parameters
    ----------
    path_or_table : str, Path or mapping
        A CSV with columns ``deck, derivative_polimi, Vstar=V/(fB)[, v=V/(omega B)],
        value`` (``#`` lines are comments), a JSON file ``{deck: {"h1": [[Vstar...],
        [values...]], ...}}``, or such a mapping (with or without the deck level).
    deck : str, optional
        Which deck of a file holding several (``"BB3"``, ``"SB"``).
    theta : {"nose-down", "nose-up"}, optional
        The sign of the source's ``theta`` (module docstring): ``"nose-down"`` (default,
        what the IABSE data say) or ``"nose-up"`` (the benchmark's "BB3 flip").
    pad : (float, float), optional
        Reduced velocities ``(lo, hi)`` below and above the table at which the end values
        are repeated: the source's constant extrapolation, within ``[lo, hi]`` and beyond.
        Default: the table as measured (then outside it the library refuses, or with
        ``extrapolate=True`` extrapolates linearly).
    step : float, optional
        Relative spacing of the samples (default 0.01): the converted values are piecewise
        quadratic in ``V*`` (a linear Polimi value times ``v`` or ``v^2``); the returned
        table holds them at every table point exactly and at points at most a factor
        ``1 + step`` apart in between, and interpolates linearly (relative error of a
        ``v^2`` term about ``step^2/4``, 2.5e-5 by default).

    Returns
    -------
    FlutterDerivatives
        All 18 (those the table lacks are zero and not in ``given``), linear
        interpolation, ``source`` saying where from and what was converted.

    Raises
    ------
    BridgeCaseError
        (a :class:`ValueError`) naming the file: unknown deck, derivative or convention,
        a non-increasing or non-positive V*, a NaN, a bad ``pad``.
    """
    s_label = _choice("theta", "theta convention", theta, tuple(THETA_CONVENTIONS))
    where, table = _polimi_table(path_or_table, deck)
    if not table:
        _fail(where, f"no derivatives for deck {deck!r}")
    lib = _by_library_name(where, table)
    points = np.unique(np.round(np.concatenate([x for _, x, _ in lib.values()]), 9))
    if points.size < 2:
        _fail(where, "needs at least 2 distinct reduced velocities")
    step = float(step)
    if not 0 < step <= 0.5:
        _fail(where, f"step must be in (0, 0.5], got {step!r}")
    grid, padded = _samples(where, points, pad, step)
    v = grid / (2 * math.pi)
    rows = np.zeros((18, grid.size))
    for name, (key, x, y) in lib.items():
        # the source's rule: the Polimi values linear in V* (constant outside their own
        # range), then converted at the reduced velocity asked for
        rows[ALL_NAMES.index(name)] = polimi_to_library(key, v, np.interp(grid, x, y), s_label)[1]
    given = [n for n in ALL_NAMES if n in lib]
    measured = (float(points[0]), float(points[-1]))
    deck_label = f" deck {deck}" if deck else ""
    source = (
        f"{where}{deck_label}: Politecnico di Milano h*, a*, p* against V* = V/(fB), "
        f"measured V* {measured[0]:g}..{measured[1]:g}, converted to Scanlan & Tomko "
        f"(lift down, drag downwind, moment nose-up, heave down, lateral downwind) with the "
        f"source's theta {s_label} (s = {THETA_CONVENTIONS[s_label]:+g}): v = V*/(2 pi), "
        f"H1 = -v h1, H2 = -s v h2, H3 = s v^2 h3, H4 = (pi/2) h4, H5 = v h5, "
        f"H6 = -(pi/2) h6, A1 = -s v a1, A2 = -v a2, A3 = v^2 a3, A4 = s (pi/2) a4, "
        f"A5 = s v a5, A6 = -s (pi/2) a6, P1 = -v p5, P2 = s v p2, P3 = -s v^2 p3, "
        f"P4 = (pi/2) p6, P5 = v p1, P6 = -(pi/2) p4; each Polimi value linear in V* on its "
        f"own points and constant outside them, then converted, sampled at the union of the "
        f"points and in between at most {100 * step:g} % apart (linear between samples)"
        f"{padded}"
    )
    return FlutterDerivatives.from_array(grid, rows, given=given, interpolation="linear",
                                         source=source)


def _by_library_name(where, table) -> dict[str, tuple[str, np.ndarray, np.ndarray]]:
    """``{library name: (Polimi name, Vstar, values)}``, each column checked."""
    lib: dict[str, tuple[str, np.ndarray, np.ndarray]] = {}
    for key, (x, y) in table.items():
        if x.ndim != 1 or x.shape != y.shape or x.size < 1:
            _fail(where, f"{key}: Vstar and values must be 1-D of one length")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            _fail(where, f"{key}: NaN or infinite value")
        if np.any(x <= 0) or np.any(np.diff(x) <= 0):
            _fail(where, f"{key}: Vstar must be positive and strictly increasing, got {x.tolist()}")
        name = _POLIMI_TARGET[key]
        if name in lib:
            _fail(where, f"{key}: {name} given twice")
        lib[name] = (key, x, y)
    return lib


def _samples(where, points, pad, step: float) -> tuple[np.ndarray, str]:
    """The reduced velocities of the returned table, and the note on its padding.

    Every table point, points at most a factor ``1 + step`` apart in between and, with
    ``pad = (lo, hi)``, down to ``lo`` and up to ``hi`` the same way.
    """

    def geometric(a, b):  # a, b and points at most a factor (1 + step) apart
        n = max(1, int(math.ceil(math.log(b / a) / math.log1p(step))))
        return np.geomspace(a, b, n + 1)

    knots = points
    padded = ""
    if pad is not None:
        try:
            lo, hi = (float(p) for p in pad)
        except (TypeError, ValueError):
            _fail(where, f"pad must be two reduced velocities (lo, hi), got {pad!r}")
        if not (0 < lo < points[0] and hi > points[-1]):
            _fail(where, f"pad = ({lo:g}, {hi:g}) must satisfy 0 < lo < {points[0]:g} and "
                         f"hi > {points[-1]:g} (the measured range)")
        knots = np.concatenate([[lo], points, [hi]])
        padded = (f"; extended to U_red = {lo:g}..{hi:g} with the end values of the Polimi "
                  f"table held constant")
    grid = np.concatenate([geometric(a, b)[:-1] for a, b in zip(knots[:-1], knots[1:])]
                          + [knots[-1:]])
    return grid, padded
