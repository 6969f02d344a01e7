"""Time-domain response of a structure: the recursive (state-space) engine.

The structure (a section, a 3-DoF section or a modal bridge,
:mod:`indicial.structure`) is released at ``t = 0`` from ``x0 = (q0, qdot0)`` (a
section: ``(y0, alpha0, ydot0, alphadot0)``) with the aerodynamic states at rest, which is the paper's Eq. 9 with its initial terms
(the Duhamel integral includes the jump of each input at ``s = 0``). With exponential
indicial functions the forces follow exactly from a few aerodynamic states
(:mod:`indicial.statespace`), so the linear system ``x' = A(U) x + B f`` is stepped
*exactly* over each step ``dt``:

.. math:: x_{n+1} = e^{A\\,dt} x_n + \\Gamma_0 f_n + \\Gamma_1 (f_{n+1} - f_n),

with ``Gamma_0, Gamma_1`` from the matrix exponential of an augmented matrix (the
external forces ``f`` held over a step, ``hold="zoh"``, or interpolated linearly,
``hold="foh"``). Memory is O(1) per step and the cost linear in the length.

The recurrence is evaluated without a Python loop over steps: steps are grouped
into blocks of ``L``; inside a block the response to the block's start state is
``Phi^j s_k`` (one matrix product for all blocks) and the response to the forces a
block-Toeplitz product; the block start states obey the same recurrence with
``Phi^L``, solved the same way, recursively; the recorded outputs are formed per
block directly from the start states. The cost is a few hundred multiply-adds per
step done by BLAS (64 for the free response of an 8-state model), with rounding
errors like those of the plain recursion (the tests hold it to 1e-12 of it).

:func:`stream` yields the response chunk by chunk (bounded memory for any length);
:func:`simulate` returns the whole record (optionally every ``keep_every``-th
sample) and dispatches ``method="history"`` to :mod:`indicial.history`, the paper's
reference convolution solver. Both engines share :mod:`indicial.records` (the
:class:`Response` and the checks of a run), so the history solver does not import
this module.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from . import _checks
from .records import Response, _check_section, check_forces, initial_state, time_grid
from .statespace import assemble

__all__ = ["Response", "check_forces", "concatenate", "discretise", "initial_state",
           "propagate", "propagate_outputs", "simulate", "stream", "time_grid"]

METHODS = ("recursive", "history")
HOLDS = ("zoh", "foh")

#: Block length of the blocked recurrence (see the module docstring).
_BLOCK = 8
#: Default number of steps per chunk of :func:`stream`.
CHUNK = 1 << 16


def _check_keep_every(keep_every) -> int:
    return _checks.integer("keep_every", keep_every, minimum=1)


def _check_chunk(chunk) -> int:
    return _checks.integer("chunk", chunk, minimum=16)  # steps computed at a time


# --------------------------------------------------------------------------- discretisation


@dataclass(frozen=True, eq=False)
class Discrete:
    """The exactly discretised system ``x[n+1] = Phi x[n] + Gamma u[n]``.

    ``u[n] = f[n]`` for ``hold="zoh"`` and ``u[n] = (f[n], f[n+1])`` for ``hold="foh"``;
    outputs ``(q, forces) = C x + D f`` (a section: ``(y, alpha, L_se, M_se)``).
    """

    Phi: np.ndarray
    Gamma: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    hold: str
    coordinates: tuple[str, ...] = ("y", "alpha")
    force_names: tuple[str, ...] = ("L_se", "M_se")

    @property
    def n_coordinates(self) -> int:
        """Number of generalised coordinates ``N``."""
        return len(self.coordinates)


def discretise(structure, model, U: float, rho: float, dt: float,
               hold: str = "foh") -> Discrete:
    """Exact discretisation of the state-space model over a step ``dt``.

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
    model : IndicialModel or LoadModel
        Any load model with ``as_load_model()``.
    U : float
        Wind speed [m/s], > 0.
    rho : float
        Air density [kg/m^3], > 0.
    dt : float
        Time step [s], > 0.
    hold : {"foh", "zoh"}
        External forces interpolated linearly over a step (first-order hold) or held
        constant (zero-order hold).

    Returns
    -------
    Discrete

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.linalg import expm
    >>> from indicial import presets
    >>> from indicial.response import discretise
    >>> from indicial.statespace import assemble
    >>> s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    >>> d = discretise(s, m, U=10.0, rho=1.25, dt=1e-3)
    >>> bool(np.allclose(d.Phi, expm(assemble(s, m, 1.25).A(10.0) * 1e-3)))
    True
    """
    from scipy.linalg import expm

    st = _check_section(structure)
    U = _checks.positive("U", U)
    dt = _checks.positive("dt", dt)
    _checks.choice("hold", hold, HOLDS)
    asm = assemble(st, model, rho)
    A, B = asm.A(U), asm.B
    n, m = B.shape
    if hold == "zoh":
        M = np.zeros((n + m, n + m))
        M[:n, :n] = A * dt
        M[:n, n:] = B * dt
        E = expm(M)
        Phi, Gamma = E[:n, :n], E[:n, n:]
    else:
        # [x; f; df] with f' = df / dt over the step: exp gives Phi, Gamma0, Gamma1 with
        # x(dt) = Phi x + Gamma0 f0 + Gamma1 (f1 - f0).
        M = np.zeros((n + 2 * m, n + 2 * m))
        M[:n, :n] = A * dt
        M[:n, n:n + m] = B * dt
        M[n:n + m, n + m:] = np.eye(m)
        E = expm(M)
        Phi = E[:n, :n]
        G0, G1 = E[:n, n:n + m], E[:n, n + m:]
        Gamma = np.hstack([G0 - G1, G1])
    return Discrete(Phi.copy(), Gamma.copy(), asm.C(U), asm.D.copy(), dt, hold,
                    st.coordinates, st.force_names)


# --------------------------------------------------------------------------- the recurrence


def propagate(Phi: np.ndarray, x0: np.ndarray, n_out: int, Gamma=None, u=None,
              block: int = _BLOCK) -> np.ndarray:
    """States of ``x[0] = x0``, ``x[k+1] = Phi x[k] + Gamma u[k]``, for ``k < n_out - 1``.

    Parameters
    ----------
    Phi : ndarray, shape (n, n)
    x0 : ndarray, shape (n,)
    n_out : int
        Number of states returned (``x[0]`` included).
    Gamma : ndarray, shape (n, m), optional
        Input matrix; the identity when ``None`` (then ``u`` has ``n`` columns).
    u : ndarray, shape (n_out - 1, m), optional
        Inputs; none (a free response) when ``None``.
    block : int
        Block length ``L`` (see the module docstring).

    Returns
    -------
    ndarray, shape (n_out, n)

    Examples
    --------
    >>> import numpy as np
    >>> from indicial.response import propagate
    >>> Phi = np.array([[0.9, 0.1], [-0.1, 0.9]])
    >>> x = propagate(Phi, np.array([1.0, 0.0]), 50)
    >>> bool(np.allclose(x[49], np.linalg.matrix_power(Phi, 49) @ [1.0, 0.0]))
    True
    """
    n = Phi.shape[0]
    L = block
    if u is not None and Gamma is not None:
        m = Gamma.shape[1]
    elif u is not None:
        m = n
    steps = n_out - 1
    if steps <= 2 * L:
        x = np.empty((n_out, n))
        x[0] = x0
        if u is None:
            for k in range(steps):
                x[k + 1] = Phi @ x[k]
        else:
            g = u if Gamma is None else u @ Gamma.T
            for k in range(steps):
                x[k + 1] = Phi @ x[k] + g[k]
        return x

    nb = -(-steps // L)  # blocks of L steps
    P = np.empty((L + 1, n, n))  # P[j] = Phi^j
    P[0] = np.eye(n)
    for j in range(1, L + 1):
        P[j] = Phi @ P[j - 1]

    if u is not None:
        # Forced part inside each block from a zero start: F[k, j-1] = x[kL + j] for
        # j = 1..L, F[k, j-1] = sum_{i<j} Phi^{j-1-i} Gamma u[kL+i] (block Toeplitz).
        G = np.eye(n) if Gamma is None else Gamma
        PG = P[:L] @ G  # (L, n, m): Phi^d Gamma
        W = np.zeros((L * m, L * n))
        for i in range(L):
            for j in range(i + 1, L + 1):
                W[i * m:(i + 1) * m, (j - 1) * n:j * n] = PG[j - 1 - i].T
        up = np.zeros((nb * L, m))
        up[:steps] = u
        F = (up.reshape(nb, L * m) @ W).reshape(nb, L, n)
        e = F[:, L - 1, :]
        starts = propagate(P[L], x0, nb + 1, None, e, block)
    else:
        F = None
        starts = propagate(P[L], x0, nb + 1, None, None, block)

    # x[kL + j] = Phi^j s_k + F[k, j-1] for j = 0..L-1 (no forced part at j = 0).
    Pcat = P[:L].transpose(2, 0, 1).reshape(n, L * n)  # column block j is (Phi^j)^T
    X = (starts[:nb] @ Pcat).reshape(nb, L, n)
    if F is not None:
        X[:, 1:, :] += F[:, :L - 1, :]
    out = np.empty((n_out, n))
    flat = X.reshape(nb * L, n)
    out[: min(n_out, nb * L)] = flat[:n_out]
    if n_out > nb * L:
        out[nb * L] = starts[nb]
    return out


def _forced_blocks(P: np.ndarray, G: np.ndarray, L: int, rows: np.ndarray | None = None):
    """Block-Toeplitz matrix of the forced response inside a block of ``L`` steps.

    Column block ``j - 1`` (``j = 1..L``) maps the block's inputs ``u[kL + i]``
    (row block ``i``) to ``R Phi^{j-1-i} Gamma u`` for ``i < j``, with ``R`` the
    identity or ``rows`` (an output matrix).
    """
    n, m = G.shape
    RP = P[:L] @ G if rows is None else rows @ (P[:L] @ G)  # (L, p, m)
    p = RP.shape[1]
    W = np.zeros((L * m, L * p))
    for i in range(L):
        for j in range(i + 1, L + 1):
            W[i * m:(i + 1) * m, (j - 1) * p:j * p] = RP[j - 1 - i].T
    return W


def propagate_outputs(Phi: np.ndarray, x0: np.ndarray, steps: int, rows: np.ndarray,
                      Gamma=None, u=None, block: int = _BLOCK):
    """Outputs ``rows @ x[k]`` for ``k = 0 .. steps - 1`` and the state ``x[steps]``.

    The recurrence of :func:`propagate`; the outputs are formed block by block from
    the block start states (``rows Phi^j s_k``) without the full state record.

    Returns
    -------
    Y : ndarray, shape (steps, p)
    x_end : ndarray, shape (n,)
    """
    n = Phi.shape[0]
    L = block
    if steps <= 2 * L:
        X = propagate(Phi, x0, steps + 1, Gamma, u, block)
        return X[:steps] @ rows.T, X[steps].copy()
    p = rows.shape[0]
    nb = -(-steps // L)
    P = np.empty((L + 1, n, n))
    P[0] = np.eye(n)
    for j in range(1, L + 1):
        P[j] = Phi @ P[j - 1]
    Y = np.empty((nb * L, p))
    Yb = Y.reshape(nb, L * p)
    RPcat = (rows @ P[:L]).transpose(2, 0, 1).reshape(n, L * p)  # block j: (rows Phi^j)^T
    r = steps - (nb - 1) * L  # steps taken in the last block, 1..L
    if u is not None:
        G = np.eye(n) if Gamma is None else Gamma
        m = G.shape[1]
        up = np.zeros((nb * L, m))
        up[:steps] = u
        ub = up.reshape(nb, L * m)
        W = _forced_blocks(P, G, L)  # states, for the block ends
        e = ub @ W[:, (L - 1) * n:]
        starts = propagate(P[L], x0, nb + 1, None, e, block)
        Wy = _forced_blocks(P, G, L, rows)  # outputs at j = 1..L
        np.matmul(starts[:nb], RPcat, out=Yb)
        Yb[:, p:] += ub @ Wy[:, :(L - 1) * p]
        x_end = P[r] @ starts[nb - 1] + ub[nb - 1] @ W[:, (r - 1) * n:r * n]
    else:
        starts = propagate(P[L], x0, nb + 1, None, None, block)
        np.matmul(starts[:nb], RPcat, out=Yb)
        x_end = P[r] @ starts[nb - 1]
    return Y[:steps], x_end


# --------------------------------------------------------------------------- public API


def stream(
    structure,
    model,
    U: float,
    rho: float,
    t_end: float,
    dt: float,
    x0: Sequence[float] | None = None,
    forces=None,
    *,
    hold: str = "foh",
    keep_every: int = 1,
    chunk: int = CHUNK,
) -> Iterator[Response]:
    """The recursive response, chunk by chunk, in memory bounded by ``chunk``.

    Parameters are those of :func:`simulate` (``method="recursive"``), plus

    chunk : int, optional
        Number of steps computed at a time (memory ~ ``chunk * n_states`` floats).

    Yields
    ------
    Response
        Consecutive, non-overlapping pieces of the record (samples ``k dt`` with ``k`` a
        multiple of ``keep_every``); their concatenation is :func:`simulate`'s result.

    Raises
    ------
    ValueError
        As :func:`simulate`.

    Examples
    --------
    Peak torsion over 100 s (100,000 steps) without keeping the record:

    >>> from indicial import presets
    >>> from indicial.response import stream
    >>> peak = max(abs(r.alpha).max() for r in stream(
    ...     presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 11.69, 1.25,
    ...     t_end=100.0, dt=1e-3, x0=(0.0, 0.01, 0.0, 0.0)))
    >>> round(float(peak), 4)
    0.01
    """
    st = _check_section(structure)
    t_end, dt, n_steps = time_grid(t_end, dt)
    x = initial_state(x0, st)
    f = check_forces(forces, n_steps + 1, st)
    keep = _check_keep_every(keep_every)
    chunk = _check_chunk(chunk)
    disc = discretise(st, model, U, rho, dt, hold)
    return _stream(disc, float(U), n_steps, x, f, keep, chunk)


def _stream(disc: Discrete, U: float, n_steps: int, x0: np.ndarray, f, keep: int,
            chunk: int) -> Iterator[Response]:
    n = disc.Phi.shape[0]
    N = disc.n_coordinates
    state = np.zeros(n)
    state[:2 * N] = x0
    dt = disc.dt
    C, D = disc.C, disc.D
    # Recorded outputs: the structural states (q, q') and the self-excited forces.
    rows = np.zeros((3 * N, n))
    rows[:2 * N, :2 * N] = np.eye(2 * N)
    rows[2 * N:] = C[N:]
    # Chunks hold a multiple of keep_every steps so that kept samples line up.
    chunk = max(keep, (chunk // keep) * keep)
    start = 0
    while start <= n_steps:
        stop = min(start + chunk, n_steps + 1)  # samples start .. stop-1
        count = stop - start
        if f is None:
            u = None
        else:
            fc = np.asarray(f[:, start:min(stop + 1, n_steps + 1)], dtype=float)
            if not np.isfinite(fc).all():
                _checks.finite_array(f"forces[:, {start}:{stop}]", fc)
            if disc.hold == "zoh":
                u = fc[:, :count].T
            else:
                nxt = fc[:, 1:count + 1]
                if nxt.shape[1] < count:  # the very last sample has no successor
                    nxt = np.hstack([nxt, fc[:, -1:]])
                u = np.vstack([fc[:, :count], nxt]).T
        # Outputs at samples start .. stop-1 and the state at stop (carried over).
        Y, state = propagate_outputs(disc.Phi, state, count, rows, disc.Gamma, u)
        idx = np.arange(start, stop)
        if keep > 1:
            sel = idx % keep == 0
            Y, idx = Y[sel], idx[sel]
            if f is not None:
                fk = fc[:, :count][:, sel]
        elif f is not None:
            fk = fc[:, :count]
        if f is not None:
            Y[:, 2 * N:] += fk.T @ D[N:].T
        Y = Y.T
        yield Response(
            t=idx * dt, q=Y[:N], qdot=Y[N:2 * N], forces=Y[2 * N:], U=U, method="recursive",
            dt=dt * keep, coordinates=disc.coordinates, force_names=disc.force_names,
        )
        start = stop


def concatenate(pieces: Sequence[Response]) -> Response:
    """Join consecutive pieces of a record (for example from :func:`stream`)."""
    pieces = list(pieces)
    if not pieces:
        raise ValueError("pieces must hold at least one Response")
    first = pieces[0]
    if len(pieces) == 1:
        return first
    cat = {name: np.concatenate([getattr(p, name) for p in pieces], axis=-1)
           for name in ("t", "q", "qdot", "forces")}
    return Response(**cat, U=first.U, method=first.method, dt=first.dt,
                    coordinates=first.coordinates, force_names=first.force_names)


def simulate(
    structure,
    model,
    U: float,
    rho: float,
    t_end: float,
    dt: float,
    x0: Sequence[float] | None = None,
    method: str = "recursive",
    forces=None,
    *,
    hold: str = "foh",
    keep_every: int = 1,
    integrator: str | None = None,
    beta: float | None = None,
    window: float | None = None,
) -> Response:
    """Response of the structure released at ``t = 0`` (aerodynamic states at rest).

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
        Structural properties (a coupled mass matrix is taken into account); a section
        is the one-strip case of a modal structure.
    model : IndicialModel or LoadModel
        The self-excited load model, anything with ``as_load_model()``.
    U : float
        Mean wind speed [m/s], > 0.
    rho : float
        Air density [kg/m^3], > 0.
    t_end : float
        Duration [s]; the grid is ``t = k dt``, ``k = 0 .. floor(t_end/dt)``.
    dt : float
        Time step [s], ``0 < dt <= t_end``.
    x0 : sequence of 2N floats, optional
        ``(q0, qdot0)``: on a section ``(y0 [m], alpha0 [rad], ydot0 [m/s], alphadot0
        [rad/s])``; default at rest.
    method : {"recursive", "history"}
        ``"recursive"``: the state-space model stepped exactly. ``"history"``: the
        paper's full-history convolution solver (:func:`indicial.history.simulate_history`),
        cost O(n^2).
    forces : array_like, shape (N, n), optional
        External forces at the ``n`` samples of the grid, the inputs of
        :func:`indicial.state_space`: on a section lift (positive upwards) [N/m] and
        moment (nose-up) [N m/m] per unit length; on a modal structure generalised
        forces.
    hold : {"foh", "zoh"}, optional
        Recursive method: forces interpolated linearly over a step, or held.
    keep_every : int, optional
        Recursive method: keep every ``keep_every``-th sample (the run is computed in
        chunks, so memory is that of the kept record).
    integrator, beta, window : optional
        History method only: ``"rk4"`` (default) or ``"newmark"`` with ``beta`` (``gamma
        = 1/2``), and the fading-memory window [s]; see
        :func:`indicial.history.simulate_history`.

    Returns
    -------
    Response

    Raises
    ------
    ValueError
        On an invalid section or model, ``U``, ``rho``, ``t_end``, ``dt``, ``x0``
        (not 4 finite numbers), ``forces`` (wrong shape or not finite), ``method``,
        ``hold``, ``keep_every``, or options of one method given to the other.

    References
    ----------
    M. Costa, C. Borri, "Application of indicial functions in bridge deck
    aeroelasticity", J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881,
    doi:10.1016/j.jweia.2006.06.004 (Sec. 4.1.1, Eq. 9; Sec. 5).

    Examples
    --------
    The paper's Fig. 4: the B/D = 12.5 section at 11.69 m/s, released twisted.

    >>> from indicial import simulate, presets
    >>> r = simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, U=11.69,
    ...              rho=1.25, t_end=5.0, dt=1e-3, x0=(0.0, 0.01, 0.0, 0.0))
    >>> r.t.size, bool(abs(r.alpha[-500:]).max() < 0.01)
    (5001, True)
    """
    from ._memory import check_simulate  # refuse a run that would not fit, before any work

    check_simulate(t_end, dt, method, keep_every=keep_every, window=window)
    if not isinstance(method, str):
        raise ValueError(f"method must be one of 'recursive', 'history'; got {method!r}")
    _checks.choice("method", method, METHODS)
    if method == "history":
        if hold != "foh" or keep_every != 1:
            raise ValueError(
                "hold and keep_every apply to method='recursive' only; got "
                f"hold={hold!r}, keep_every={keep_every!r} with method='history'"
            )
        from .history import simulate_history

        return simulate_history(
            structure, model, U, rho, t_end, dt, x0, forces,
            integrator="rk4" if integrator is None else integrator,
            beta=beta, window=window,
        )
    extra = {k: v for k, v in (("integrator", integrator), ("beta", beta),
                               ("window", window)) if v is not None}
    if extra:
        raise ValueError(
            f"{', '.join(extra)} apply to method='history' only; got {extra} with "
            f"method='recursive'"
        )
    return concatenate(stream(structure, model, U, rho, t_end, dt, x0, forces,
                              hold=hold, keep_every=keep_every))
