"""How the buffeting response depends on each flutter derivative, for weighting a fit.

A fitted load model replaces the derivatives ``X_j(U_red)`` in the impedance
``Z(f) = K - w^2 M + i w C - (aerodynamic stiffness + i w damping)`` (the spectral
method on the derivatives, :func:`~indicial.wind.random_response.derivative_frequency_response`).
To first order a misfit ``dX_j`` changes each response variance by

.. math:: \\frac{\\delta\\sigma_r^2}{\\sigma_r^2} = \\int a_{rj}(U_{red})\\,
          \\delta X_j(U_{red})\\, dU_{red}, \\qquad
          a_{rj} = -\\frac{2}{\\sigma_r^2} \\mathrm{Re}\\big[\\phi_r^T H\\, \\partial_j Z\\,
          S_{qq} \\phi_r\\big] \\frac{df}{dU_{red}},

``H = Z^{-1}`` on the inputs, ``S_qq = H S_ff H^*`` and ``f = U / (U_red B)``. On the
points of a fit, with ``a_n = a(U_red,n) dU_red,n``, Cauchy-Schwarz bounds the sum by a
sum of squares: ``(sum a_n dX_n)^2 <= (sum |a_n|) sum |a_n| dX_n^2``. So residuals
weighted by ``w_jn^2 = sum_{r, U} (sum_n |a_n|) |a_n|`` make the fit's cost a bound on
the squared relative errors of all the variances at all the speeds (:func:`buffeting_weights`).
"""

from __future__ import annotations

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import ALL_NAMES
from .random_response import derivative_frequency_response

#: where each derivative enters the per-unit-length impedance of (lateral, vertical,
#: torsion): (force row, motion column, power of B, damping (i w) or stiffness)
_PLACE = {}
for _r, _row in enumerate([["P4", "P6", "P3"], ["H6", "H4", "H3"], ["A6", "A4", "A3"]]):
    for _c, _n in enumerate(_row):
        _PLACE[_n] = (_r, _c, (_r == 2) + (_c == 2), False)
for _r, _row in enumerate([["P1", "P5", "P2"], ["H5", "H1", "H2"], ["A5", "A1", "A2"]]):
    for _c, _n in enumerate(_row):
        _PLACE[_n] = (_r, _c, (_r == 2) + (_c == 2), True)


def buffeting_weights(buffeting, speeds, U_red, nodes=None) -> dict:
    """Weights of a fit's residuals that serve the buffeting response (module docstring).

    Parameters
    ----------
    buffeting : Buffeting
        With its flutter derivatives (``Buffeting(derivatives=...)``).
    speeds : sequence of float
        Mean wind speeds [m/s] whose responses the fit serves.
    U_red : array_like
        The fit's reduced velocities (increasing).
    nodes : sequence of float, optional
        Response positions along a bridge [m] (default the buffeting's).

    Returns
    -------
    dict
        Derivative name -> weight per point (per unit of the derivative): residuals
        ``w_jn (X_model - X_data)`` sum to the bound of the module docstring.

    Raises
    ------
    ValueError
        Without derivatives, or for a speed not > 0.
    """
    buf = buffeting
    if buf.derivatives is None:
        raise ValueError("buffeting_weights needs the flutter derivatives: give "
                         "Buffeting(derivatives=...)")
    grid = _checks.increasing("U_red", U_red)
    st = buf.structure
    B = st.B
    G = np.array([[st.modal_integral(c1, c2) for c2 in range(3)] for c1 in range(3)])
    edges = np.concatenate([[grid[0]], 0.5 * (grid[1:] + grid[:-1]), [grid[-1]]])
    width = np.diff(edges)
    w2 = np.zeros((len(ALL_NAMES), grid.size))
    responses = [(n, r) for n, r in buf._responses(nodes) if not n.startswith("q:")]
    for U in speeds:
        U = _checks.positive("speeds[...]", U)
        f = U / (grid * B)
        H = derivative_frequency_response(st, buf.derivatives, buf.rho, f, U)
        Sqq = np.einsum("fij,fjk,flk->fil", H, buf.load_psd(f, U), H.conj())
        variance = buf.spectral(U, nodes, aerodynamics="derivatives").rms
        dZ = -0.5 * buf.rho * B * B * (2 * np.pi * f) ** 2  # per unit of a derivative
        for name, phi in responses:
            a = np.einsum("fij,i->fj", H, phi)  # phi^T H
            v = np.einsum("fij,j->fi", Sqq, phi)  # S_qq phi
            for j, dn in enumerate(ALL_NAMES):
                c1, c2, p, damping = _PLACE[dn]
                g = np.einsum("fi,ij,fj->f", a, G[c1, c2], v)
                dens = -2.0 * (dZ * B**p * (1j if damping else 1.0) * g).real
                an = np.abs(dens) * U / (B * grid**2) * width / max(variance[name]**2, 1e-300)
                w2[j] += an.sum() * an
    return {name: np.sqrt(w2[j]) for j, name in enumerate(ALL_NAMES)}
