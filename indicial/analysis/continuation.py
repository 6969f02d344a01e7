"""Flutter onset of large systems: continuation of the structural eigenpairs in U.

The state-space model ``x' = A(U) x`` (:mod:`indicial.analysis.statespace`) has the states
``x = (q, q', z)`` with lag states obeying ``z' = Azq q + Azv q' - U diag(d) z``. An
eigenpair ``A x = lambda x`` is therefore the structured nonlinear eigenproblem of
size ``N`` (the generalised coordinates), with the rational aerodynamic matrix

.. math:: T(\\lambda, U)\\, q = \\Big[A_{vq} + \\lambda A_{vv} - \\lambda^2 I
          + \\sum_g \\frac{P_g + \\lambda Q_g}{\\lambda + U d_g}\\Big] q = 0,

one term per distinct decay rate ``d_g`` (``P_g = Avz_g Azq_g``, ``Q_g = Avz_g Azv_g``,
polynomials in ``U`` built once). Each of the ``N`` structural branches is followed
from its still-air eigenpair by predictor (secant) - corrector (Newton on the
bordered ``(N+1)`` system) steps with step-size control: a step is accepted when
Newton converges fast, the eigenvector stays the same mode (MAC) and the damping ratio
moves by at most a quarter of itself, so that heavily damped branches take long steps.
The first branch whose damping ratio turns negative brackets the onset; Brent's
method refines it on that branch. The cost is ``O(N^3)`` per step and branch instead
of the dense sweep's ``O(n^3)`` eigenvalues of the ``n = 2N + n_lag`` states at each
of ``n_grid`` wind speeds and each Brent iteration.

The onset is then checked against the full dense eigenvalues: every eigenvalue of
``A(Uc (1 - rtol))`` stable, one of ``A(Uc (1 + rtol))`` unstable and equal to the
followed one. Where a check fails, a branch is lost, becomes real (divergence) or the
model has no such structure, :func:`onset` returns ``None`` and
:func:`~indicial.flutter_onset` runs its dense sweep.

With ``track=True`` the result's sweep holds every branch followed up to 1.5 times the
onset (the whole range when nothing is found), interpolated linearly onto the sweep's
grid, NaN beyond; with ``track=False`` only its wind speeds, as the dense path.
"""

from __future__ import annotations

import numpy as np

from .._support import threads as _threads

from .flutter_results import (
    _NOISE,
    FlutterResult,
    FlutterSweep,
    _growth,
    _mode,
    _normalised,
    _not_found,
    _participation,
)

#: State count from which flutter_onset follows eigenpairs instead of the dense sweep.
MIN_STATES = 40


class Structured:
    """The rational ``N x N`` eigenproblem of an :class:`~indicial.analysis.statespace.Assembly`."""

    def __init__(self, asm):
        N = asm.n_coordinates
        n = asm.n_states
        self.N, self.n = N, n
        A = (asm.A0, asm.A1, asm.A2)
        s = 2 * N
        eye = np.zeros((N, n))
        eye[:, N:s] = np.eye(N)
        self.ok = (np.array_equal(A[0][:N], eye) and not A[1][:N].any() and not A[2][:N].any()
                   and not A[0][s:, s:].any() and not A[2][s:, s:].any())
        Z1 = A[1][s:, s:]
        if self.ok and Z1.size:
            self.ok = not (Z1 - np.diag(np.diag(Z1))).any()
        if not self.ok:
            return
        d = -np.diag(Z1)
        self.Kq = [a[N:s, :N] for a in A]
        self.Cv = [a[N:s, N:s] for a in A]
        groups = []
        for value in np.unique(d):
            idx = np.flatnonzero(d == value)
            P = [np.zeros((N, N)) for _ in range(5)]
            Q = [np.zeros((N, N)) for _ in range(5)]
            for a in range(3):
                Avz = A[a][N:s, s:][:, idx]
                if not Avz.any():
                    continue
                for b in range(3):
                    Azq, Azv = A[b][s:, :N][idx], A[b][s:, N:s][idx]
                    P[a + b] += Avz @ Azq
                    Q[a + b] += Avz @ Azv
            keep = [k for k in range(5) if P[k].any() or Q[k].any()]
            if keep:
                groups.append((float(value), P, Q, keep))
        self.groups = groups

    def parts(self, U: float):
        """The ``U``-dependent matrices: ``(Kq, Cv, U d_g, P_g stacked, Q_g stacked)``."""
        Kq = self.Kq[0] + U * self.Kq[1] + (U * U) * self.Kq[2]
        Cv = self.Cv[0] + U * self.Cv[1] + (U * U) * self.Cv[2]
        N, G = self.N, len(self.groups)
        P = np.zeros((G, N, N))
        Q = np.zeros((G, N, N))
        ud = np.empty(G)
        for i, (d, Pk, Qk, keep) in enumerate(self.groups):
            ud[i] = U * d
            for k in keep:
                w = U ** k
                P[i] += w * Pk[k]
                Q[i] += w * Qk[k]
        PQ = np.concatenate([P.reshape(G, N * N), Q.reshape(G, N * N)]).astype(complex)
        return Kq, Cv, ud, PQ

    def newton(self, parts, lam, q, tol=1e-12, maxit=8):
        """Newton on ``T(lam) q = 0``, ``c^H q = 1``: ``(lam, q, iterations)`` or None."""
        Kq, Cv, ud, PQ = parts
        N = self.N
        G = ud.size
        coef = np.empty((2, 2 * G), complex)
        c = np.conj(q) / np.vdot(q, q).real
        q = q / (c @ q)
        M = np.zeros((N + 1, N + 1), complex)
        M[N, :N] = c
        rhs = np.zeros(N + 1, complex)
        diag = np.arange(N)
        for it in range(1, maxit + 1):
            den = lam + ud
            if not np.all(den != 0):
                return None
            inv = 1.0 / den
            inv2 = inv * inv
            coef[0, :G], coef[0, G:] = inv, lam * inv
            coef[1, :G], coef[1, G:] = -inv2, ud * inv2
            TT = (coef @ PQ).reshape(2, N, N)
            T, dT = TT[0], TT[1]
            T += Kq + lam * Cv
            T[diag, diag] -= lam * lam
            dT += Cv
            dT[diag, diag] -= 2 * lam
            M[:N, :N] = T
            M[:N, N] = dT @ q
            rhs[:N] = -(T @ q)
            rhs[N] = 1.0 - c @ q
            try:
                step = np.linalg.solve(M, rhs)
            except np.linalg.LinAlgError:
                return None
            if not np.isfinite(step).all():
                return None
            q = q + step[:N]
            lam = lam + step[N]
            # quadratic convergence: a step below sqrt(tol) leaves an error below tol
            if abs(step[N]) <= 0.1 * np.sqrt(tol) * abs(lam):
                return lam, q, it
        return None


def _ratio(lam) -> float:
    mag = abs(lam)
    return lam.real / mag if mag > 0 else 0.0


def _mac(a, b) -> float:
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return abs(np.vdot(a, b)) ** 2 / den if den > 0 else 0.0


class _Branch:
    def __init__(self, lam, q):
        self.U = [0.0]
        self.lam = [complex(lam)]
        self.q = [np.asarray(q, complex)]
        self.crossed = None  # index of the first unstable point


def _follow(sp: Structured, br: _Branch, U_end: float, h0: float, h_max: float,
            stop_at_crossing: bool) -> str:
    """Continue a branch up to ``U_end`` (or its crossing).

    Returns ``"done"``; ``"ended"`` where a heavily damped branch (damping ratio above
    :data:`_ENDED`) cannot be followed on, e.g. it becomes two real roots (the dense
    checks cover what it does next); ``"lost"`` otherwise.
    """
    h = h0
    U = br.U[-1]
    while U < U_end * (1 - 1e-12):
        h = min(h, U_end - U)
        Un = U + h
        lam, q = br.lam[-1], br.q[-1]
        if len(br.U) >= 3:  # quadratic extrapolation through the last three points
            U1, U2 = br.U[-2], br.U[-3]
            w0 = (Un - U1) * (Un - U2) / ((U - U1) * (U - U2))
            w1 = (Un - U) * (Un - U2) / ((U1 - U) * (U1 - U2))
            w2 = (Un - U) * (Un - U1) / ((U2 - U) * (U2 - U1))
            lam_p = w0 * lam + w1 * br.lam[-2] + w2 * br.lam[-3]
            q_p = w0 * q + w1 * br.q[-2] + w2 * br.q[-3]
        elif len(br.U) == 2:
            t = h / (U - br.U[-2])
            lam_p = lam + (lam - br.lam[-2]) * t
            q_p = q + (q - br.q[-2]) * t
        else:
            lam_p, q_p = lam, q
        got = sp.newton(sp.parts(Un), lam_p, q_p, tol=1e-9, maxit=6)
        ok = got is not None
        if ok:
            lam_n, q_n, its = got
            if not abs(lam_n.imag) > 1e-6 * abs(lam_n) and -_ratio(lam) > _ENDED:
                return "ended"
            z0, z1 = _ratio(lam), _ratio(lam_n)
            ok = (_mac(q, q_n) > 0.9 and abs(lam_n - lam_p) <= 0.05 * abs(lam)
                  and z0 - z1 >= -max(0.25 * abs(z0), 0.01) and lam_n.imag > 0
                  and abs(lam_n.imag) > 1e-6 * abs(lam_n))
        if not ok:
            h /= 2
            if h < 1e-6 * U_end:
                return "ended" if -_ratio(lam) > _ENDED else "lost"
            continue
        br.U.append(Un)
        br.lam.append(complex(lam_n))
        br.q.append(q_n)
        U = Un
        if _ratio(lam_n) - _NOISE > 0 and br.crossed is None:
            br.crossed = len(br.U) - 1
            if stop_at_crossing:
                return "done"
        if its <= 3:
            h = min(h * 1.6, h_max)
    return "done"


#: Damping ratio above which a branch that cannot be followed on is ended, not lost.
_ENDED = 0.3


def _predicted_crossing(br: _Branch) -> float:
    """Where the damping ratio would reach zero at its present slope (inf if rising)."""
    if br.crossed is not None:
        return br.U[br.crossed]
    if len(br.U) < 2:
        return np.inf
    z0, z1 = -_ratio(br.lam[-2]), -_ratio(br.lam[-1])
    slope = (z1 - z0) / (br.U[-1] - br.U[-2])
    return br.U[-1] + z1 / -slope if slope < 0 else np.inf


def onset(st, asm, U_max: float, n_grid: int, rtol: float, track: bool):
    """The flutter onset by continuation, checked by dense eigenvalues; None to fall back."""
    with _threads.limited():
        return _onset(st, asm, U_max, n_grid, rtol, track)


def _onset(st, asm, U_max, n_grid, rtol, track):
    """:func:`onset` without the BLAS limit."""
    sp = Structured(asm)
    if not sp.ok:
        return None
    N = st.n_coordinates
    lam0, q0 = st.still_air()
    if not (lam0.imag > 0).all():
        return None
    branches = [_Branch(lam0[b], q0[:, b]) for b in range(N)]
    h0 = U_max / max(n_grid, 10) * 2
    h_max = U_max / 12
    if not _follow_to_crossings(sp, branches, U_max, h0, h_max):
        return None
    U_grid = np.linspace(U_max / n_grid, U_max, n_grid)
    sweep = FlutterSweep(U=U_grid, frequency=np.full((N, n_grid), np.nan),
                         damping=np.full((N, n_grid), np.nan), branches=st.branches)

    crossing = [(br.U[br.crossed], b) for b, br in enumerate(branches) if br.crossed is not None]
    if not crossing:
        if _growth(np.linalg.eigvals(asm.A(U_max))) > 0:
            return None
        if track:
            sweep = _sweep(sp, branches, U_grid, U_max, h0, h_max, st)
        return _not_found("state-space", (0.0, U_max), sweep,
                          f"no eigenvalue crosses into the right half plane for U <= "
                          f"{U_max:g} m/s")
    best = None
    for U_hi, b in sorted(crossing):
        if best is not None and U_hi > best[0] * (1 + 1e-9) and \
                branches[b].U[branches[b].crossed - 1] >= best[0]:
            continue
        got = _refine_crossing(sp, branches[b], rtol)
        if got is None:
            return None
        if best is None or got[0] < best[0]:
            best = (got[0], b, got[1], got[2])
    Uc, b, lam_c, q = best
    if not _dense_check(asm, Uc, lam_c, rtol):
        return None
    if track:  # the sweep: every branch followed on to 1.5 times the onset
        sweep = _sweep(sp, branches, U_grid, min(U_max, 1.5 * Uc), h0, h_max, st)
    f = abs(lam_c.imag) / (2 * np.pi)
    ratio, phase = _mode(st, q)
    participation = _participation(st, q)
    branch = st.branches[b] if track else st.branches[int(np.argmax(participation))]
    return FlutterResult(
        True, float(Uc), float(f), float(Uc / (f * st.B)), "flutter", branch, ratio, phase,
        complex(lam_c), "state-space", (0.0, U_max), sweep,
        f"flutter of the {branch} branch at U = {Uc:.4g} m/s, f = {f:.4g} Hz",
        participation, _normalised(q),
    )


def _follow_to_crossings(sp, branches, U_max, h0, h_max) -> bool:
    """Follow every branch up to its crossing or the lowest crossing so far.

    The branches likely to cross first go first, so that the others stop there. False
    where a branch is lost or is unstable from the first step (the dense path then
    handles it).
    """
    best_hi = U_max
    for br in branches:
        if _follow(sp, br, h0, h0, h0, stop_at_crossing=True) == "lost":
            return False
    for br in sorted(branches, key=_predicted_crossing):
        if br.U[-1] < best_hi and br.crossed is None:
            if _follow(sp, br, best_hi, h0, h_max, stop_at_crossing=True) == "lost":
                return False
        if br.crossed is not None:
            if br.crossed <= 1:
                return False
            best_hi = min(best_hi, br.U[br.crossed])
    return True


def _refine_crossing(sp, br: _Branch, rtol):
    """Brent's method on a branch's damping ratio: ``(Uc, lam_c, q_c)`` or None if lost."""
    from scipy.optimize import brentq

    k = br.crossed

    def lam_at(u):
        # from the nearest accepted point of the branch
        j = int(np.argmin(np.abs(np.array(br.U) - u)))
        got = sp.newton(sp.parts(u), br.lam[j], br.q[j], tol=1e-13, maxit=12)
        if got is None:
            raise _Lost
        return got

    noise = 0.0 if _ratio(br.lam[k - 1]) < 0 else _NOISE  # clean: the damping ratio itself

    def g(u):
        return _ratio(lam_at(u)[0]) - noise

    try:
        Uc = brentq(g, br.U[k - 1], br.U[k], xtol=1e-300,
                    rtol=max(rtol * 1e-2, 4 * np.finfo(float).eps))
        lam_c, q_c, _ = lam_at(Uc)
    except (_Lost, ValueError):
        return None
    return Uc, lam_c, q_c


def _dense_check(asm, Uc, lam_c, rtol) -> bool:
    """Every eigenvalue of ``A(Uc (1 - rtol))`` stable, the least stable of
    ``A(Uc (1 + rtol))`` unstable and equal to the followed one ``lam_c``."""
    if not (_growth(np.linalg.eigvals(asm.A(Uc * (1 - rtol))), 0.0) <= 0):
        return False
    lam_a = np.linalg.eigvals(asm.A(Uc * (1 + rtol)))
    if not _growth(lam_a, 0.0) > 0:
        return False
    mag = np.abs(lam_a)
    up = lam_a[np.argmax(lam_a.real / np.where(mag > 0, mag, 1.0))]
    up = complex(up.real, abs(up.imag))
    return not abs(up - lam_c) > 1e-3 * abs(lam_c)


def _sweep(sp, branches, U_grid, U_end, h0, h_max, st):
    """Every branch followed up to ``U_end`` and interpolated onto the grid (NaN beyond)."""
    N = len(branches)
    freq = np.full((N, U_grid.size), np.nan)
    damp = np.full((N, U_grid.size), np.nan)
    for b, br in enumerate(branches):
        if br.U[-1] < U_end:
            _follow(sp, br, U_end, h0, h_max, stop_at_crossing=False)
        Ub, lb = np.array(br.U), np.array(br.lam)
        inside = U_grid <= Ub[-1] * (1 + 1e-12)
        lr = np.interp(U_grid[inside], Ub, lb.real)
        li = np.interp(U_grid[inside], Ub, lb.imag)
        freq[b, inside] = np.abs(li) / (2 * np.pi)
        damp[b, inside] = -lr / np.abs(lr + 1j * li)
    return FlutterSweep(U=U_grid, frequency=freq, damping=damp, branches=st.branches)


class _Lost(Exception):
    pass
