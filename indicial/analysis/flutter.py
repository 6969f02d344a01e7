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
  solved as an eigenvalue problem, iterating on that frequency.

Branches are named after the still-air modes they start from and are followed by
their eigenvectors (modal assurance criterion, with a linear prediction of the
eigenvalue), assigned jointly so that two branches never take the same root; a branch
that cannot be followed ends (NaN) rather than copying another.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import ExactDerivatives, FlutterDerivatives
from ..aero.loads import as_load_model
from .statespace import assemble
from ..structure.modal import ModalStructure, as_structure



@dataclass(frozen=True, eq=False)
class FlutterSweep:
    """Frequency and damping ratio of each branch against wind speed.

    Attributes
    ----------
    U : ndarray, shape (n,)
        Wind speeds [m/s].
    frequency : ndarray, shape (N, n)
        Damped frequency ``|Im p| / (2 pi)`` of each branch [Hz] (NaN where a branch
        could not be computed or followed).
    damping : ndarray, shape (N, n)
        Damping ratio ``-Re p / |p|`` [-]; negative means growing.
    branches : tuple of str
        Branch names (a section's ``("heave", "torsion")``; a bridge's mode names):
        each branch is named after the still-air mode it starts from.
    """

    U: np.ndarray
    frequency: np.ndarray
    damping: np.ndarray
    branches: tuple[str, ...] = ()

    def plot(self, axes=None, **kwargs):
        """Frequency and damping against wind speed (see :func:`indicial.plotting.plot_sweep`)."""
        from ..plotting import plot_sweep

        return plot_sweep(self, axes=axes, **kwargs)


@dataclass(frozen=True, eq=False)
class FlutterResult:
    """The outcome of a flutter search.

    Attributes
    ----------
    found : bool
        Whether an instability was found in the searched range. When false, ``U``,
        ``f``, ``U_red``, ``kind`` and the mode are ``None``.
    U : float or None
        Critical wind speed [m/s].
    f : float or None
        Frequency of the critical mode [Hz] (0 for divergence).
    U_red : float or None
        ``U / (f B)`` at onset (``inf`` for divergence) [-].
    kind : {"flutter", "divergence"} or None
        A complex pair crossing (flutter) or a real eigenvalue crossing (divergence).
    branch : str or None
        The branch that goes unstable (a section's ``"heave"`` or ``"torsion"``, a
        bridge's mode name); ``None`` for a divergence or a root no branch follows.
    heave_torsion_ratio : float or None
        ``|y / alpha|`` of the critical mode [m/rad] (sections; ``None`` otherwise).
    phase : float or None
        Phase of heave relative to torsion in the critical mode [deg] (sections).
    eigenvalue : complex or None
        The critical eigenvalue [1/s] (real part ~ 0).
    method : str
        ``"state-space"`` or ``"p-k"``.
    U_range : tuple of float
        The range of wind speed searched [m/s].
    sweep : FlutterSweep
        The sweep the onset was bracketed on.
    message : str
        A sentence on what was found, or why nothing was.
    participation : tuple of float or None
        Share of each still-air mode (coordinate) in the critical mode, ``|q_j|^2 M_jj``
        (the kinetic energy of each coordinate) normalised to sum 1, in the order of
        ``sweep.branches``.
    mode : ndarray or None
        The critical mode in generalised coordinates (complex, largest entry 1); the
        deck motion at node ``n`` is ``structure.shapes[n] @ mode``.
    """

    found: bool
    U: float | None
    f: float | None
    U_red: float | None
    kind: str | None
    branch: str | None
    heave_torsion_ratio: float | None
    phase: float | None
    eigenvalue: complex | None
    method: str
    U_range: tuple[float, float]
    sweep: FlutterSweep
    message: str
    participation: tuple[float, ...] | None = None
    mode: np.ndarray | None = None

    def __repr__(self) -> str:
        if not self.found:
            return f"FlutterResult(method={self.method!r}, found=False, message={self.message!r})"
        return (f"FlutterResult(method={self.method!r}, kind={self.kind!r}, U={self.U:.6g}, "
                f"f={self.f:.6g}, branch={self.branch!r})")

    def plot(self, axes=None, **kwargs):
        """The sweep with the onset marked (see :func:`indicial.plotting.plot_flutter`)."""
        from ..plotting import plot_flutter

        return plot_flutter(self, axes=axes, **kwargs)


def _default_U_max(structure) -> float:
    st = as_structure(structure)
    f = np.abs(st.still_air()[0].imag) / (2 * np.pi)
    return 30.0 * float(f.max()) * st.B


def _mode(st: ModalStructure, vec):
    """(|y/alpha|, phase) of a section's mode, or (None, None) for other structures."""
    if "y" not in st.coordinates or "alpha" not in st.coordinates:
        return None, None
    y, a = vec[st.coordinates.index("y")], vec[st.coordinates.index("alpha")]
    if abs(a) == 0:
        return float("inf"), 0.0
    r = y / a
    return float(abs(r)), float(np.degrees(np.angle(r)))


def _normalised(q) -> np.ndarray:
    q = np.asarray(q, dtype=complex)
    return q / q[np.argmax(np.abs(q))]


def _participation(st: ModalStructure, q) -> tuple[float, ...]:
    e = np.abs(q) ** 2 * np.diag(st.mass)
    total = e.sum()
    return tuple(float(v) for v in (e / total if total > 0 else e))


def _check_U_max(structure, U_max) -> float:
    return _default_U_max(structure) if U_max is None else _checks.positive("U_max", U_max)


def _n_grid(n_grid) -> int:
    return _checks.integer("n_grid", n_grid, minimum=3)


#: A mode counts as growing when its damping ratio is below minus this: round-off on
#: an undamped structure in still air gives |zeta| ~ 1e-15, and on a double (defective)
#: root about sqrt(eps) ~ 1e-8, not a real instability.
_NOISE = 1e-7


def _growth(lam, noise: float = _NOISE) -> float:
    """``max(-zeta) - noise`` over the eigenvalues (positive: something grows)."""
    mag = np.abs(lam)
    ratio = np.where(mag > 0, lam.real / np.where(mag > 0, mag, 1.0), 0.0)
    return float(ratio.max()) - noise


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
    if isinstance(model, (FlutterDerivatives, ExactDerivatives)):
        raise ValueError(
            "flutter_onset needs a load model (IndicialModel, LoadModel), got flutter "
            "derivatives: use eigen_flutter for a p-k analysis of the derivatives, or "
            "fit_indicial to identify a load model from them"
        )
    st = as_structure(structure)
    asm = assemble(st, model, rho)
    asm_rho = float(rho)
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

    from . import continuation as _continuation
    from .._support import threads as _threads

    if asm.n_states >= _continuation.MIN_STATES:
        # large systems: the structural eigenpairs followed in U, checked against the
        # dense eigenvalues at the onset (None: fall back to the dense sweep below)
        found = _continuation.onset(st, asm, U_max, n_grid, rtol, track)
        if found is not None:
            return found
    U = np.linspace(U_max / n_grid, U_max, n_grid)
    A0, A1, A2 = asm.A0, asm.A1, asm.A2
    eigvals = np.linalg.eigvals
    stack = A0 + U[:, None, None] * A1 + (U * U)[:, None, None] * A2
    with _threads.limited():
        if track:
            lams, vecs = np.linalg.eig(stack)
            sweep, tracks = _track_state_space(st, U, lams, vecs)
        else:
            lams = eigvals(stack)
            sweep = FlutterSweep(U=U, frequency=np.full((st.n_coordinates, U.size), np.nan),
                                 damping=np.full((st.n_coordinates, U.size), np.nan),
                                 branches=st.branches)
    mag = np.abs(lams)
    growth = (np.where(mag > 0, lams.real / np.where(mag > 0, mag, 1.0), 0.0).max(axis=1)
              - _NOISE)

    def g(u):
        with _threads.limited():
            return _growth(eigvals(asm.A(u)))

    def nothing(message):
        return FlutterResult(False, None, None, None, None, None, None, None, None,
                             "state-space", (0.0, U_max), sweep, message)

    crossing = np.flatnonzero(growth > 0)
    if crossing.size == 0:
        return nothing(f"no eigenvalue crosses into the right half plane for U <= {U_max:g} m/s")
    i = int(crossing[0])
    lo = U[i - 1] if i > 0 else 0.0
    if i == 0:
        # refine the bracket downwards: the onset may lie far below the first grid point
        if _growth(eigvals(asm.A0)) > 0:
            return nothing("the structure is unstable already in still air (negative damping?)")
        u = U[0]
        while g(u / 8) > 0:
            u /= 8
            if u < 1e-12 * U[0]:
                return nothing(
                    f"unstable already at U = {u:.3g} m/s, the lowest wind speed tried, but "
                    f"stable in still air: the onset is below it (rho = {asm_rho:g} kg/m^3 "
                    f"plausible?)")
        lo, hi = u / 8, u
    else:
        hi = U[i]

    def g0(u):  # the damping ratio itself: its zero is the onset, where it is clean
        return _growth(eigvals(asm.A(u)), 0.0)

    Uc = _root(g0 if g0(lo) < 0 else g, lo, hi, rtol)
    above = asm.A(Uc * (1 + rtol))
    lam_a = eigvals(above)
    mag = np.abs(lam_a)
    up = lam_a[np.argmax(lam_a.real / np.where(mag > 0, mag, 1.0))]
    lam, vec = np.linalg.eig(asm.A(Uc))
    j = int(np.argmin(np.abs(lam - complex(up.real, abs(up.imag)))))
    lam_c = lam[j]
    is_flutter = abs(up.imag) > 1e-6 * max(abs(up), 1e-300)
    v = vec[:, j]
    if is_flutter and lam_c.imag < 0:
        lam_c, v = np.conj(lam_c), np.conj(v)
    N = st.n_coordinates
    q = v[:N]
    f = abs(lam_c.imag) / (2 * np.pi) if is_flutter else 0.0
    ratio, phase = _mode(st, q)
    participation = _participation(st, q)
    kind = "flutter" if is_flutter else "divergence"
    branch = None
    if is_flutter:
        if track and i == 0:
            # the onset lies below the first grid point: follow the branches up to it
            U2 = np.linspace(Uc / 50, Uc * (1 + 10 * rtol), 50)
            lam2, vec2 = np.linalg.eig(A0 + U2[:, None, None] * A1
                                       + (U2 * U2)[:, None, None] * A2)
            sweep2, tracks2 = _track_state_space(st, U2, lam2, vec2)
            branch = _branch_of(st, lam_c, q, sweep2, tracks2, U2.size - 1)
        else:
            branch = _branch_of(st, lam_c, q, sweep, tracks if track else None, i)
    where = f"the {branch} branch" if branch else (
        "a root no branch follows" if is_flutter else
        "the " + st.branches[int(np.argmax(participation))] + " mode")
    return FlutterResult(
        True, float(Uc), float(f), float(Uc / (f * st.B)) if f > 0 else float("inf"),
        kind, branch, ratio, phase, complex(lam_c), "state-space", (0.0, U_max), sweep,
        f"{kind} of {where} at U = {Uc:.4g} m/s, f = {f:.4g} Hz",
        participation, _normalised(q),
    )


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


def _branch_of(st, lam_c, q, sweep, tracks, i):
    """The tracked branch that the critical eigenvalue belongs to (None if none).

    Among the branches that are unstable at the first unstable grid point ``i``, the
    one nearest the critical eigenvalue; without tracking, the dominant mode.
    """
    if tracks is None:
        return st.branches[int(np.argmax(_participation(st, q)))]
    col = tracks[:, i]
    ok = np.isfinite(col)
    unstable = ok & (sweep.damping[:, i] < 0)
    pool = unstable if unstable.any() else ok
    if not pool.any():
        return None
    d = np.where(pool, np.abs(np.where(pool, col, 0) - lam_c), np.inf)
    b = int(np.argmin(d))
    # the root must be close to that branch's (relative to its size)
    return st.branches[b] if d[b] <= 0.25 * max(abs(lam_c), 1e-300) else None


def _mac(a, b) -> np.ndarray:
    """Modal assurance criterion between the columns of ``a`` (n, p) and ``b`` (n, r)."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.where(den > 0, den, 1.0)


def _assign(prev_vec, pred_lam, cand_lam, cand_vec, alive, normalised=False):
    """Joint assignment of branches to candidate roots; -1 where a branch is lost.

    With ``normalised``, the columns of both vector sets have unit norm already (the
    modal assurance criterion is then ``|a^H b|^2``).
    """
    if normalised:
        mac = np.abs(prev_vec.conj().T @ cand_vec) ** 2
    else:
        mac = _mac(prev_vec, cand_vec)  # (N, c)
    scale = np.maximum(np.abs(pred_lam), 1e-300)[:, None]
    dist = np.abs(cand_lam[None, :] - pred_lam[:, None]) / scale
    cost = (1.0 - mac) + dist
    if not alive.all():
        cost[~alive] = 1e3
    cols = np.argmin(cost, axis=1)
    if len(set(cols.tolist())) == cols.size:  # every branch its own best root: no conflict
        rows = np.arange(cols.size)
    else:
        from scipy.optimize import linear_sum_assignment

        rows, cols = linear_sum_assignment(cost)
    out = np.full(prev_vec.shape[1], -1)
    # a branch whose best root shares little of its shape and moved far is lost
    lost = (mac[rows, cols] < 0.3) & (dist[rows, cols] > 0.5)
    ok = alive[rows] & ~lost
    out[rows[ok]] = cols[ok]
    return out


def _sweep_of(st: ModalStructure, U, tracks) -> FlutterSweep:
    """The frequency and damping ratio of tracked roots ``tracks`` (N, n) on ``U``."""
    return FlutterSweep(U=U, frequency=np.abs(tracks.imag) / (2 * np.pi),
                        damping=-tracks.real / np.abs(tracks), branches=st.branches)


def _track_state_space(st: ModalStructure, U, lams, vecs):
    """Follow the N structural branches through the eigen-decompositions of a sweep.

    The cost of going from root ``i`` at one wind speed to root ``j`` at the next is
    ``1 - MAC(q_i, q_j) + |p_j - p_i| / |p_i|`` (the structural part ``q`` of the
    eigenvectors), computed for the whole sweep at once; each branch then takes its
    cheapest next root, jointly (Hungarian) where two want one. Roots with ``Im p > 0``
    are the candidates, real ones too where fewer than ``N`` are complex (a branch that
    has become overdamped, or diverges). A branch whose best root shares little of its
    shape (MAC < 0.3) and moved far (more than half its size) ends.
    """
    from scipy.optimize import linear_sum_assignment

    N = st.n_coordinates
    lam0, q0 = st.still_air()
    n = U.size
    qs = vecs[:, :N, :]
    norms = np.linalg.norm(qs, axis=1, keepdims=True)
    qs = qs / np.where(norms > 0, norms, 1.0)
    q0 = q0 / np.where(np.linalg.norm(q0, axis=0) > 0, np.linalg.norm(q0, axis=0), 1.0)
    up = lams.imag > 0
    allowed = np.where((up.sum(axis=1) < N)[:, None], lams.imag >= 0, up)
    if lams.shape[1] > 60:  # the all-pairs costs would be n m^2 N: one step at a time
        return _track_stepwise(st, U, lams, qs, q0, lam0, allowed)
    # step 0 from the still-air modes; step k from the roots of step k-1
    mac0 = np.abs(q0.conj().T @ qs[0]) ** 2
    dist0 = np.abs(lams[0][None, :] - lam0[:, None]) / np.maximum(np.abs(lam0), 1e-300)[:, None]
    mac = np.abs(np.einsum("kci,kcj->kij", qs[:-1].conj(), qs[1:])) ** 2
    prev = lams[:-1]
    dist = (np.abs(lams[1:, None, :] - prev[:, :, None])
            / np.maximum(np.abs(prev), 1e-300)[:, :, None])
    cost = np.where(allowed[1:, None, :], 1.0 - mac + dist, np.inf)  # (n-1, m, m)
    best = np.argmin(cost, axis=2)  # each root's cheapest successor
    take = np.take_along_axis
    lost_best = ((take(mac, best[..., None], 2)[..., 0] < 0.3)
                 & (take(dist, best[..., None], 2)[..., 0] > 0.5)
                 | ~np.isfinite(take(cost, best[..., None], 2)[..., 0]))
    best_l, lost_l = best.tolist(), lost_best.tolist()

    def joint(C, M, D, live):
        """Hungarian assignment of the live branches; (columns, lost) per branch."""
        cols = np.argmin(C, axis=1)
        rows, c = linear_sum_assignment(np.where(np.isfinite(C[live]), C[live], 1e6))
        cols[live[rows]] = c
        r = np.arange(C.shape[0])
        lost = (M[r, cols] < 0.3) & (D[r, cols] > 0.5) | ~np.isfinite(C[r, cols])
        return cols.tolist(), lost.tolist()

    alive = [True] * N
    live = np.arange(N)
    C0 = np.where(allowed[0][None, :], 1.0 - mac0 + dist0, np.inf)
    idx, lost = joint(C0, mac0, dist0, live)
    history = np.full((n, N), -1)
    for k in range(n):
        if k:
            nxt = [best_l[k - 1][i] for i in idx]
            lost = [lost_l[k - 1][i] for i in idx]
            live_nxt = [j for j, a in zip(nxt, alive) if a]
            if len(set(live_nxt)) < len(live_nxt):  # two branches want one root
                live = np.flatnonzero(alive)
                C = cost[k - 1][idx].copy()
                C[~np.array(alive)] = 1e3
                nxt, lost = joint(C, mac[k - 1][idx], dist[k - 1][idx], live)
            idx = nxt
        alive = [a and not lo for a, lo in zip(alive, lost)]
        history[k] = [i if a else -1 for i, a in zip(idx, alive)]
    tracks = np.full((N, n), complex(np.nan, np.nan))
    ok = history >= 0
    steps = np.nonzero(ok)[0]
    tracks.T[ok] = lams[steps, history[ok]]
    return _sweep_of(st, U, tracks), tracks


def _track_stepwise(st, U, lams, qs, q0, lam0, allowed):
    """:func:`_track_state_space` one wind speed at a time (for many states)."""
    N = st.n_coordinates
    n = U.size
    tracks = np.full((N, n), complex(np.nan, np.nan))
    prev_vec, prev_lam = q0.copy(), lam0.copy()
    alive = np.ones(N, bool)
    for k in range(n):
        keep = allowed[k]
        cand_lam, cand_vec = lams[k][keep], qs[k][:, keep]
        pick = _assign(prev_vec, prev_lam, cand_lam, cand_vec, alive, normalised=True)
        found = pick >= 0
        alive &= found
        tracks[found, k] = cand_lam[pick[found]]
        prev_vec[:, found] = cand_vec[:, pick[found]]
        prev_lam[found] = cand_lam[pick[found]]
    return _sweep_of(st, U, tracks), tracks


# --------------------------------------------------------------------------- p-k


class _PK:
    """Multimode p-k iteration with flutter derivatives at each branch's frequency."""

    def __init__(self, st: ModalStructure, derivatives, rho, extrapolate, tol=1e-10,
                 max_iter=200):
        self.st = st
        self.fd = derivatives
        self.rho = rho
        self.extrapolate = extrapolate
        self.tol = tol
        self.max_iter = max_iter
        self.Minv = np.linalg.inv(st.mass)
        self.K = st.stiffness
        self.C = st.damping
        self.lo, self.hi = derivatives.U_red_range
        self.N = st.n_coordinates
        # modal integrals G[c1, c2] and which are nonzero
        self.G = np.array([[st.modal_integral(c1, c2) for c2 in range(3)] for c1 in range(3)])
        self.used = [(c1, c2) for c1 in range(3) for c2 in range(3) if self.G[c1, c2].any()]

    def aero(self, U, omega):
        """Aerodynamic stiffness and damping (N x N) at U and omega, or (None, U_red)."""
        B = self.st.B
        Kr = omega * B / U
        U_red = 2 * np.pi / Kr
        if not self.extrapolate and not (self.lo <= U_red <= self.hi):
            return None, None, U_red
        (H1, H2, H3, H4, A1, A2, A3, A4, H5, H6, A5, A6,
         P1, P2, P3, P4, P5, P6) = self.fd.values_all(U_red, extrapolate=True)
        # per unit length on (p, y, alpha): forces (D, L down, M), Scanlan & Tomko
        K3 = np.array([[P4, P6, B * P3], [H6, H4, B * H3], [B * A6, B * A4, B * B * A3]])
        C3 = np.array([[P1, P5, B * P2], [H5, H1, B * H2], [B * A5, B * A1, B * B * A2]])
        hr = 0.5 * self.rho * B * B
        Kae = np.zeros((self.N, self.N))
        Cae = np.zeros((self.N, self.N))
        for c1, c2 in self.used:
            Kae += K3[c1, c2] * self.G[c1, c2]
            Cae += C3[c1, c2] * self.G[c1, c2]
        return hr * omega * omega * Kae, hr * omega * Cae, U_red

    def matrix(self, U, omega):
        Kae, Cae, U_red = self.aero(U, omega)
        if Kae is None:
            return None, U_red
        N, Minv = self.N, self.Minv
        A = np.zeros((2 * N, 2 * N))
        A[:N, N:] = np.eye(N)
        A[N:, :N] = -Minv @ (self.K - Kae)
        A[N:, N:] = -Minv @ (self.C - Cae)
        return A, U_red

    def solve(self, U, lam_guess, q_guess):
        """Converged (eigenvalue, q) of the branch like ``(lam_guess, q_guess)`` at U, or None."""
        omega = abs(lam_guess.imag)
        target = lam_guess
        shape = q_guess
        N = self.N
        for _ in range(self.max_iter):
            if not omega > 0:
                return None
            A, _ = self.matrix(U, omega)
            if A is None:
                return None
            lam, vec = np.linalg.eig(A)
            up = np.flatnonzero(lam.imag > 0)
            if not up.size:
                return None
            mac = _mac(shape[:, None], vec[:N, up])[0]
            dist = np.abs(lam[up] - target) / max(abs(target), 1e-300)
            j = up[np.argmin((1.0 - mac) + dist)]
            new = lam[j].imag
            target, shape = lam[j], vec[:N, j]
            if abs(new - omega) <= self.tol * omega:
                return lam[j], vec[:N, j]
            omega = new
        return None

    def inside(self, U, lam) -> bool:
        if U <= 0 or not lam.imag > 0:
            return False
        U_red = 2 * np.pi * U / (lam.imag * self.st.B)
        return self.lo <= U_red <= self.hi


def eigen_flutter(
    structure,
    derivatives,
    rho: float,
    U_min: float | None = None,
    U_max: float | None = None,
    *,
    n_grid: int = 100,
    rtol: float = 1e-6,
    extrapolate: bool = False,
) -> FlutterResult:
    """Classical multimode eigenvalue (p-k) flutter analysis with flutter derivatives.

    At each wind speed and for each branch, ``M q'' + (C - C_ae) q' + (K - K_ae) q = 0``
    with the aerodynamic matrices from the derivatives at the branch's own reduced
    velocity ``U / (f B)`` (integrated over the deck with the structure's mode shapes;
    all 18 derivatives, those not given are zero) is solved as an eigenvalue problem,
    iterating until that frequency no longer changes. Branches are followed by their
    eigenvectors. Flutter is the lowest wind speed where a branch's damping changes
    sign, refined by Brent's method.

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
    derivatives : FlutterDerivatives, ExactDerivatives or load model
        Scanlan & Tomko's convention. A table (:class:`FlutterDerivatives`) is
        evaluated by its documented interpolation. An
        :class:`~indicial.ExactDerivatives` (e.g.
        :func:`~indicial.theodorsen_derivatives`) or a load model
        (:class:`~indicial.IndicialModel`, :class:`~indicial.LoadModel`, e.g.
        :func:`~indicial.thin_airfoil`) is evaluated exactly at every reduced
        velocity the iteration asks for; a load model enters through its
        :meth:`~indicial.LoadModel.derivative_values_all`, so that the p-k and the
        state-space onsets of one model are the same number.
    rho : float
        Air density [kg/m^3].
    U_min, U_max : float, optional
        Range of the search [m/s]. By default, for a table, the range where every
        branch's reduced velocity lies inside the data (with ``extrapolate``, from
        near still air); for exact derivatives from near still air. A ``U_min``
        below the data raises unless ``extrapolate`` is true.
    n_grid : int, optional
        Number of wind speeds in the bracketing sweep.
    rtol : float, optional
        Relative tolerance on the critical wind speed.
    extrapolate : bool, optional
        Allow the derivatives to be extrapolated outside their measured range (by
        the table's ``extrapolation``).

    Returns
    -------
    FlutterResult
        With ``method = "p-k"`` and ``U_range`` the range actually searched.

    Raises
    ------
    ValueError
        On invalid inputs, a requested ``U_min`` where a branch's reduced velocity
        lies outside the data, derivatives that cover none of the reduced velocities
        the branches reach, or exact derivatives (a thin-airfoil model) whose elastic
        axis is not the structure's ``a``.

    Examples
    --------
    Table 4 (a) of the paper, Theodorsen flat plate (19.90 m/s, 6.84 Hz):

    >>> import numpy as np
    >>> from indicial import eigen_flutter, flat_plate_derivatives, presets
    >>> fd = flat_plate_derivatives(np.linspace(0.5, 60.0, 600))
    >>> r = eigen_flutter(presets.STREAMLINED_SECTION, fd, rho=1.25)
    >>> round(r.U, 2), round(r.f, 2)
    (20.11, 6.84)

    With the exact closed forms instead of a table (no interpolation):

    >>> from indicial import theodorsen_derivatives
    >>> r = eigen_flutter(presets.STREAMLINED_SECTION, theodorsen_derivatives(), rho=1.25)
    >>> round(r.U, 2), round(r.f, 2)
    (20.11, 6.84)
    """

    st = as_structure(structure)
    derivatives = _derivative_source(st, derivatives)
    exact = isinstance(derivatives, ExactDerivatives)
    rho = _checks.air_density("rho", rho)
    n_grid = _n_grid(n_grid)
    rtol = _checks.in_range("rtol", rtol, 1e-12, 0.1)
    if not isinstance(extrapolate, bool):
        raise ValueError(f"extrapolate must be True or False, got {extrapolate!r}")
    pk = _PK(st, derivatives, rho, extrapolate)
    lo_red, hi_red = derivatives.U_red_range
    start, q_start = st.still_air()
    f_struct = np.abs(start.imag) / (2 * np.pi)
    N = st.n_coordinates
    names = st.branches
    free = exact or extrapolate

    user_min = U_min is not None
    if user_min:
        U_lo = _checks.positive("U_min", U_min)
    elif free:
        U_lo = 1e-3 * _default_U_max(st)
    else:
        U_lo = lo_red * st.B * f_struct.max()
    if U_max is None:
        U_hi = _default_U_max(st) if free else hi_red * st.B * f_struct.min()
    else:
        U_hi = _checks.positive("U_max", U_max)
    if U_hi <= U_lo:
        if user_min:
            where = f"U_min = {U_lo:g} m/s"
        elif free:
            where = f"the default U_min = {U_lo:g} m/s"
        elif U_max is None:
            raise ValueError(
                f"the derivatives ({derivatives.source or 'table'}) cover U_red in "
                f"[{lo_red:g}, {hi_red:g}], but no wind speed puts every branch inside "
                f"(still-air frequencies {f_struct.min():.4g}-{f_struct.max():.4g} Hz, "
                f"B = {st.B:g} m): pass extrapolate=True (the table's extrapolation "
                f"then applies) or a U_min/U_max range"
            )
        else:
            where = (
                f"the lowest wind speed the derivatives reach, {U_lo:g} m/s (U_red = "
                f"{lo_red:g} at the highest structural frequency, {f_struct.max():.4g} Hz)"
            )
        raise ValueError(f"U_max = {U_hi:g} m/s must exceed {where}")

    # Follow each branch from still air up to U_lo in small steps (where possible).
    lam = start.copy()
    qv = q_start.copy()
    if free:
        for u in np.linspace(0.0, U_lo, 6)[1:]:
            for b in range(N):
                got = pk.solve(u, lam[b], qv[:, b])
                if got is not None:
                    lam[b], qv[:, b] = got
    U = np.linspace(U_lo, U_hi, n_grid)
    tracks = np.full((N, n_grid), complex(np.nan, np.nan))
    shapes = np.zeros((N, N, n_grid), complex)
    first_valid, valid_to = None, n_grid
    last = [[] for _ in range(N)]
    alive = np.ones(N, bool)
    for n, u in enumerate(U):
        guess = [2 * last[b][-1] - last[b][-2] if len(last[b]) == 2 else lam[b]
                 for b in range(N)]
        got = [pk.solve(u, guess[b], qv[:, b]) if alive[b] else None for b in range(N)]
        missing = [b for b in range(N) if alive[b] and got[b] is None
                   and not (extrapolate or pk.inside(u, lam[b]))]
        if missing:
            if first_valid is None and not user_min:
                continue  # by default the search starts where every branch is inside
            if first_valid is None:
                b = missing[0]
                _, U_red = pk.matrix(u, abs(lam[b].imag) or 1e-9)
                raise ValueError(
                    f"at U_min = {u:g} m/s the {names[b]} branch has U_red = {U_red:.4g}, "
                    f"outside the derivatives' range [{lo_red:g}, {hi_red:g}]; raise U_min "
                    f"or pass extrapolate=True"
                )
            valid_to = n
            break
        if first_valid is None:
            first_valid = n
        # two branches on one root: the one whose shape matches less is not followed on
        roots = {}
        for b in range(N):
            if got[b] is None:
                continue
            key = None
            for other, lam_o in roots.items():
                if abs(got[b][0] - lam_o) <= 1e-7 * max(abs(lam_o), 1e-300):
                    key = other
            if key is not None:
                keep = b if _mac(qv[:, b:b + 1], got[b][1][:, None])[0, 0] > \
                    _mac(qv[:, key:key + 1], got[key][1][:, None])[0, 0] else key
                drop = key if keep == b else b
                got[drop] = None
                alive[drop] = False
                roots.pop(key, None)
                if keep == b:
                    roots[b] = got[b][0]
                continue
            roots[b] = got[b][0]
        for b in range(N):
            if got[b] is not None:
                lam[b], qv[:, b] = got[b]
                tracks[b, n] = got[b][0]
                shapes[:, b, n] = got[b][1]
                last[b] = (last[b] + [got[b][0]])[-2:]
            else:
                last[b] = []
    if first_valid is None:
        first_valid = valid_to = 0
    U, tracks, shapes = U[first_valid:valid_to], tracks[:, first_valid:valid_to], \
        shapes[:, :, first_valid:valid_to]
    valid_to -= first_valid
    searched = (float(U[0]), float(U[-1])) if valid_to > 0 else (float(U_lo), float(U_lo))
    sweep = _sweep_of(st, U[:valid_to], tracks[:, :valid_to])

    def nothing(message):
        return FlutterResult(False, None, None, None, None, None, None, None, None, "p-k",
                             searched, sweep, message)

    if valid_to < 2:
        return nothing("the derivatives do not cover the reduced velocities of every branch "
                       "at any wind speed of the search")
    re = tracks[:, :valid_to].real
    # growing: a damping ratio below -_NOISE, as for flutter_onset (round-off on an
    # undamped double root is not flutter)
    grows = re > _NOISE * np.abs(tracks[:, :valid_to])
    # every branch that first grows at the earliest unstable grid point: each is refined,
    # and the lowest onset is the answer (two may cross inside one grid step)
    first = {}
    for b in range(N):
        pos = np.flatnonzero(grows[b])
        if pos.size:
            i = int(pos[0])
            stable = np.flatnonzero(np.isfinite(re[b, :i]))
            first[b] = (int(stable[-1]) if stable.size else None, i)
    i_min = min((i for _, i in first.values()), default=None)
    crossings = [(b, lower, i) for b, (lower, i) in first.items() if i == i_min]
    divergence = _static_divergence(pk, st, rho) if exact else None
    if divergence is not None and not (searched[0] <= divergence[0] <= searched[1]):
        divergence = None
    result = None
    for b, lower, i in crossings:
        if lower is None and free and not user_min and U_lo > 1e-6 * U_hi:
            # the physics starts lower than the default search: bracket from below
            return eigen_flutter(st, derivatives, rho, U_min=U_lo / 100, U_max=U_lo * 1.01,
                                 n_grid=n_grid, rtol=rtol, extrapolate=extrapolate)
        if lower is None:
            return nothing(f"the {names[b]} branch is already unstable at the lowest wind "
                           f"speed searched, U = {searched[0]:.4g} m/s; lower U_min to "
                           f"bracket the onset")
        got = _refine_branch(pk, st, names[b], U[lower], U[i], tracks[b, lower],
                             shapes[:, b, lower], rtol, searched, sweep)
        if result is None or (got.found and (not result.found or got.U < result.U)):
            result = got
    if divergence is not None and (result is None or not result.found
                                   or divergence[0] < result.U):
        U_d, ratio, phase, part, shape = divergence
        return FlutterResult(
            True, U_d, 0.0, float("inf"), "divergence", None, ratio, phase, 0j,
            "p-k", searched, sweep,
            f"divergence at U = {U_d:.4g} m/s (quasi-steady stiffness of the derivatives' "
            f"K -> 0 limit), mostly the {names[int(np.argmax(part))]} mode",
            part, shape,
        )
    if result is None:
        return nothing(f"no branch becomes unstable for U in [{searched[0]:.4g}, "
                       f"{searched[1]:.4g}] m/s")
    return result


def _refine_branch(pk, st, name, U_lo, U_hi, guess, q_guess, rtol, searched, sweep):
    """Brent's method on the growth of one p-k branch between two grid points."""
    from scipy.optimize import brentq

    def growth(u, noise=0.0):
        got = pk.solve(u, guess, q_guess)
        if got is None:
            raise _OutOfRange
        return got[0].real - noise * abs(got[0])

    try:
        clean = growth(U_lo) < 0  # the zero of Re p itself, where it is clean
        Uc = brentq(growth if clean else (lambda u: growth(u, _NOISE)), U_lo, U_hi,
                    xtol=1e-300, rtol=max(rtol * 1e-2, 4 * np.finfo(float).eps))
    except _OutOfRange:
        return FlutterResult(False, None, None, None, None, None, None, None, None, "p-k",
                             searched, sweep, "the p-k iteration left the derivatives' range "
                             "while refining the onset")
    lam_c, v = pk.solve(Uc, guess, q_guess)
    f = lam_c.imag / (2 * np.pi)
    ratio, phase = _mode(st, v)
    return FlutterResult(
        True, float(Uc), float(f), float(Uc / (f * st.B)), "flutter", name,
        ratio, phase, complex(lam_c), "p-k", searched, sweep,
        f"flutter of the {name} branch at U = {Uc:.4g} m/s, f = {f:.4g} Hz",
        _participation(st, v), _normalised(v),
    )


def _static_divergence(pk: _PK, st: ModalStructure, rho):
    """Lowest U where the quasi-steady stiffness ``K - K_ae(K -> 0)`` becomes singular.

    ``K_ae = U^2 Q`` with ``Q`` the K -> 0 limit of the aerodynamic stiffness (taken at
    ``U_red = 1e7``). Returns ``(U, |y/alpha|, phase, participation)`` or None.
    """
    from scipy.linalg import eig

    U_red = 1e7
    omega_over_U = 2 * np.pi / (U_red * st.B)  # omega at U = 1
    Kae, _, _ = pk.aero(1.0, omega_over_U)
    lam, vec = eig(st.stiffness, Kae)  # K_s v = U^2 Q v
    ok = np.isfinite(lam) & (np.abs(lam.imag) <= 1e-9 * np.abs(lam)) & (lam.real > 0)
    if not ok.any():
        return None
    j = np.flatnonzero(ok)[np.argmin(lam.real[ok])]
    v = vec[:, j]
    ratio, phase = _mode(st, v)
    return float(np.sqrt(lam.real[j])), ratio, phase, _participation(st, v), _normalised(v)


class _OutOfRange(Exception):
    pass


def _derivative_source(section, derivatives):
    """A table or an exact source with ``values``/``U_red_range``; load models wrapped."""
    if isinstance(derivatives, FlutterDerivatives):
        return derivatives
    if not isinstance(derivatives, ExactDerivatives):
        if getattr(derivatives, "as_load_model", None) is None:
            raise ValueError(
                f"derivatives must be FlutterDerivatives, ExactDerivatives or a load model "
                f"(IndicialModel, LoadModel), got {type(derivatives).__name__}"
            )
        load = as_load_model(derivatives)
        derivatives = ExactDerivatives(
            load.derivative_values_all,
            source=f"indicial load model {load.name}".strip(),
            elastic_axis=load.elastic_axis,
        )
    a = derivatives.elastic_axis
    if a is not None and not np.isclose(a, section.a, rtol=0.0, atol=1e-12):
        raise ValueError(
            f"the derivatives ({derivatives.source}) are about the elastic axis a = {a!r}, "
            f"but the section has a = {section.a!r}"
        )
    return derivatives
