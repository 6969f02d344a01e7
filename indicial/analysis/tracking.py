"""Following the structural branches of a flutter sweep by their eigenvectors.

Branches are named after the still-air modes they start from and are followed by
their eigenvectors (modal assurance criterion, with a linear prediction of the
eigenvalue), assigned jointly so that two branches never take the same root; a branch
that cannot be followed ends (NaN) rather than copying another. Used by
:func:`~indicial.flutter_onset` (the eigenvalues of ``A(U)``) and by the p-k search
of :func:`~indicial.eigen_flutter` (:func:`_mac`, :func:`_sweep_of`).
"""

from __future__ import annotations

import numpy as np

from ..structure.modal import ModalStructure
from .flutter_results import FlutterSweep, _participation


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

