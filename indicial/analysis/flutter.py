"""Flutter onset: from the eigenvalues of the state-space model, and by p-k iteration.

Both work on any structure (a :class:`~indicial.Section`, a
:class:`~indicial.structure.modal.Section3` or a :class:`~indicial.structure.modal.ModalStructure`):

* :func:`flutter_onset` finds the lowest wind speed at which an eigenvalue of ``A(U)``
  (:mod:`indicial.analysis.statespace`) crosses into the right half plane: a sweep over all
  eigenvalues (an untracked root scan) brackets the first wind speed where the least
  damped one has a negative damping ratio, and Brent's method refines it.
* :func:`eigen_flutter` is the classical multimode p-k analysis (the paper's rows (a)
  and (b) of Tables 4 and 10 on a section): for each wind speed and each branch the
  equations with the flutter derivatives at the branch's own reduced frequency are
  solved as an eigenvalue problem, iterating on that frequency. It lives in
  :mod:`indicial.analysis.pk` and is importable from here.

Branches are named after the still-air modes they start from and are followed by
their eigenvectors (:mod:`indicial.analysis.tracking`); the results
(:class:`FlutterResult`, :class:`FlutterSweep`) are in
:mod:`indicial.analysis.flutter_results`, and systems of 40 states or more are
followed by continuation in ``U`` (:mod:`indicial.analysis.continuation`).
"""

from __future__ import annotations

import numpy as np

from .._support import checks as _checks
from .._support import threads as _threads
from ..aero.derivatives import ExactDerivatives, FlutterDerivatives
from ..structure.modal import as_structure
from . import continuation as _continuation
from .flutter_results import (
    _NOISE,
    FlutterResult,
    FlutterSweep,
    _check_U_max,
    _growth,
    _mode,
    _n_grid,
    _normalised,
    _not_found,
    _participation,
)
from .pk import eigen_flutter
from .statespace import assemble
from .tracking import _branch_of, _track_state_space

__all__ = ["FlutterResult", "FlutterSweep", "eigen_flutter", "flutter_onset"]


class _NoOnset(Exception):
    """No onset can be bracketed; the argument is the sentence the result gives."""


def flutter_onset(
    structure,
    model,
    rho: float,
    U_max: float | None = None,
    *,
    n_grid: int = 100,
    rtol: float = 1e-6,
    track: bool = True,
) -> FlutterResult:
    """Lowest wind speed at which the state-space model becomes unstable.

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
    model : IndicialModel or LoadModel
    rho : float
        Air density [kg/m^3].
    U_max : float, optional
        Upper end of the search [m/s]; default 30 times the highest still-air
        frequency times ``B``.
    n_grid : int, optional
        Number of wind speeds of the bracketing sweep over ``(0, U_max]``. An
        instability that appears and vanishes again within one grid step is missed.
    rtol : float, optional
        Relative tolerance on the critical wind speed (relative to the onset itself).
    track : bool, optional
        Follow every branch over the sweep by its eigenvectors (``result.sweep``);
        without it the sweep holds only the wind speeds and the onset costs
        eigenvalues alone (faster on large systems). From 40 states the structural
        branches are followed by continuation in ``U`` (:mod:`indicial.analysis.continuation`,
        checked against the dense eigenvalues at the onset), and the sweep then covers
        wind speeds up to 1.5 times the onset (NaN beyond).

    Returns
    -------
    FlutterResult
        ``found`` is false when no eigenvalue crosses below ``U_max``. A real root
        crossing zero is ``kind="divergence"`` with ``branch=None``.

    Raises
    ------
    ValueError
        On invalid structure, model, ``rho``, ``U_max``, ``n_grid`` or ``rtol``; or
        flutter derivatives given instead of a load model (use :func:`eigen_flutter`,
        or fit a model with :func:`~indicial.fit_indicial`).

    References
    ----------
    M. Costa, C. Borri, "Application of indicial functions in bridge deck
    aeroelasticity", J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881,
    doi:10.1016/j.jweia.2006.06.004.

    Examples
    --------
    Table 4 (c) of the paper (15.35 m/s, 7.32 Hz):

    >>> from indicial import flutter_onset, presets
    >>> r = flutter_onset(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, rho=1.25)
    >>> r.kind, round(r.U, 2), round(r.f, 2), r.branch
    ('flutter', 15.25, 7.34, 'torsion')
    """
    st = _onset_structure(structure, model)
    asm = assemble(st, model, rho)  # here, so that a warning on rho names the caller's line
    U_max, n_grid, rtol = _onset_inputs(st, asm, rho, U_max, n_grid, rtol, track)
    if asm.n_states >= _continuation.MIN_STATES:
        # large systems: the structural eigenpairs followed in U, checked against the
        # dense eigenvalues at the onset (None: fall back to the dense sweep below)
        found = _continuation.onset(st, asm, U_max, n_grid, rtol, track)
        if found is not None:
            return found
    U, lams, sweep, tracks = _dense_sweep(st, asm, U_max, n_grid, track)
    try:
        i, lo, hi = _bracket(asm, U, lams, U_max, float(rho))
    except _NoOnset as none:
        return _not_found("state-space", (0.0, U_max), sweep, str(none))
    Uc = _refine(asm, lo, hi, rtol)
    lam_c, q, is_flutter = _critical_mode(asm, Uc, rtol)
    branch = None
    if is_flutter:
        branch = _onset_branch(st, asm, lam_c, q, sweep, tracks, i, Uc, rtol)
    f = abs(lam_c.imag) / (2 * np.pi) if is_flutter else 0.0
    ratio, phase = _mode(st, q)
    participation = _participation(st, q)
    kind = "flutter" if is_flutter else "divergence"
    where = f"the {branch} branch" if branch else (
        "a root no branch follows" if is_flutter else
        "the " + st.branches[int(np.argmax(participation))] + " mode")
    return FlutterResult(
        True, float(Uc), float(f), float(Uc / (f * st.B)) if f > 0 else float("inf"),
        kind, branch, ratio, phase, complex(lam_c), "state-space", (0.0, U_max), sweep,
        f"{kind} of {where} at U = {Uc:.4g} m/s, f = {f:.4g} Hz",
        participation, _normalised(q),
    )


def _onset_structure(structure, model):
    """The structure of :func:`flutter_onset`, refusing flutter derivatives for ``model``."""
    if isinstance(model, (FlutterDerivatives, ExactDerivatives)):
        raise ValueError(
            "flutter_onset needs a load model (IndicialModel, LoadModel), got flutter "
            "derivatives: use eigen_flutter for a p-k analysis of the derivatives, or "
            "fit_indicial to identify a load model from them"
        )
    return as_structure(structure)


def _onset_inputs(st, asm, rho, U_max, n_grid, rtol, track):
    """The checked ``(U_max, n_grid, rtol)`` of :func:`flutter_onset`; ``A(U_max)`` finite."""
    U_max = _check_U_max(st, U_max)
    n_grid = _n_grid(n_grid)
    rtol = _checks.in_range("rtol", rtol, 1e-12, 0.1)
    if not isinstance(track, bool):
        raise ValueError(f"track must be True or False, got {track!r}")
    with np.errstate(over="raise", invalid="raise"):
        try:
            A_top = asm.A(U_max)
        except FloatingPointError:
            A_top = np.array([np.inf])
    if not np.isfinite(A_top).all():
        raise ValueError(
            f"A(U) overflows at U_max = {U_max:g} m/s (rho = {rho:g}); choose a U_max "
            f"within the physical range of the structure"
        )
    return U_max, n_grid, rtol


def _stack(asm, U) -> np.ndarray:
    """``A(U)`` at every wind speed of ``U``, shape ``(U.size, n, n)``."""
    return asm.A0 + U[:, None, None] * asm.A1 + (U * U)[:, None, None] * asm.A2


def _dense_sweep(st, asm, U_max, n_grid, track):
    """All eigenvalues on the grid ``(0, U_max]``: ``(U, lams, sweep, tracks)``.

    With ``track`` the branches are followed (``tracks`` (N, n)); without, the sweep
    holds NaN and ``tracks`` is None.
    """
    U = np.linspace(U_max / n_grid, U_max, n_grid)
    stack = _stack(asm, U)
    with _threads.limited():
        if track:
            lams, vecs = np.linalg.eig(stack)
            sweep, tracks = _track_state_space(st, U, lams, vecs)
        else:
            lams = np.linalg.eigvals(stack)
            tracks = None
            sweep = FlutterSweep(U=U, frequency=np.full((st.n_coordinates, U.size), np.nan),
                                 damping=np.full((st.n_coordinates, U.size), np.nan),
                                 branches=st.branches)
    return U, lams, sweep, tracks


def _growth_at(asm, u) -> float:
    """:func:`_growth` of the eigenvalues of ``A(u)`` (above zero: something grows)."""
    with _threads.limited():
        return _growth(np.linalg.eigvals(asm.A(u)))


def _bracket(asm, U, lams, U_max, rho):
    """The first grid index ``i`` whose eigenvalues grow and a bracket ``(lo, hi)``.

    Below the first grid point the bracket is narrowed downwards by factors of 8.
    Raises :class:`_NoOnset` when nothing grows, the structure is unstable in still
    air, or the onset lies below any wind speed tried.
    """
    mag = np.abs(lams)
    growth = (np.where(mag > 0, lams.real / np.where(mag > 0, mag, 1.0), 0.0).max(axis=1)
              - _NOISE)
    crossing = np.flatnonzero(growth > 0)
    if crossing.size == 0:
        raise _NoOnset(f"no eigenvalue crosses into the right half plane for U <= {U_max:g} m/s")
    i = int(crossing[0])
    if i > 0:
        return i, U[i - 1], U[i]
    # refine the bracket downwards: the onset may lie far below the first grid point
    if _growth(np.linalg.eigvals(asm.A0)) > 0:
        raise _NoOnset("the structure is unstable already in still air (negative damping?)")
    u = U[0]
    while _growth_at(asm, u / 8) > 0:
        u /= 8
        if u < 1e-12 * U[0]:
            raise _NoOnset(
                f"unstable already at U = {u:.3g} m/s, the lowest wind speed tried, but "
                f"stable in still air: the onset is below it (rho = {rho:g} kg/m^3 "
                f"plausible?)")
    return i, u / 8, u


def _refine(asm, lo, hi, rtol) -> float:
    """The onset in ``[lo, hi]``: the zero of the damping ratio itself where it is clean."""

    def g0(u):
        return _growth(np.linalg.eigvals(asm.A(u)), 0.0)

    return _root(g0 if g0(lo) < 0 else (lambda u: _growth_at(asm, u)), lo, hi, rtol)


def _critical_mode(asm, Uc, rtol):
    """The eigenvalue at ``Uc`` that goes unstable: ``(lam_c, q, is_flutter)``.

    The least damped root just above the onset names it; of a complex pair the one with
    ``Im > 0``; ``q`` is its structural part.
    """
    lam_a = np.linalg.eigvals(asm.A(Uc * (1 + rtol)))
    mag = np.abs(lam_a)
    up = lam_a[np.argmax(lam_a.real / np.where(mag > 0, mag, 1.0))]
    lam, vec = np.linalg.eig(asm.A(Uc))
    j = int(np.argmin(np.abs(lam - complex(up.real, abs(up.imag)))))
    lam_c = lam[j]
    is_flutter = abs(up.imag) > 1e-6 * max(abs(up), 1e-300)
    v = vec[:, j]
    if is_flutter and lam_c.imag < 0:
        lam_c, v = np.conj(lam_c), np.conj(v)
    return lam_c, v[:asm.n_coordinates], is_flutter


def _onset_branch(st, asm, lam_c, q, sweep, tracks, i, Uc, rtol):
    """The branch that flutters (None if no branch follows the root)."""
    if tracks is not None and i == 0:
        # the onset lies below the first grid point: follow the branches up to it
        U2 = np.linspace(Uc / 50, Uc * (1 + 10 * rtol), 50)
        lam2, vec2 = np.linalg.eig(_stack(asm, U2))
        sweep2, tracks2 = _track_state_space(st, U2, lam2, vec2)
        return _branch_of(st, lam_c, q, sweep2, tracks2, U2.size - 1)
    return _branch_of(st, lam_c, q, sweep, tracks, i)


def _root(g, lo, hi, rtol):
    """The lowest root of the growth ``g`` in ``[lo, hi]`` (``g(lo) <= 0 < g(hi)``).

    Brent's method to ``rtol / 100`` relative to the root itself, then a check that the
    root separates stable from unstable (``g <= 0`` just below, ``> 0`` just above);
    where round-off makes ``g`` ragged near the root (a double root of an undamped
    structure), the first persistent sign change on a fine scan of the bracket is
    refined instead.
    """
    from scipy.optimize import brentq

    tol = max(rtol * 1e-2, 4 * np.finfo(float).eps)
    Uc = brentq(g, lo, hi, xtol=1e-300, rtol=tol)
    if g(Uc * (1 - rtol)) <= 0 < g(Uc * (1 + rtol)):
        return Uc
    grid = np.geomspace(max(lo, hi * 1e-6), hi, 200) if lo <= 0 else np.linspace(lo, hi, 200)
    signs = np.array([g(u) > 0 for u in grid])
    stays = np.flatnonzero(np.logical_and.accumulate(signs[::-1])[::-1])
    k = int(stays[0]) if stays.size else grid.size - 1
    if k == 0:
        return float(grid[0])
    return brentq(g, grid[k - 1], grid[k], xtol=1e-300, rtol=tol)

