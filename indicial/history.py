"""The paper's reference solver: full-history convolution, RK4 or Newmark-beta.

Written from the paper (Costa & Borri 2006, Sec. 4.1.1 and 5), not from the
state-space model. The forces are Eq. 9 in time (Eq. 10 with ``t``), generalised to
the :class:`~indicial.loads.LoadModel` (three inputs ``w = y'/U``, ``alpha``,
``theta = b alpha'/U``, memoryless ``direct`` and added-mass ``rate`` terms):

.. math::

    \\frac{F_h(t)}{q B^{n_h}} = \\sum_k \\Big[(S_{hk}\\Phi_{hk}(0) + D_{hk})\\, u_k(t)
        + E_{hk} \\frac{du_k}{ds}(t)
        + S_{hk} \\int_0^t \\dot{\\hat\\Phi}_{hk}(t - \\tau)\\, u_k(\\tau)\\, d\\tau \\Big],

with ``Phi-hat(t) = Phi(U t / b)``. The convolution is evaluated by the rectangular
rule over the whole stored history since ``t = 0`` (samples ``t_j``, ``j < n``, at
step ``n``: the left rule), so every step costs a dot product as long as the history
and a run of ``n`` steps costs O(n^2). The rate terms (``dw/ds = b y''/U^2``,
``dtheta/ds = b^2 alpha''/U^2``) multiply accelerations and are moved to the
left-hand side as aerodynamic mass. The structural equations

.. math:: M \\ddot q + C \\dot q + K q = [-(F_L + L_{ext}),\\ M_{se} + M_{ext}]

are integrated by

* ``integrator="rk4"`` (the paper's choice): classical Runge-Kutta on the
  first-order form, the memory integral held at its value at the start of a step and
  the external forces interpolated linearly;
* ``integrator="newmark"``: Newmark-beta with ``gamma = 1/2`` and ``beta = 1/6``
  (linear acceleration, conditionally stable) or ``1/4`` (average acceleration,
  unconditionally stable), the memory at the end of the step from the samples
  before it.

``window`` keeps only the last ``window`` seconds of history (the fading memory of
Borri & Hoeffer 2000): cost O(n W) instead of O(n^2).

The rectangular rule makes the result first-order accurate in ``dt`` whatever the
integrator; the recursive engine (:mod:`indicial.response`) is exact and is the one
to use for real work. This module is the reference that shows it right.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _checks
from .loads import FORCES, INPUTS, as_load_model
from .response import (
    Response,
    _check_section,
    check_forces,
    initial_state,
    time_grid,
)
from .section import Section, invert_mass

INTEGRATORS = ("rk4", "newmark")

#: Generalised force signs: heave (down) is driven by minus the lift (up).
_S = np.diag([-1.0, 1.0])


class _Loads:
    """The paper's force expression, split into instantaneous and memory parts."""

    def __init__(self, section: Section, model, U: float, rho: float):
        load = as_load_model(model)
        load.check_section(section)  # its moment must be about the section's elastic axis
        b, B = section.b, section.B
        self.q = 0.5 * rho * U * U
        self.qs = self.q * np.array([B, B * B])  # F_h = q B^{n_h} (...)

        # Instantaneous coefficients on the inputs: Phi(0) S + D, and E on du/ds.
        inst = load.direct.copy()
        for t in load.terms:
            inst[FORCES.index(t.force), INPUTS.index(t.input)] += t.slope * t.function.initial
        rate = load.rate

        # Inputs from (y, alpha, ydot, alphadot): w = ydot/U, alpha, theta = b alphadot/U.
        Pu = np.zeros((3, 4))
        Pu[0, 2] = 1.0 / U
        Pu[1, 1] = 1.0
        Pu[2, 3] = b / U
        # du/ds: dw/ds = b yddot/U^2, dalpha/ds = b alphadot/U, dtheta/ds = b^2 alphaddot/U^2.
        Pdv = np.zeros((3, 4))
        Pdv[1, 3] = b / U
        Pda = np.zeros((3, 2))
        Pda[0, 0] = b / U**2
        Pda[2, 1] = b * b / U**2
        self.Pu = Pu
        #: F = Fx @ (q, qdot) + Fa @ qddot + qs * memory
        self.Fx = self.qs[:, None] * (inst @ Pu + rate @ Pdv)
        self.Fa = self.qs[:, None] * (rate @ Pda)

        # Memory kernels in time: S (U/b) Phi'(U tau / b), summed per (force, input).
        self.terms = [t for t in load.terms if t.slope != 0.0 and t.function.n_groups > 0]
        self.conv_inputs = sorted({INPUTS.index(t.input) for t in self.terms})
        self.U, self.b = U, b

        M = section.mass_matrix - _S @ self.Fa
        Minv = invert_mass(M)
        KC = np.hstack([section.stiffness_matrix, section.damping_matrix])
        #: qddot = G @ (q, qdot) + H @ (qs * memory + f_ext)
        self.G = Minv @ (_S @ self.Fx - KC)
        self.H = Minv @ _S

    def kernels(self, lags: int, dt: float) -> np.ndarray:
        """``dt * kernel`` at lags ``1..lags``, reversed: shape ``(2, lags, n_conv)``.

        Entry ``[:, lags - m, c]`` weighs the input sampled ``m`` steps back.
        """
        tau = np.arange(lags, 0, -1) * dt  # reversed lags
        s = self.U * tau / self.b
        R = np.zeros((2, lags, len(self.conv_inputs)))
        for t in self.terms:
            h = FORCES.index(t.force)
            c = self.conv_inputs.index(INPUTS.index(t.input))
            R[h, :, c] += (t.slope * self.U / self.b * dt) * t.function.derivative(s)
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


def simulate_history(
    section: Section,
    model,
    U: float,
    rho: float,
    t_end: float,
    dt: float,
    x0: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
    forces=None,
    *,
    integrator: str = "rk4",
    beta: float | None = None,
    window: float | None = None,
) -> Response:
    """The paper's time-domain solver: full-history convolution at every step.

    Parameters
    ----------
    section : Section
    model : IndicialModel or LoadModel
        Any load model with ``as_load_model()``.
    U : float
        Wind speed [m/s], > 0.
    rho : float
        Air density [kg/m^3], > 0.
    t_end, dt : float
        Duration and time step [s]; the grid is ``t = k dt``, ``k = 0 .. floor(t_end/dt)``.
    x0 : sequence of 4 floats, optional
        ``(y0, alpha0, ydot0, alphadot0)`` [m, rad, m/s, rad/s], released at ``t = 0``.
    forces : array_like, shape (2, n), optional
        External lift (up) and moment (nose-up) per unit length on the grid [N/m, N m/m].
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
        With ``method`` ``"history/rk4"`` or ``"history/newmark"``.

    Raises
    ------
    ValueError
        On invalid ``U``, ``rho``, ``t_end``, ``dt``, ``x0``, ``forces``,
        ``integrator``, ``beta`` (outside ``[0, 1/2]``, or given with RK4) or
        ``window`` (not ``>= dt``), or a load model whose ``elastic_axis`` is not
        ``section.a`` (as :func:`indicial.simulate` with ``method="recursive"``).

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
    >>> from indicial.history import simulate_history
    >>> s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    >>> def difference(dt):
    ...     h = simulate_history(s, m, 11.69, 1.25, 0.25, dt, x0=(0.0, 0.01, 0.0, 0.0))
    ...     r = simulate(s, m, 11.69, 1.25, 0.25, dt, x0=(0.0, 0.01, 0.0, 0.0))
    ...     return np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max()
    >>> round(float(difference(1e-3) / difference(5e-4)), 1)
    2.0
    """
    from ._memory import check_history  # refuse a run that would not fit, before any work

    check_history(t_end, dt, window)
    _check_section(section)
    U = _checks.positive("U", U)
    rho = _checks.positive("rho", rho)
    t_end, dt, n_steps = time_grid(t_end, dt)
    x = initial_state(x0)
    f = check_forces(forces, n_steps + 1)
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
    f = np.zeros((2, n_steps + 1)) if f is None else np.asarray(f, dtype=float)

    loads = _Loads(section, model, U, rho)
    n_in = len(loads.conv_inputs)
    R = loads.kernels(lags, dt).reshape(2, lags * n_in)  # rows: lift, moment
    # Each convolution input is one state times a constant (w = ydot/U, alpha,
    # theta = b alphadot/U): its state index and factor.
    Pc = loads.Pu[loads.conv_inputs]
    taps = [(int(np.flatnonzero(row)[0]), float(row[np.flatnonzero(row)[0]])) for row in Pc]
    hist = np.zeros((n_steps + 1) * n_in)  # u_k(t_j), j-major
    mem = np.zeros((n_steps + 1, 2))
    G, H, qs = loads.G, loads.H, loads.qs
    # The 2-DoF arithmetic of a step is a few dozen multiply-adds: plain floats are
    # several times faster than NumPy calls on 2-vectors. Unpacked here:
    (g00, g01, g02, g03), (g10, g11, g12, g13) = G.tolist()
    Hq = H * qs  # acceleration from the memory
    (h00, h01), (h10, h11) = Hq.tolist()
    hf = (f.T @ H.T).tolist()  # acceleration from the external forces at each sample
    rows = [tuple(float(v) for v in x)]

    def memory(n: int):
        """Rectangular rule at t_n over the samples j < n (at most ``lags`` of them)."""
        if n == 0 or n_in == 0:
            return 0.0, 0.0
        k = min(n, lags)
        m = R[:, (lags - k) * n_in:] @ hist[(n - k) * n_in:n * n_in]
        mem[n] = m
        return float(m[0]), float(m[1])

    def record(n, state):
        for c, (j, factor) in enumerate(taps):
            hist[n * n_in + c] = factor * state[j]

    if integrator == "rk4":
        # RK4 on q' = v, v' = G (q, v) + H (qs memory + f), memory held over the step,
        # f interpolated linearly (stage forces at t_n, t_n + dt/2, t_n + dt).
        h2, h6 = 0.5 * dt, dt / 6.0
        for n in range(n_steps):
            q0, q1, v0, v1 = state = rows[n]
            record(n, state)
            m0, m1 = memory(n)
            mc0, mc1 = h00 * m0 + h01 * m1, h10 * m0 + h11 * m1
            fa, fb = hf[n], hf[n + 1]
            ca0, ca1 = mc0 + fa[0], mc1 + fa[1]
            cc0, cc1 = mc0 + fb[0], mc1 + fb[1]
            cb0, cb1 = 0.5 * (ca0 + cc0), 0.5 * (ca1 + cc1)
            # stage 1
            k1q0, k1q1 = v0, v1
            k1v0 = g00 * q0 + g01 * q1 + g02 * v0 + g03 * v1 + ca0
            k1v1 = g10 * q0 + g11 * q1 + g12 * v0 + g13 * v1 + ca1
            # stage 2
            a0, a1 = q0 + h2 * k1q0, q1 + h2 * k1q1
            b0, b1 = v0 + h2 * k1v0, v1 + h2 * k1v1
            k2q0, k2q1 = b0, b1
            k2v0 = g00 * a0 + g01 * a1 + g02 * b0 + g03 * b1 + cb0
            k2v1 = g10 * a0 + g11 * a1 + g12 * b0 + g13 * b1 + cb1
            # stage 3
            a0, a1 = q0 + h2 * k2q0, q1 + h2 * k2q1
            b0, b1 = v0 + h2 * k2v0, v1 + h2 * k2v1
            k3q0, k3q1 = b0, b1
            k3v0 = g00 * a0 + g01 * a1 + g02 * b0 + g03 * b1 + cb0
            k3v1 = g10 * a0 + g11 * a1 + g12 * b0 + g13 * b1 + cb1
            # stage 4
            a0, a1 = q0 + dt * k3q0, q1 + dt * k3q1
            b0, b1 = v0 + dt * k3v0, v1 + dt * k3v1
            k4q0, k4q1 = b0, b1
            k4v0 = g00 * a0 + g01 * a1 + g02 * b0 + g03 * b1 + cc0
            k4v1 = g10 * a0 + g11 * a1 + g12 * b0 + g13 * b1 + cc1
            rows.append((
                q0 + h6 * (k1q0 + 2.0 * (k2q0 + k3q0) + k4q0),
                q1 + h6 * (k1q1 + 2.0 * (k2q1 + k3q1) + k4q1),
                v0 + h6 * (k1v0 + 2.0 * (k2v0 + k3v0) + k4v0),
                v1 + h6 * (k1v1 + 2.0 * (k2v1 + k3v1) + k4v1),
            ))
        record(n_steps, rows[n_steps])
        memory(n_steps)
    else:
        # Newmark-beta, gamma = 1/2: q+ = q~ + beta dt^2 a+, v+ = v~ + gamma dt a+, with
        # the equation of motion at t_{n+1} solved for a+ (memory from samples j <= n).
        gamma = 0.5
        bd, gd = beta * dt * dt, gamma * dt
        (l00, l01), (l10, l11) = np.linalg.inv(
            np.eye(2) - bd * G[:, :2] - gd * G[:, 2:]).tolist()
        q0, q1, v0, v1 = rows[0]
        acc0 = g00 * q0 + g01 * q1 + g02 * v0 + g03 * v1 + hf[0][0]  # memory is 0 at t = 0
        acc1 = g10 * q0 + g11 * q1 + g12 * v0 + g13 * v1 + hf[0][1]
        c_q, c_v = (0.5 - beta) * dt * dt, (1.0 - gamma) * dt
        for n in range(n_steps):
            q0, q1, v0, v1 = state = rows[n]
            record(n, state)
            p0, p1 = q0 + dt * v0 + c_q * acc0, q1 + dt * v1 + c_q * acc1
            w0, w1 = v0 + c_v * acc0, v1 + c_v * acc1
            m0, m1 = memory(n + 1)
            r0 = g00 * p0 + g01 * p1 + g02 * w0 + g03 * w1 + h00 * m0 + h01 * m1 + hf[n + 1][0]
            r1 = g10 * p0 + g11 * p1 + g12 * w0 + g13 * w1 + h10 * m0 + h11 * m1 + hf[n + 1][1]
            acc0, acc1 = l00 * r0 + l01 * r1, l10 * r0 + l11 * r1
            rows.append((p0 + bd * acc0, p1 + bd * acc1, w0 + gd * acc0, w1 + gd * acc1))

    X = np.array(rows)
    # Self-excited forces at the samples: F = Fx x + Fa qddot + qs * memory.
    acc = X @ G.T + (qs * mem + f.T) @ H.T
    F = X @ loads.Fx.T + acc @ loads.Fa.T + qs * mem
    t = np.arange(n_steps + 1) * dt
    return Response(
        t=t, y=X[:, 0].copy(), alpha=X[:, 1].copy(), ydot=X[:, 2].copy(),
        alphadot=X[:, 3].copy(), lift=F[:, 0].copy(), moment=F[:, 1].copy(),
        U=U, method=f"history/{integrator}", dt=dt,
    )
