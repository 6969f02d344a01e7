"""FE mode shapes at the deck nodes, read in the library's convention.

:func:`read_mode_shapes` reads a CSV (``node,x,y,z,mode,f_Hz,ux,uy,uz,rx,ry,rz``) under
a named axis convention (:data:`MODE_CONVENTIONS`) and returns the shapes as lateral
``p`` downwind, heave ``y`` downwards and torsion ``alpha`` nose-up (the convention of
:mod:`indicial.cases.bridges`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import _fail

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
        from the others', a NaN, rotations that look like degrees in any mode of the
        file (:func:`_check_radians`), a mode with two frequencies.
    """
    where = str(path)
    signs = _convention_signs(convention)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")  # a byte-order mark is not text
    except (OSError, UnicodeDecodeError) as err:
        _fail(where, f"cannot be read: {err}")
    A = _numbers(where, text)
    numbers = np.unique(A[:, 4]).astype(int)
    for m in numbers:  # every mode of the file, also those not kept: one unit per file
        _check_radians(where, m, A[A[:, 4] == m])
    if modes is not None:
        wanted = [int(m) for m in modes]
        unknown = sorted(set(wanted) - set(numbers.tolist()))
        if unknown:
            _fail(where, f"has no mode {unknown[0]} (modes: {numbers.min()}..{numbers.max()})")
        numbers = np.array(wanted)
    x, shapes, freqs = _shapes(where, A, numbers, signs)
    if x.size < 2 or np.any(np.diff(x) <= 0):
        _fail(where, "node positions x must be strictly increasing with the node number")
    return x.copy(), shapes, freqs


def _numbers(where, text: str) -> np.ndarray:
    """The CSV's columns :data:`_CSV_COLUMNS` as an array, one row per data line."""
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
    return A


def _shapes(where, A: np.ndarray, numbers, signs):
    """``(x, shapes (N, 3, n_nodes), f (N,))`` of the modes ``numbers`` in the rows ``A``."""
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
        freqs.append(_frequency(where, m, rows))
        shapes.append(np.vstack([signs[0] * rows[:, 7], signs[1] * rows[:, 8],
                                 signs[2] * rows[:, 9]]))
    return x_ref, np.array(shapes), np.array(freqs)


def _frequency(where, m, rows: np.ndarray) -> float:
    """Mode ``m``'s one positive frequency, its rotations checked to be in radians."""
    f = np.unique(rows[:, 5])
    if f.size != 1:
        _fail(where, f"mode {m} has several frequencies f_Hz {f.tolist()}")
    if f[0] <= 0:
        _fail(where, f"mode {m} has f_Hz = {f[0]:g}, must be > 0")
    return f[0]


#: A bending rotation more than this many times the slope of its translation is taken
#: for degrees (radians give about 1, degrees 57.3; the slope is a difference on the nodes)
_SLOPE_RATIO = 10.0


def _check_radians(where, m, rows: np.ndarray) -> None:
    """Refuse mode ``m``'s rotation columns where they look like degrees.

    Two criteria, on every mode of the file (an exporter writes one unit for all):

    * magnitude: a rotation column (``rx``, ``ry``, ``rz``) whose largest value exceeds
      ``pi/2`` (90 degrees in radians) and the mode's largest translation in m;
    * kinematics: the bending rotations are the slopes of the translations along the
      span (``ry = -duz/dx``, ``rz = duy/dx`` for a deck along x), so a largest ``|ry|``
      (``|rz|``) more than :data:`_SLOPE_RATIO` times the largest ``|duz/dx|``
      (``|duy/dx|``) is in degrees, whatever the mode's normalisation and whether or
      not it twists (a lateral or vertical mode's small ``rx`` escapes the first).

    A file that leaves ``ry`` and ``rz`` zero can only be judged by the first.
    """
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    rot = np.abs(rows[:, 9:12]).max(axis=0)  # rx, ry, rz (columns in _CSV_COLUMNS order)
    trans = np.abs(rows[:, 6:9]).max()
    for name, r in zip(("rx", "ry", "rz"), rot):
        if r > math.pi / 2 and r > trans:
            _fail(where, f"mode {m} has |{name}| up to {r:.4g} (> pi/2, and more than its "
                         f"largest translation {trans:.4g} m): rotations must be in radians, "
                         f"not degrees (every mode of the file is checked)")
    x = rows[:, 1]
    if x.size < 3 or np.any(np.diff(x) <= 0):
        return  # positions are refused later with their own message
    for name, r, u in (("ry", rot[1], "uz"), ("rz", rot[2], "uy")):
        slope = float(np.abs(np.gradient(rows[:, _CSV_COLUMNS.index(u)], x)).max())
        if r > 0 and r > _SLOPE_RATIO * slope:
            _fail(where, f"mode {m} has |{name}| up to {r:.4g}, "
                         f"{r / slope if slope else float('inf'):.3g} times the largest slope "
                         f"|d{u}/dx| = {slope:.3g} of its {u}: a bending rotation is that "
                         f"slope (about 1 times it in radians, 57.3 in degrees), so the "
                         f"rotations are in degrees; give them in radians")
