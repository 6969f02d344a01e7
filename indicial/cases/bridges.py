"""Bridge cases: measured derivatives in the Polimi notation, FE mode shapes, shipped benchmarks.

Library convention (every structure, shape and derivative this module returns):

* lateral ``p`` positive **downwind** [m], heave ``y`` positive **downwards** [m],
  torsion ``alpha`` positive **nose-up** (it increases the angle of attack) [rad];
* flutter derivatives in Scanlan & Tomko's convention (lift positive downwards, drag
  downwind, moment nose-up) against ``U_red = U / (f B)``:

  .. math::

      L &= qB[K H_1 \\dot y/U + K H_2 B\\dot\\alpha/U + K^2 H_3 \\alpha + K^2 H_4 y/B
            + K H_5 \\dot p/U + K^2 H_6 p/B],\\\\
      D &= qB[K P_1 \\dot p/U + K P_2 B\\dot\\alpha/U + K^2 P_3 \\alpha + K^2 P_4 p/B
            + K P_5 \\dot y/U + K^2 P_6 y/B],\\\\
      M &= qB^2[K A_1 \\dot y/U + K A_2 B\\dot\\alpha/U + K^2 A_3 \\alpha + K^2 A_4 y/B
            + K A_5 \\dot p/U + K^2 A_6 p/B],

  ``q = rho U^2 / 2``, ``K = omega B / U``.

Three readers and one loader:

* :func:`read_polimi_derivatives`: the Politecnico di Milano notation ``h1*..h6*``,
  ``a1*..a6*``, ``p1*..p6*`` against ``V* = V/(f B)`` (the IABSE TG3.1 benchmark's
  tables), converted to the library's 18 derivatives;
* :func:`read_mode_shapes`: FE mode shapes in a CSV (``node,x,y,z,mode,f_Hz,ux,uy,uz,
  rx,ry,rz``) under a named axis convention (:data:`MODE_CONVENTIONS`);
* :func:`read_bridge_case`: a case file (TOML with a top-level ``[bridge]`` table), the
  shipped ones by name (:func:`shipped_bridge_cases`): ``iabse-1.1a``, ``iabse-1.1c``,
  ``iabse-2a``, ``flutterbridge-1``, ``flutterbridge-2``.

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
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..aero.derivatives import ALL_NAMES, ExactDerivatives, FlutterDerivatives

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "BridgeCase",
    "BridgeCaseError",
    "MODE_CONVENTIONS",
    "THETA_CONVENTIONS",
    "flutterbridge_derivatives",
    "flutterbridge_load_model",
    "flat_plate_benchmark",
    "polimi_to_library",
    "parse_bridge_case",
    "read_bridge_case",
    "read_mode_shapes",
    "read_polimi_derivatives",
    "shipped_bridge_cases",
]

#: Torsion conventions of the source's ``theta`` in :func:`read_polimi_derivatives`.
THETA_CONVENTIONS = {"nose-down": -1.0, "nose-up": 1.0}

#: Mode-shape conventions: label -> signs applied to the columns ``(uy, uz, rx)`` to give
#: the library's ``(p downwind, y down, alpha nose-up)``.
MODE_CONVENTIONS = {
    # x along the span, y horizontal, z up, the mean wind along +y, rx by the right-hand
    # rule: a positive rx lifts the downwind (+y) edge, i.e. it is NOSE-DOWN.
    "z-up/wind+y/rx-right-hand": (1.0, -1.0, -1.0),
    # the same axes with the wind along -y: downwind is -y, and rx > 0 lifts the
    # upwind (+y) edge, i.e. it is nose-up.
    "z-up/wind-y/rx-right-hand": (-1.0, -1.0, 1.0),
    # y downwind, z up and the rx column holding the nose-up torsion. This is also the
    # IABSE 2a benchmark's recipe (its "BB3 flip" = rx -> -rx on the shapes of the first
    # label) and FlutterBridge_FD's (y, z, theta) convention.
    "z-up/wind+y/rx-nose-up": (1.0, -1.0, 1.0),
    # the library's own: uy downwind, uz downwards, rx nose-up.
    "library": (1.0, 1.0, 1.0),
}

_CSV_COLUMNS = ("node", "x", "y", "z", "mode", "f_Hz", "ux", "uy", "uz", "rx", "ry", "rz")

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


class BridgeCaseError(ValueError):
    """A bridge case, mode-shape or derivative file that cannot be used (one line)."""


def _fail(where, message: str):
    raise BridgeCaseError(f"{where}: {message}" if where else message)


def _choice(where, what: str, value, options):
    if value not in options:
        _fail(where, f"unknown {what} {value!r}; valid: {', '.join(repr(o) for o in options)}")
    return value


# --------------------------------------------------------------------------- derivatives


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
            text = path.read_text(encoding="utf-8")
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
        if i_v is not None and abs(float(r[i_v]) - vs / (2 * math.pi)) > 1e-6 * max(1.0, vs):
            _fail(where, f"row {line}: v = {r[i_v]} is not Vstar/(2 pi) = {vs / (2 * math.pi):.8g}")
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
    points = np.unique(np.round(np.concatenate([x for _, x, _ in lib.values()]), 9))
    if points.size < 2:
        _fail(where, "needs at least 2 distinct reduced velocities")
    step = float(step)
    if not 0 < step <= 0.5:
        _fail(where, f"step must be in (0, 0.5], got {step!r}")

    def geometric(a, b):  # a, b and points at most a factor (1 + step) apart
        n = max(1, int(math.ceil(math.log(b / a) / math.log1p(step))))
        return np.geomspace(a, b, n + 1)

    measured = (float(points[0]), float(points[-1]))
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
    v = grid / (2 * math.pi)
    rows = np.zeros((18, grid.size))
    for name, (key, x, y) in lib.items():
        # the source's rule: the Polimi values linear in V* (constant outside their own
        # range), then converted at the reduced velocity asked for
        rows[ALL_NAMES.index(name)] = polimi_to_library(key, v, np.interp(grid, x, y), s_label)[1]
    given = [n for n in ALL_NAMES if n in lib]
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


# --------------------------------------------------------------------------- mode shapes


def _convention_signs(label: str, where: str = "convention") -> np.ndarray:
    if label not in MODE_CONVENTIONS:
        _fail(where, f"unknown mode-shape convention {label!r}; valid: "
                     f"{', '.join(repr(k) for k in MODE_CONVENTIONS)}")
    return np.array(MODE_CONVENTIONS[label])


def read_mode_shapes(path, convention: str, *, modes=None):
    """FE mode shapes at the deck nodes, in the library's convention.

    Parameters
    ----------
    path : str or Path
        A CSV with the columns ``node,x,y,z,mode,f_Hz,ux,uy,uz,rx,ry,rz`` (one row per
        node and mode, ``#`` lines are comments), translations in m and rotations in rad
        per unit modal coordinate.
    convention : str
        How the file's axes relate to the wind (:data:`MODE_CONVENTIONS`), e.g.
        ``"z-up/wind+y/rx-right-hand"``: ``p = uy``, ``y = -uz``, ``alpha = -rx``.
    modes : sequence of int, optional
        The mode numbers to keep (default all, in increasing order).

    Returns
    -------
    x : ndarray, shape (n_nodes,)
        Node positions along the span [m], increasing.
    shapes : ndarray, shape (N, 3, n_nodes)
        ``(p, y, alpha)`` per mode and node, library convention.
    f : ndarray, shape (N,)
        The modes' natural frequencies [Hz].

    Raises
    ------
    BridgeCaseError
        (a :class:`ValueError`), one line naming the file: unknown convention label
        (listing the valid ones), missing columns, a mode whose nodes or positions differ
        from the others', a NaN, a torsion column that looks like degrees (a mode whose
        largest ``|rx|`` exceeds ``pi/2`` and its largest translation in m), a mode with
        two frequencies.
    """
    where = str(path)
    signs = _convention_signs(convention)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        _fail(where, f"cannot be read: {err}")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        _fail(where, "has no header line")
    header = [h.strip() for h in lines[0].split(",")]
    missing = [c for c in _CSV_COLUMNS if c not in header]
    if missing:
        _fail(where, f"missing columns {', '.join(missing)} (need {','.join(_CSV_COLUMNS)})")
    col = {c: header.index(c) for c in _CSV_COLUMNS}
    data = []
    for n, ln in enumerate(lines[1:], start=2):
        cells = ln.split(",")
        try:
            data.append([float(cells[col[c]]) for c in _CSV_COLUMNS])
        except (ValueError, IndexError):
            _fail(where, f"data line {n}: expected {len(header)} numbers, got {ln!r}")
    if not data:
        _fail(where, "has no data rows")
    A = np.array(data)
    bad = ~np.isfinite(A)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        _fail(where, f"NaN or infinite {_CSV_COLUMNS[c]} at node {A[r, 0]:g} of mode "
                     f"{A[r, 4]:g}")
    numbers = np.unique(A[:, 4]).astype(int)
    if modes is not None:
        wanted = [int(m) for m in modes]
        unknown = sorted(set(wanted) - set(numbers.tolist()))
        if unknown:
            _fail(where, f"has no mode {unknown[0]} (modes: {numbers.min()}..{numbers.max()})")
        numbers = np.array(wanted)
    x_ref = nodes_ref = None
    shapes, freqs = [], []
    for m in numbers:
        rows = A[A[:, 4] == m]
        rows = rows[np.argsort(rows[:, 0], kind="stable")]
        if x_ref is None:
            nodes_ref, x_ref, first = rows[:, 0], rows[:, 1], m
        elif rows.shape[0] != nodes_ref.size:
            _fail(where, f"mode {m} has {rows.shape[0]} nodes but mode {first} has "
                         f"{nodes_ref.size}: every mode needs every node position")
        elif not (np.array_equal(rows[:, 0], nodes_ref) and np.allclose(rows[:, 1], x_ref,
                                                                          rtol=0, atol=1e-9)):
            _fail(where, f"mode {m}'s nodes or positions x differ from mode {first}'s")
        f = np.unique(rows[:, 5])
        if f.size != 1:
            _fail(where, f"mode {m} has several frequencies f_Hz {f.tolist()}")
        if f[0] <= 0:
            _fail(where, f"mode {m} has f_Hz = {f[0]:g}, must be > 0")
        rx = rows[:, 9]  # columns in _CSV_COLUMNS order
        rot, trans = np.abs(rx).max(), np.abs(rows[:, 6:9]).max()
        if rot > math.pi / 2 and rot > trans:
            _fail(where, f"mode {m} has |rx| up to {rot:.4g} (> pi/2, and more than its largest "
                         f"translation {trans:.4g} m): rotations must be in radians, not degrees")
        shapes.append(np.vstack([signs[0] * rows[:, 7], signs[1] * rows[:, 8],
                                 signs[2] * rows[:, 9]]))
        freqs.append(f[0])
    if x_ref.size < 2 or np.any(np.diff(x_ref) <= 0):
        _fail(where, "node positions x must be strictly increasing with the node number")
    return x_ref.copy(), np.array(shapes), np.array(freqs)


# --------------------------------------------------------------------------- aerodynamics


def flat_plate_benchmark(pitch_inertia: bool = False, a: float = 0.0) -> ExactDerivatives:
    """Theodorsen's flat-plate derivatives, optionally without the pitch apparent inertia.

    ``pitch_inertia=True`` is :func:`indicial.theodorsen_derivatives` (complete); the
    default leaves out the ``pi (1/8 + a^2)/8`` of A3* (the ``K^2/32`` of
    ``A3* = pi/(2K^2) (K^2/32 + F - K G/4)``), as the IABSE TG3.1 benchmark's flat plate
    does.
    """
    from ..aero.derivatives import theodorsen_derivatives

    full = theodorsen_derivatives(a)
    if pitch_inertia:
        return full
    inertia = math.pi * (0.125 + a * a) / 8

    def evaluate(U_red):
        v = np.array(full.function(U_red), dtype=float)
        v[6] = v[6] - inertia
        return v

    return ExactDerivatives(
        evaluate, source=full.source + ", without the pitch apparent inertia pi(1/8+a^2)/8 "
        "in A3* (the IABSE TG3.1 benchmark's flat plate)", elastic_axis=a)


def _flat_plate_load_model(pitch_inertia: bool, a: float = 0.0):
    from ..aero.formulations import thin_airfoil
    from ..aero.loads import LoadModel

    model = thin_airfoil(a)
    if pitch_inertia:
        return model
    rate = np.array(model.rate, dtype=float)
    rate[1, 2] = 0.0  # moment from the pitch acceleration: -(pi/2)(1/8 + a^2)
    return LoadModel(terms=model.terms, direct=model.direct, rate=rate,
                     name=model.name + ", without the pitch apparent inertia",
                     elastic_axis=a)


def quasi_steady_derivatives(B: float, D: float, Cd: float, dCd: float, Cl: float,
                             dCl: float, Cm: float, dCm: float,
                             k_theta: float = 0.25) -> ExactDerivatives:
    """Quasi-steady flutter derivatives (all 18) from static coefficients, for decks without tests.

    The slopes are per radian of the angle of attack (nose-up), the drag coefficient
    normalised by the depth ``D``, lift and moment by ``B``; ``k_theta`` places the
    point whose vertical velocity sets the angle of attack (a quarter chord by default).
    The formulas are those of :func:`flutterbridge_derivatives` (Jain, Jones & Scanlan
    1996); as ``U_red -> inf`` they are the flat plate's limits when ``dCl = 2 pi``,
    ``dCm = pi/2`` and the other coefficients are 0 (tested).

    Examples
    --------
    >>> from indicial.cases.bridges import quasi_steady_derivatives
    >>> qs = quasi_steady_derivatives(31.0, 4.0, 0.0, 0.0, 0.0, 6.283185307179586, 0.0, 1.5707963267948966)
    >>> round(float(qs.values(10.0)[0]), 4)  # H1* = -U_red, Theodorsen's with F = 1
    -10.0
    """
    return flutterbridge_derivatives(B, D, Cd, dCd, Cl, dCl, Cm, dCm, k_theta)


def flutterbridge_derivatives(B: float, D: float, Cd: float, dCd: float, Cl: float,
                              dCl: float, Cm: float, dCm: float,
                              k_theta: float = 0.25) -> ExactDerivatives:
    """FlutterBridge_FD's quasi-steady model as the library's 18 derivatives.

    The source's forces on (lateral y downwind, vertical z up, torsion theta nose-up)
    are ``F = U^2 Ka0 q + U Ca0 q'`` (E. Cheynet's FlutterBridge_FD, its
    ``flutterFD.m``); with ``p = y``, ``y_lib = -z``, ``alpha = theta`` and ``v = 1/K =
    U_red/(2 pi)``:
    ``P1 = -2 (D/B) Cd v``, ``P2 = -k ((D/B) dCd - Cl) v``, ``P3 = (D/B) dCd v^2``,
    ``P5 = ((D/B) dCd - Cl) v``, ``H1 = -(dCl + (D/B) Cd) v``,
    ``H2 = k (dCl + (D/B) Cd) v``, ``H3 = -dCl v^2``, ``H5 = 2 Cl v``,
    ``A1 = dCm v``, ``A2 = -k dCm v``, ``A3 = dCm v^2``, ``A5 = -2 Cm v``; P4, P6, H4,
    H6, A4, A6 are zero. ``k = kTheta`` (1/4 in the source).
    """
    r = D / B

    def evaluate(U_red):
        v = np.asarray(U_red, dtype=float) / (2 * math.pi)
        z = np.zeros_like(v)
        vals = {
            "H1": -(dCl + r * Cd) * v, "H2": k_theta * (dCl + r * Cd) * v, "H3": -dCl * v**2,
            "H4": z, "A1": dCm * v, "A2": -k_theta * dCm * v, "A3": dCm * v**2, "A4": z,
            "H5": 2 * Cl * v, "H6": z, "A5": -2 * Cm * v, "A6": z,
            "P1": -2 * r * Cd * v, "P2": -k_theta * (r * dCd - Cl) * v, "P3": r * dCd * v**2,
            "P4": z, "P5": (r * dCd - Cl) * v, "P6": z,
        }
        return np.stack([vals[n] for n in ALL_NAMES])

    return ExactDerivatives(
        evaluate,
        source=(f"quasi-steady (FlutterBridge_FD, Jain, Jones & Scanlan 1996): B = {B:g}, "
                f"D = {D:g}, Cd = {Cd:g}, dCd = {dCd:g}, Cl = {Cl:g}, dCl = {dCl:g}, "
                f"Cm = {Cm:g}, dCm = {dCm:g}, kTheta = {k_theta:g}"),
    )


def flutterbridge_load_model(B: float, D: float, Cd: float, dCd: float, Cl: float,
                             dCl: float, Cm: float, dCm: float, k_theta: float = 0.25):
    """FlutterBridge_FD's quasi-steady model as a memoryless :class:`~indicial.LoadModel`.

    No indicial terms, only the ``direct`` matrix (forces lift up, moment nose-up, drag
    downwind over ``q B^n``; inputs ``w = y'/U``, ``alpha``, ``theta = b alpha'/U``,
    ``v = p'/U``), so that its derivatives are :func:`flutterbridge_derivatives` exactly
    and the state space (:func:`indicial.flutter_onset`) needs no lag states.
    """
    from ..aero.loads import LoadModel

    r, k = D / B, k_theta
    direct = np.array([
        [dCl + r * Cd, dCl, -2 * k * (dCl + r * Cd), -2 * Cl],     # lift (up)
        [dCm, dCm, -2 * k * dCm, -2 * Cm],                          # moment (nose-up)
        [r * dCd - Cl, r * dCd, -2 * k * (r * dCd - Cl), -2 * r * Cd],  # drag (downwind)
    ])
    return LoadModel(terms=(), direct=direct, name="quasi-steady (FlutterBridge_FD)")


# --------------------------------------------------------------------------- cases


@dataclass(frozen=True, eq=False)
class BridgeCase:
    """A bridge (or section) case: structure, aerodynamics, air and provenance.

    Attributes
    ----------
    name : str
    structure : Section, Section3 or ModalStructure
        Library convention (module docstring).
    aerodynamics : FlutterDerivatives or ExactDerivatives
        For p-k (:func:`indicial.eigen_flutter`): measured tables, the flat plate's
        exact derivatives, or a quasi-steady model.
    rho : float
        Air density [kg/m^3].
    damping : float or tuple of float
        Structural damping ratio(s) the structure was built with [-].
    source, licence : str
        Where the data come from, and the licence notice they ship under.
    notes : tuple of str
        Every convention decision, one sentence each.
    load_model : LoadModel or None
        A time-domain load model for the state space, where one exists: the flat
        plate's thin airfoil with Jones' Wagner function, or the quasi-steady model's
        memoryless matrix; ``None`` for measured tables (fit one with
        :func:`indicial.fit_load_model`).
    published : dict
        Published results of the source, for comparison (e.g. ``flutter_speed``).
    path : Path or None
        The case file read.
    measured_range : (float, float) or None
        The reduced velocities the measured derivatives cover (a padded table holds
        more); ``None`` for formulas.
    """

    name: str
    structure: Any
    aerodynamics: Any
    rho: float
    damping: Any
    source: str
    licence: str
    notes: tuple[str, ...] = ()
    load_model: Any = None
    published: dict = field(default_factory=dict)
    description: str = ""
    path: Path | None = None
    measured_range: tuple[float, float] | None = None


def _case_folder():
    from importlib.resources import files

    return files("indicial.cases") / "shipped"


def shipped_bridge_cases() -> dict[str, Path]:
    """The shipped bridge case files by name (each in its own folder under ``indicial/cases/shipped/``).

    Examples
    --------
    >>> sorted(shipped_bridge_cases())
    ['flutterbridge-1', 'flutterbridge-2', 'iabse-1.1a', 'iabse-1.1c', 'iabse-2a']
    """
    out = {}
    for sub in _case_folder().iterdir():
        if sub.is_dir():
            toml = sub / f"{sub.name}.toml"
            if toml.is_file():
                out[sub.name] = Path(str(toml))
    return out


class _Keys:
    """Typed access to the [bridge] table; every error names the file and the key."""

    def __init__(self, where):
        self.where = where

    def fail(self, key, message):
        _fail(self.where, f"key '{key}' {message}")

    def table(self, data, key, required=True):
        if key.split(".")[-1] not in data:
            if required:
                _fail(self.where, f"missing table [{key}]")
            return None
        value = data[key.split(".")[-1]]
        if not isinstance(value, dict):
            self.fail(key, f"must be a table, got {value!r}")
        return value

    def number(self, data, prefix, key, *, positive=False, default=None, required=True):
        full = f"{prefix}.{key}"
        if key not in data:
            if required and default is None:
                _fail(self.where, f"missing key '{full}'")
            return default
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(full, f"must be a finite number, got {value!r}")
        if positive and value <= 0:
            self.fail(full, f"= {value!r} must be > 0")
        return float(value)

    def numbers(self, data, prefix, key, n=None, *, positive=False):
        full = f"{prefix}.{key}"
        if key not in data:
            _fail(self.where, f"missing key '{full}'")
        value = data[key]
        if not isinstance(value, list) or not value:
            self.fail(full, f"must be a non-empty array of numbers, got {value!r}")
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                self.fail(f"{full}[{i}]", f"= {v!r} must be a finite number")
            if positive and v <= 0:
                self.fail(f"{full}[{i}]", f"= {v!r} must be > 0")
        if n is not None and len(value) != n:
            self.fail(full, f"has {len(value)} values, expected {n} (one per mode)")
        return np.array(value, dtype=float)

    def string(self, data, prefix, key, default=None, options=None):
        full = f"{prefix}.{key}" if prefix else key
        if key not in data:
            if default is None:
                _fail(self.where, f"missing key '{full}'")
            return default
        value = data[key]
        if not isinstance(value, str):
            self.fail(full, f"must be a string, got {value!r}")
        if options is not None and value not in options:
            self.fail(full, f"= {value!r} is unknown; valid: {', '.join(repr(o) for o in options)}")
        return value

    def flag(self, data, prefix, key, default):
        if key not in data:
            return default
        value = data[key]
        if not isinstance(value, bool):
            self.fail(f"{prefix}.{key}", f"must be true or false, got {value!r}")
        return value


_KINDS = ("section", "section3", "modal")
_AERO = ("flat-plate", "polimi", "quasi-steady")


def _resolve(name_or_path) -> Path:
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = shipped_bridge_cases()
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    raise BridgeCaseError(
        f"bridge case {str(name_or_path)!r} not found (give a path to a .toml file, or the "
        f"name of a shipped bridge case: {', '.join(sorted(shipped))})")


def read_bridge_case(name_or_path, *, pitch_inertia: bool | None = None,
                     mode_convention: str | None = None, theta: str | None = None,
                     damping: float | None = None, modes=None) -> BridgeCase:
    """Read a bridge case file (TOML with a top-level ``[bridge]`` table).

    Parameters
    ----------
    name_or_path : str or Path
        A path, or a shipped case: ``"iabse-1.1a"``, ``"iabse-1.1c"``, ``"iabse-2a"``,
        ``"flutterbridge-1"``, ``"flutterbridge-2"`` (:func:`shipped_bridge_cases`).
    pitch_inertia : bool, optional
        Flat-plate cases only: include the pitch apparent inertia (the ``K^2/32`` of A3*,
        complete Theodorsen) or not (the benchmark's flat plate). Default: the file's
        ``aerodynamics.pitch_inertia`` (``false`` in ``iabse-1.1a``).
    mode_convention : str, optional
        Modal cases only: read the mode-shape CSV under this label instead of the
        file's ``modes.convention`` (:data:`MODE_CONVENTIONS`). For ``iabse-2a``,
        ``"z-up/wind+y/rx-right-hand"`` is the physical reading without the benchmark's
        flip.
    theta : {"nose-down", "nose-up"}, optional
        Polimi cases only: the source's theta sign (:func:`read_polimi_derivatives`)
        instead of the file's ``aerodynamics.theta``.
    damping : float, optional
        One structural damping ratio for every mode or DoF instead of the file's.
    modes : sequence of int, optional
        Modal cases only: the dry modes to keep (numbers as in the mode-shape file,
        from 1), e.g. ``(3, 9)``.

    Returns
    -------
    BridgeCase

    Raises
    ------
    BridgeCaseError
        (a :class:`ValueError`), one line naming the file and the key.
    """
    path = _resolve(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        _fail(str(path), f"cannot be read: {err}")
    return parse_bridge_case(text, path, pitch_inertia=pitch_inertia,
                             mode_convention=mode_convention, theta=theta, damping=damping,
                             modes=modes)


_KEYS = {
    "bridge": ("name", "kind", "description", "source", "licence", "rho", "damping", "B",
               "notes", "published", "structure", "modes", "aerodynamics", "wind"),
    "bridge.structure": ("m", "I", "a", "f_lateral", "f_heave", "f_torsion", "k_lateral",
                         "k_heave", "k_torsion"),
    "bridge.modes": ("file", "convention", "modal_mass", "modal_stiffness", "names"),
    "bridge.aerodynamics": ("kind", "pitch_inertia", "file", "deck", "theta", "pad", "D",
                            "static", "Cd", "dCd", "Cl", "dCl", "Cm", "dCm", "k_theta"),
    # the buffeting forces' static coefficients (read_buffeting_case)
    "bridge.aerodynamics.static": ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm", "D"),
    # read by indicial.wind.buffeting.read_buffeting_case: Turbulence's keys, the admittance
    # and the default response positions along a bridge [m]
    "bridge.wind": ("kind", "Iu", "Iw", "Lu", "Lw", "Cu", "Cw", "admittance", "nodes"),
}


def parse_bridge_case(text: str, path=None, **options) -> BridgeCase:
    """A bridge case from TOML text; ``path`` names it in errors and anchors relative files.

    ``options`` are those of :func:`read_bridge_case`. This is the entry point for
    :mod:`indicial.cases.sections` to dispatch to when a file has a top-level ``[bridge]`` table.
    """
    from ..structure.section import Section
    from ..structure.modal import ModalStructure, Section3

    pitch_inertia = options.pop("pitch_inertia", None)
    mode_convention = options.pop("mode_convention", None)
    theta = options.pop("theta", None)
    damping = options.pop("damping", None)
    modes = options.pop("modes", None)
    if options:
        raise TypeError(f"unexpected options {sorted(options)}")
    path = Path(path) if path is not None else Path("<bridge case>")
    where = str(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        _fail(where, f"not valid TOML: {err}")
    k = _Keys(where)
    if "bridge" not in data:
        _fail(where, "has no [bridge] table (not a bridge case file; section cases are read "
                     "by indicial.cases.sections.read_case)")
    extra = sorted(set(data) - {"bridge"})
    if extra:
        _fail(where, f"unknown top-level key '{extra[0]}' (a bridge case holds only [bridge])")
    b = k.table(data, "bridge")
    for prefix, valid in _KEYS.items():
        sub = b
        for part in prefix.split(".")[1:]:
            sub = sub.get(part) if isinstance(sub, dict) else None
        if isinstance(sub, dict):
            unknown = sorted(set(sub) - set(valid))
            if unknown:
                _fail(where, f"unknown key '{prefix}.{unknown[0]}'; valid: {', '.join(valid)}")
    name = k.string(b, "bridge", "name", default=path.stem)
    kind = k.string(b, "bridge", "kind", options=_KINDS)
    rho = k.number(b, "bridge", "rho", positive=True)
    zeta = k.number(b, "bridge", "damping")
    if not 0 <= zeta < 1:
        k.fail("bridge.damping", f"= {zeta!r} must be in [0, 1)")
    if damping is not None:
        if isinstance(damping, bool) or not isinstance(damping, (int, float)) or \
                not 0 <= damping < 1:
            _fail("damping", f"must be a number in [0, 1), got {damping!r}")
        zeta = float(damping)
    B = k.number(b, "bridge", "B", positive=True)
    source = k.string(b, "bridge", "source")
    licence = k.string(b, "bridge", "licence")
    description = k.string(b, "bridge", "description", default="")
    notes = b.get("notes", [])
    if not isinstance(notes, list) or not all(isinstance(n, str) for n in notes):
        k.fail("bridge.notes", "must be an array of strings")
    published = k.table(b, "bridge.published", required=False) or {}
    a = 0.0

    if kind in ("section", "section3"):
        if modes is not None or mode_convention is not None:
            _fail("modes" if modes is not None else "mode_convention",
                  f"applies to modal cases only; {name!r} is a {kind}")
        s = k.table(b, "bridge.structure")
        m = k.number(s, "bridge.structure", "m", positive=True)
        I = k.number(s, "bridge.structure", "I", positive=True)  # noqa: E741
        a = k.number(s, "bridge.structure", "a", default=0.0, required=False)
        f_h = k.number(s, "bridge.structure", "f_heave", positive=True)
        f_t = k.number(s, "bridge.structure", "f_torsion", positive=True)
        for key, mass, f in (("k_heave", m, f_h), ("k_torsion", I, f_t)):
            kk = k.number(s, "bridge.structure", key, required=False, default=None)
            if kk is not None and not math.isclose(math.sqrt(kk / mass) / (2 * math.pi), f,
                                                   rel_tol=1e-6):
                k.fail(f"bridge.structure.{key}", f"= {kk!r} gives "
                       f"{math.sqrt(kk / mass) / (2 * math.pi):.6g} Hz, not the listed {f:g} Hz")
        try:
            if kind == "section":
                structure = Section(m, I, f_h, f_t, zeta, zeta, B, a=a)
            else:
                f_l = k.number(s, "bridge.structure", "f_lateral", positive=True)
                kl = k.number(s, "bridge.structure", "k_lateral", required=False, default=None)
                if kl is not None and not math.isclose(math.sqrt(kl / m) / (2 * math.pi), f_l,
                                                       rel_tol=1e-6):
                    k.fail("bridge.structure.k_lateral", f"= {kl!r} does not give {f_l:g} Hz")
                structure = Section3(m, I, f_l, f_h, f_t, zeta, zeta, zeta, B, a=a)
        except BridgeCaseError:
            raise
        except ValueError as err:
            _fail(where, f"[bridge.structure]: {err}")
    else:
        md = k.table(b, "bridge.modes")
        csv_name = k.string(md, "bridge.modes", "file")
        label = mode_convention or k.string(md, "bridge.modes", "convention")
        _convention_signs(label, f"{where}: key 'bridge.modes.convention'"
                          if mode_convention is None else "mode_convention")
        csv_path = path.parent / csv_name
        x, shapes, f = read_mode_shapes(csv_path, label)
        N = f.size
        mm = k.numbers(md, "bridge.modes", "modal_mass", N, positive=True)
        ks = k.numbers(md, "bridge.modes", "modal_stiffness", N, positive=True) \
            if "modal_stiffness" in md else None
        names = md.get("names")
        if names is not None and (not isinstance(names, list) or len(names) != N):
            k.fail("bridge.modes.names", f"must be {N} strings (one per mode)")
        if modes is not None:
            try:
                keep = [int(j) for j in modes]
            except (TypeError, ValueError):
                _fail("modes", f"must be mode numbers, got {modes!r}")
            bad = [j for j in keep if not 1 <= j <= N]
            if bad or not keep or len(set(keep)) != len(keep):
                _fail("modes", f"must be distinct mode numbers in 1..{N}, got {list(modes)!r}")
            idx = np.array(keep) - 1
            shapes, f, mm = shapes[idx], f[idx], mm[idx]
            ks = None if ks is None else ks[idx]
            names = [f"mode {j}" for j in keep] if names is None else [names[j - 1] for j in keep]
            N = idx.size
        if ks is not None:
            fk = np.sqrt(ks / mm) / (2 * np.pi)
            bad = np.flatnonzero(~np.isclose(fk, f, rtol=1e-6, atol=0))
            if bad.size:
                j = bad[0]
                k.fail(f"bridge.modes.modal_stiffness[{j}]",
                       f"/ modal_mass gives {fk[j]:.6g} Hz, not mode {j + 1}'s {f[j]:g} Hz "
                       f"in {csv_name}")
        try:
            structure = ModalStructure.from_modes(
                x, shapes, f, zeta, mm, B, names=names, name=name)
        except ValueError as err:
            _fail(where, f"[bridge.modes] with {csv_name}: {err}")

    ad = k.table(b, "bridge.aerodynamics")
    akind = k.string(ad, "bridge.aerodynamics", "kind", options=_AERO)
    load_model = None
    measured = None
    if akind == "flat-plate":
        with_inertia = k.flag(ad, "bridge.aerodynamics", "pitch_inertia", False) \
            if pitch_inertia is None else bool(pitch_inertia)
        aero = flat_plate_benchmark(with_inertia, a)
        load_model = _flat_plate_load_model(with_inertia, a)
    elif akind == "polimi":
        table = path.parent / k.string(ad, "bridge.aerodynamics", "file")
        deck = k.string(ad, "bridge.aerodynamics", "deck")
        th = theta or k.string(ad, "bridge.aerodynamics", "theta",
                               options=tuple(THETA_CONVENTIONS))
        pad = ad.get("pad")
        if pad is not None and (not isinstance(pad, list) or len(pad) != 2):
            k.fail("bridge.aerodynamics.pad", f"must be [lo, hi], got {pad!r}")
        aero = read_polimi_derivatives(table, deck, th, pad=pad)
        measured = read_polimi_derivatives(table, deck, th).U_red_range
    else:
        p = "bridge.aerodynamics"
        coeffs = {c: k.number(ad, p, c) for c in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm")}
        depth = k.number(ad, p, "D", positive=True)
        k_theta = k.number(ad, p, "k_theta", default=0.25, required=False)
        aero = flutterbridge_derivatives(B, depth, **coeffs, k_theta=k_theta)
        load_model = flutterbridge_load_model(B, depth, **coeffs, k_theta=k_theta)
    return BridgeCase(
        name=name, structure=structure, aerodynamics=aero, rho=rho, damping=zeta,
        source=source, licence=licence, notes=tuple(notes), load_model=load_model,
        published=dict(published), description=description, path=path,
        measured_range=measured,
    )
