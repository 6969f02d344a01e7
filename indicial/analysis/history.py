"""The paper's reference solver: full-history convolution, RK4 or Newmark-beta.

Written from the paper (Costa & Borri 2006, Sec. 4.1.1 and 5), not from the
state-space model. The forces per unit length are Eq. 9 in time (Eq. 10 with ``t``),
generalised to the :class:`~indicial.aero.loads.LoadModel` (forces lift, moment, drag;
inputs ``w = y'/U``, ``alpha``, ``theta = b alpha'/U``, ``v = p'/U``; memoryless
``direct`` and added-mass ``rate`` terms):

.. math::

    \\frac{F_h(t)}{q B^{n_h}} = \\sum_k \\Big[(S_{hk}\\Phi_{hk}(0) + D_{hk})\\, u_k(t)
        + E_{hk} \\frac{du_k}{ds}(t)
        + S_{hk} \\int_0^t \\dot{\\hat\\Phi}_{hk}(t - \\tau)\\, u_k(\\tau)\\, d\\tau \\Big],

with ``Phi-hat(t) = Phi(U t / b)``, so the kernel of each term is
``S (U/b) Phi'(U tau / b)``. On a structure in generalised coordinates ``q``
(:mod:`indicial.structure.modal`) each strip sees its own motion ``Phi_n q``, and the
generalised force of force ``h`` driven by input ``k`` is the modal integral
``sign_h B^{n_h} sum_n w_n Phi_n[c_h]^T Phi_n[c_k]`` times the generalised input, an
``N``-vector per input kind (``q'/U``, ``q``, ``b q'/U``, ``q'/U`` for the four
kinds), convolved with the scalar kernel. On a 2-DoF section this is the paper's
expression itself.

The convolution is evaluated by the rectangular rule over the whole stored history
since ``t = 0`` (samples ``t_j``, ``j < n``, at step ``n``: the left rule), so every
step costs a dot product as long as the history and a run of ``n`` steps costs
O(n^2). The rate terms (``dw/ds = b y''/U^2``, ``dtheta/ds = b^2 alpha''/U^2``,
``dv/ds = b p''/U^2``) multiply accelerations and are moved to the left-hand side as
aerodynamic mass. The structural equations

.. math:: M \\ddot q + C \\dot q + K q = Q_{se} + \\mathrm{diag}(\\sigma) f_{ext}

(``sigma`` the structure's ``force_signs``: a section's external lift, up, drives
the heave, down, with a minus sign) are integrated by

* ``integrator="rk4"`` (the paper's choice): classical Runge-Kutta on the
  first-order form, the memory integral held at its value at the start of a step and
  the external forces interpolated linearly;
* ``integrator="newmark"``: Newmark-beta with ``gamma = 1/2`` and ``beta = 1/6``
  (linear acceleration, conditionally stable) or ``1/4`` (average acceleration,
  unconditionally stable), the memory at the end of the step from the samples
  before it.

Both schemes are linear in the state, the memory and the external forces, so a step
is applied as the matrices that the scheme's stages make of them (built once by
running the stages on identity matrices): the same arithmetic as stage by stage, to
rounding, in a few matrix-vector products per step.

``window`` keeps only the last ``window`` seconds of history (the fading memory of
Borri & Hoeffer 2000): cost O(n W) instead of O(n^2).

The rectangular rule makes the result first-order accurate in ``dt`` whatever the
integrator; the recursive engine (:mod:`indicial.analysis.response`) is exact and is the one
to use for real work. This module is the reference that shows it right.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._support import checks as _checks
from ..aero.loads import (
    FORCE_COMPONENT,
    FORCE_POWER,
    FORCE_SIGN,
    FORCES,
    INPUT_COMPONENT,
    INPUT_IS_RATE,
    INPUTS,
    as_load_model,
)
from .records import Response, check_forces, initial_state, time_grid
from ..structure.section import invert_mass
from ..structure.modal import ModalStructure, as_structure

INTEGRATORS = ("rk4", "newmark")


class _Loads:
    """The paper's force expression on generalised coordinates, split into
    instantaneous and memory parts.

    The generalised self-excited force is
    ``Q_se = Fx (q, q') + Fa q'' + Q_mem`` with ``Q_mem`` the convolutions.
    """

    def __init__(self, st: ModalStructure, model, U: float, rho: float):
        load = as_load_model(model)
        load.check_section(st)  # its moment must be about the structure's elastic axis
        N, b, B = st.n_coordinates, st.b, st.B
        qd = 0.5 * rho * U * U
        self.N, self.U, self.b = N, U, b

        def gen(h: int, k: int) -> np.ndarray:
            """Generalised force (N x N, on the generalised input of kind k) of force h
            per unit of its normalised value F_h / (q B^{n_h}), times q."""
            return (qd * FORCE_SIGN[h] * B ** FORCE_POWER[h]) * st.modal_integral(
                FORCE_COMPONENT[h], INPUT_COMPONENT[k])

        #: generalised input of each kind on (q, q'): u_k = fac_k q'/U (velocities) or q
        self.fac = [b if name == "torsion_velocity" else 1.0 for name in INPUTS]
        self.Fx, self.Fa = self._instantaneous(load, gen)
        self._memory(load, gen)
        M = st.mass - self.Fa
        self.Minv = invert_mass(M)
        KC = np.hstack([st.stiffness, st.damping])
        #: q'' = G (q, q') + Minv (Q_mem + Q_ext)
        self.G = self.Minv @ (self.Fx - KC)

    def _instantaneous(self, load, gen):
        """The memoryless forces: ``Fx`` (N, 2N) on ``(q, q')`` and ``Fa`` (N, N) on ``q''``.

        Coefficients on the inputs: ``Phi(0) S + D``, and ``E`` on ``du/ds`` with
        ``du/ds = (b/U) du/dt``: ``b fac q''/U^2`` (velocity inputs), ``b q'/U`` (alpha).
        """
        N, U, b = self.N, self.U, self.b
        inst = load.direct.copy()
        for t in load.terms:
            inst[FORCES.index(t.force), INPUTS.index(t.input)] += t.slope * t.function.initial
        rate = load.rate
        Fx = np.zeros((N, 2 * N))  # on (q, q')
        Fa = np.zeros((N, N))  # on q''
        for h in range(len(FORCES)):
            for k in range(len(INPUTS)):
                if inst[h, k] == 0.0 and rate[h, k] == 0.0:
                    continue
                G = gen(h, k)
                if INPUT_IS_RATE[k]:
                    Fx[:, N:] += (inst[h, k] * self.fac[k] / U) * G
                    Fa += (rate[h, k] * self.fac[k] * b / U**2) * G
                else:
                    Fx[:, :N] += inst[h, k] * G
                    Fx[:, N:] += (rate[h, k] * b / U) * G
        return Fx, Fa

    def _memory(self, load, gen):
        """The terms with a kernel, grouped by input kind and force.

        Only the coordinates that some generalised force of the kind depends on are kept
        (on a section: y' for w, alpha for alpha, alpha' for theta). Sets ``pairs``,
        ``kinds``, ``forces``, ``width``, ``index``, ``factor`` and ``W``.
        """
        N, U = self.N, self.U
        terms = [t for t in load.terms if t.slope != 0.0 and t.function.n_groups > 0]
        pairs = {}  # (k, h) -> terms
        for t in terms:
            h, k = FORCES.index(t.force), INPUTS.index(t.input)
            if gen(h, k).any():
                pairs.setdefault((k, h), []).append(t)
        self.kinds = sorted({k for k, _ in pairs})
        self.forces = sorted({h for _, h in pairs})
        cols = []
        for k in self.kinds:
            used = np.zeros(N, dtype=bool)
            for h in self.forces:
                if (k, h) in pairs:
                    used |= np.any(gen(h, k) != 0.0, axis=0)
            cols.append(np.flatnonzero(used))
        nk, nh = len(self.kinds), len(self.forces)
        width = max((c.size for c in cols), default=0)
        #: channel (kind i, slot c) is factor[i, c] * x[index[i, c]], x = (q, q')
        self.index = np.zeros((nk, width), dtype=int)
        self.factor = np.zeros((nk, width))
        #: Q_mem = W @ m.ravel() with m[i, j, c] the convolution of force j's kernel
        #: with channel (i, c)
        W = np.zeros((N, nk, nh, width))
        for i, (k, c) in enumerate(zip(self.kinds, cols)):
            if INPUT_IS_RATE[k]:
                self.index[i, :c.size] = N + c
                self.factor[i, :c.size] = self.fac[k] / U
            else:
                self.index[i, :c.size] = c
                self.factor[i, :c.size] = 1.0
            for j, h in enumerate(self.forces):
                if (k, h) in pairs:
                    W[:, i, j, :c.size] = gen(h, k)[:, c]
        self.W = W.reshape(N, nk * nh * width)
        self.pairs = pairs
        self.width = width

    @property
    def has_memory(self) -> bool:
        return bool(self.pairs) and self.width > 0

    def kernels(self, lags: int, dt: float) -> np.ndarray:
        """``dt * kernel`` at lags ``1..lags``, reversed: shape ``(kinds, forces, lags)``.

        Entry ``[i, j, lags - m]`` weighs the input sampled ``m`` steps back; the
        kernel of each term is ``S (U/b) Phi'(U tau / b)``, summed per (force, input).
        """
        tau = np.arange(lags, 0, -1) * dt  # reversed lags
        s = self.U * tau / self.b
        R = np.zeros((len(self.kinds), len(self.forces), lags))
        for (k, h), terms in self.pairs.items():
            i, j = self.kinds.index(k), self.forces.index(h)
            for t in terms:
                R[i, j] += (t.slope * self.U / self.b * dt) * t.function.derivative(s)
        # Far back, exp(-b_i s) underflows through the subnormal numbers, whose
        # arithmetic is many times slower; below the smallest normal float the kernel
        # is zero to working precision anyway.
        R[np.abs(R) < np.finfo(float).tiny] = 0.0
        return R


def _check_integrator(integrator, beta) -> tuple[str, float | None]:
    _checks.choice("integrator", integrator, INTEGRATORS)
    if integrator == "rk4":
        if beta is not None:
            raise ValueError(f"beta applies to integrator='newmark' only; got beta={beta!r} "
                             "with integrator='rk4'")
        return integrator, None
    beta = 0.25 if beta is None else _checks.in_range("beta", beta, 0.0, 0.5)
    return integrator, beta


def _rk4_maps(A: np.ndarray, dt: float):
    """Classical RK4 on ``x' = A x + c(t)``, ``c`` at ``t_n``, ``t_n + dt/2`` (the mean
    of the two ends), ``t_n + dt``: the step as ``x+ = P x + Wa c(t_n) + Wc c(t_n+dt)``.

    The stages are run on matrices (columns: x, c(t_n), c(t_n + dt)).
    """
    n = A.shape[0]
    Z, I = np.zeros((n, n)), np.eye(n)
    x = np.hstack([I, Z, Z])
    ca, cc = np.hstack([Z, I, Z]), np.hstack([Z, Z, I])
    cb = 0.5 * (ca + cc)
    h2, h6 = 0.5 * dt, dt / 6.0
    k1 = A @ x + ca
    k2 = A @ (x + h2 * k1) + cb
    k3 = A @ (x + h2 * k2) + cb
    k4 = A @ (x + dt * k3) + cc
    step = x + h6 * (k1 + 2.0 * (k2 + k3) + k4)
    return step[:, :n], step[:, n:2 * n], step[:, 2 * n:]


def _newmark_maps(G: np.ndarray, dt: float, beta: float, gamma: float = 0.5):
    """Newmark-beta on ``q'' = G (q, q') + c``: the step on ``z = (q, q', q'')`` as
    ``z+ = T z + Tc c(t_{n+1})``.

    Predictors ``q~ = q + dt q' + (1/2 - beta) dt^2 q''``, ``v~ = q' + (1 - gamma) dt q''``;
    the equation of motion at ``t_{n+1}`` solved for ``a+``;
    ``q+ = q~ + beta dt^2 a+``, ``v+ = v~ + gamma dt a+``.
    """
    N = G.shape[0]
    I, Z = np.eye(N), np.zeros((N, N))
    bd, gd = beta * dt * dt, gamma * dt
    pred = np.block([[I, dt * I, (0.5 - beta) * dt * dt * I],
                     [Z, I, (1.0 - gamma) * dt * I]])  # (q~, v~) from z
    L = np.linalg.inv(np.eye(N) - bd * G[:, :N] - gd * G[:, N:])
    acc = L @ G @ pred  # a+ from z (plus L c)
    corr = np.vstack([bd * I, gd * I])
    T = np.vstack([pred + corr @ acc, acc])
    Tc = np.vstack([corr @ L, L])
    return T, Tc


def simulate_history(
    structure,
    model,
    U: float,
    rho: float,
    t_end: float,
    dt: float,
    x0: Sequence[float] | None = None,
    forces=None,
    *,
    integrator: str = "rk4",
    beta: float | None = None,
    window: float | None = None,
) -> Response:
    """The paper's time-domain solver: full-history convolution at every step.

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
        Structural properties (a section is the one-strip case of a modal structure).
    model : IndicialModel or LoadModel
        Any load model with ``as_load_model()``.
    U : float
        Wind speed [m/s], > 0.
    rho : float
        Air density [kg/m^3], > 0.
    t_end, dt : float
        Duration and time step [s]; the grid is ``t = k dt``, ``k = 0 .. floor(t_end/dt)``.
    x0 : sequence of 2N floats, optional
        ``(q0, qdot0)`` released at ``t = 0``: on a section ``(y0, alpha0, ydot0,
        alphadot0)`` [m, rad, m/s, rad/s]; default at rest.
    forces : array_like, shape (N, n), optional
        External forces on the grid, as for :func:`indicial.simulate`: on a section
        lift (up) and moment (nose-up) per unit length [N/m, N m/m]; on a modal
        structure generalised forces.
    integrator : {"rk4", "newmark"}
        Time integrator of the structural equations (see the module docstring).
    beta : float, optional
        Newmark's ``beta`` in ``[0, 1/2]`` with ``gamma = 1/2``; default ``1/4``. The
        paper compares ``1/6`` and ``1/4``.
    window : float, optional
        Fading-memory window [s], ``>= dt``: only the last ``window`` seconds of
        history enter the convolutions. Default: the whole history.

    Returns
    -------
    Response
        With ``method`` ``"history/rk4"`` or ``"history/newmark"``, the structure's
        coordinates and its self-excited forces ``force_signs * Q_se`` (on a section
        lift and moment), as :func:`indicial.simulate`.

    Raises
    ------
    ValueError
        On an invalid structure, ``U``, ``rho``, ``t_end``, ``dt``, ``x0``,
        ``forces``, ``integrator``, ``beta`` (outside ``[0, 1/2]``, or given with RK4)
        or ``window`` (not ``>= dt``), or a load model whose ``elastic_axis`` is not
        the structure's ``a`` (as :func:`indicial.simulate` with ``method="recursive"``).

    References
    ----------
    M. Costa, C. Borri, "Application of indicial functions in bridge deck
    aeroelasticity", J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881,
    doi:10.1016/j.jweia.2006.06.004 (Eq. 9-10, Sec. 5).
    C. Borri, W. Hoeffer (2000), the fading memory of self-excited forces, as cited
    and used in Sec. 5 of Costa & Borri (2006).

    Examples
    --------
    A quarter second of the B/D = 12.5 section at 11.69 m/s, against the exact
    recursive engine: the rectangular rule is first-order accurate, so halving ``dt``
    halves the difference.

    >>> import numpy as np
    >>> from indicial import presets, simulate
    >>> from indicial.analysis.history import simulate_history
    >>> s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    >>> def difference(dt):
    ...     h = simulate_history(s, m, 11.69, 1.25, 0.25, dt, x0=(0.0, 0.01, 0.0, 0.0))
    ...     r = simulate(s, m, 11.69, 1.25, 0.25, dt, x0=(0.0, 0.01, 0.0, 0.0))
    ...     return np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max()
    >>> round(float(difference(1e-3) / difference(5e-4)), 1)
    2.0
    """
    from .._support.memory import check_history  # refuse a run that would not fit, before any work

    check_history(t_end, dt, window)
    st, U, rho, t_end, dt, n_steps, x, f, integrator, beta, lags = _history_inputs(
        structure, U, rho, t_end, dt, x0, forces, integrator, beta, window)
    loads = _Loads(st, model, U, rho)
    _checks.at_rest(x, f)
    # Generalised external forces, then their acceleration Minv S f at every sample.
    fq = (np.zeros((n_steps + 1, st.n_coordinates)) if f is None
          else np.asarray(f, dtype=float).T * st.force_signs)
    af = fq @ loads.Minv.T
    P, WQ, drive, Z, shift = _scheme(loads, integrator, beta, dt, x, af)
    Q = _march(loads, P, WQ, drive, Z, shift, lags, dt)
    return _history_response(st, loads, Z, Q, af, U, dt, integrator)


def _history_inputs(structure, U, rho, t_end, dt, x0, forces, integrator, beta, window):
    """The checked inputs of :func:`simulate_history`, with ``lags``, the number of
    past samples the convolutions use (``>= 1``)."""
    st = as_structure(structure)
    U = _checks.positive("U", U)
    rho = _checks.air_density("rho", rho, stacklevel=5)  # the warning names the caller's line
    t_end, dt, n_steps = time_grid(t_end, dt)
    x = initial_state(x0, st)
    f = check_forces(forces, n_steps + 1, st)
    integrator, beta = _check_integrator(integrator, beta)
    if window is not None:
        window = _checks.positive("window", window)
        if window < dt:
            raise ValueError(f"window must be >= dt = {dt!r} (or None for the whole "
                             f"history), got {window!r}")
        lags = min(n_steps, int(round(window / dt)))
    else:
        lags = n_steps
    lags = max(lags, 1)
    return st, U, rho, t_end, dt, n_steps, x, f, integrator, beta, lags


def _scheme(loads: _Loads, integrator: str, beta, dt: float, x, af):
    """The step of the integrator as matrices: ``(P, WQ, drive, Z, shift)``.

    ``Z[n + 1] = P Z[n] + WQ Q_mem[n + shift] + drive[n]``; ``Z`` (the record, its first
    row set from ``x``) holds ``(q, q')`` (RK4) or ``(q, q', q'')`` (Newmark).
    """
    G, Minv = loads.G, loads.Minv
    N = loads.N
    n_steps = af.shape[0] - 1
    if integrator == "rk4":
        # x = (q, q'): x' = A x + (0, Minv (Q_mem + Q_ext)), memory held over the step
        # (the value at t_n from the samples j < n), Q_ext interpolated linearly.
        A = np.zeros((2 * N, 2 * N))
        A[:N, N:] = np.eye(N)
        A[N:] = G
        P, Wa, Wc = _rk4_maps(A, dt)
        Wa, Wc = Wa[:, N:], Wc[:, N:]  # the forcing enters the accelerations only
        WQ = (Wa + Wc) @ Minv  # on Q_mem
        drive = af[:-1] @ Wa.T + af[1:] @ Wc.T
        Z = np.empty((n_steps + 1, 2 * N))
        Z[0] = x
        return P, WQ, drive, Z, 0  # step n uses the memory at t_n
    # z = (q, q', q''): the memory at t_{n+1} from the samples j <= n.
    T, Tc = _newmark_maps(G, dt, beta)
    WQ = Tc @ Minv
    drive = af[1:] @ Tc.T
    Z = np.empty((n_steps + 1, 3 * N))
    Z[0, :2 * N] = x
    Z[0, 2 * N:] = G @ x + af[0]  # the memory is zero at t = 0
    return T, WQ, drive, Z, 1


def _march(loads: _Loads, P, WQ, drive, Z, shift: int, lags: int, dt: float) -> np.ndarray:
    """Fill the record ``Z`` step by step; returns ``Q_mem`` at the samples (n + 1, N)."""
    n_steps = Z.shape[0] - 1
    Q = np.zeros((n_steps + 1, loads.N))  # Q_mem at the samples
    if not loads.has_memory:
        for n in range(n_steps):
            Z[n + 1] = P @ Z[n] + drive[n]
        return Q
    R = loads.kernels(lags, dt)  # (kinds, forces, lags)
    W = loads.W
    index, factor = loads.index, loads.factor
    hist = np.zeros((len(loads.kinds), n_steps + 1, loads.width))  # u(t_j)
    for n in range(n_steps):
        z = Z[n]
        hist[:, n, :] = factor * z[index]
        j = n + shift  # the memory at t_j from samples before it
        if j > 0:
            k = min(j, lags)
            m = np.matmul(R[:, :, lags - k:], hist[:, j - k:j, :])
            Q[j] = W @ m.ravel()
        Z[n + 1] = P @ z + WQ @ Q[n + shift] + drive[n]
    if shift == 0:  # the memory at the last sample, for the forces
        hist[:, n_steps, :] = factor * Z[n_steps][index]
        k = min(n_steps, lags)
        m = np.matmul(R[:, :, lags - k:], hist[:, n_steps - k:n_steps, :])
        Q[n_steps] = W @ m.ravel()
    return Q


def _history_response(st, loads: _Loads, Z, Q, af, U, dt, integrator) -> Response:
    """The record with the self-excited forces ``Q_se = Fx x + Fa q'' + Q_mem``."""
    N = st.n_coordinates
    n_steps = Z.shape[0] - 1
    X = Z[:, :2 * N]
    acc = X @ loads.G.T + Q @ loads.Minv.T + af
    Qse = X @ loads.Fx.T + acc @ loads.Fa.T + Q
    t = np.arange(n_steps + 1) * dt
    return Response(
        t=t, q=X[:, :N].T.copy(), qdot=X[:, N:].T.copy(),
        forces=(Qse * st.force_signs).T.copy(), U=U, method=f"history/{integrator}",
        dt=dt, coordinates=st.coordinates, force_names=st.force_names,
    )
