"""How the p-k flutter onset moves with each flutter derivative, and the weights of a
fit that serves the onset.

:func:`onset_sensitivity` differentiates the onset of :func:`indicial.eigen_flutter`
on the data with respect to each of the eight derivatives (first-order perturbation of
the flutter eigenvalue); :func:`flutter_weights` turns that into weights of a fit's
residuals around the flutter reduced velocity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from ..aero.derivatives import ALL_NAMES, NAMES, FlutterDerivatives
from .separable import _check_derivatives, _scales


@dataclass(frozen=True, eq=False)
class OnsetSensitivity:
    """How the p-k flutter onset moves with each flutter derivative.

    Attributes
    ----------
    U, f, U_red : float
        The onset of :func:`indicial.eigen_flutter` on the data [m/s], [Hz], and its
        reduced velocity ``U / (f B)`` [-].
    absolute : dict of str to float
        ``dU_crit / dX_j`` [m/s per unit of X_j] for a change of ``X_j`` by the same
        amount at every reduced velocity (which, for any of the interpolations, is a
        change by that amount at the flutter reduced velocity).
    relative : dict of str to float
        ``(X_j / U_crit) dU_crit / dX_j`` with ``X_j`` at the flutter reduced velocity:
        the relative change of the onset per relative change of the derivative [-].
    """

    U: float
    f: float
    U_red: float
    absolute: dict
    relative: dict


def _pk_matrix(section, rho, U, omega, X):
    """The p-k state matrix (as :func:`indicial.eigen_flutter`) for the values ``X``."""
    B = section.B
    Kr = omega * B / U
    H1, H2, H3, H4, A1, A2, A3, A4 = X
    hr = 0.5 * rho
    Cae = hr * U * B * Kr * np.array([[H1, B * H2], [B * A1, B * B * A2]])
    Kae = hr * U * U * Kr * Kr * np.array([[H4, B * H3], [B * A4, B * B * A3]])
    Minv = np.linalg.inv(section.mass_matrix)
    top = np.hstack([np.zeros((2, 2)), np.eye(2)])
    bottom = np.hstack([-Minv @ (section.stiffness_matrix - Kae),
                        -Minv @ (section.damping_matrix - Cae)])
    return np.vstack([top, bottom])


def onset_sensitivity(section, derivatives: FlutterDerivatives, rho: float,
                      reference=None) -> OnsetSensitivity:
    """Sensitivity of the p-k flutter onset to each flutter derivative.

    The eight of a 2-DoF :class:`~indicial.Section`; all 18 (``ALL_NAMES``) of a
    :class:`~indicial.Section3` or :class:`~indicial.ModalStructure`, from the
    multimode p-k matrix of :func:`indicial.eigen_flutter`.

    At the onset ``U_c`` the p-k eigenvalue ``lambda = i omega_c`` of the flutter
    branch solves ``lambda = Lambda(U, omega, X)``, an eigenvalue of the p-k state
    matrix with the derivatives ``X`` at ``U_red = 2 pi U / (omega B)``, with
    ``omega = Im lambda`` and ``Re lambda = 0``. First-order perturbation of that
    eigenvalue (``d Lambda = u^H dA v / u^H v`` with the left and right eigenvectors
    ``u``, ``v``; ``A`` is linear in ``X``) and of the two conditions give, with
    ``Lambda_U = a``, ``Lambda_omega = p + i q`` (finite differences, they include the
    interpolation of ``X``) and ``Lambda_X = e``:

    .. math:: \\frac{dU_c}{dX_j} = -\\frac{\\mathrm{Re}\\, e_j
              + p\\, \\mathrm{Im}\\, e_j / (1 - q)}
              {\\mathrm{Re}\\, a + p\\, \\mathrm{Im}\\, a / (1 - q)}.

    Parameters
    ----------
    section : Section, Section3 or ModalStructure
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.
    rho : float
        Air density [kg/m^3].
    reference : FlutterResult, optional
        :func:`indicial.eigen_flutter` of these derivatives (computed when not given).

    Returns
    -------
    OnsetSensitivity

    Raises
    ------
    ValueError
        If ``section`` is not a structure, ``derivatives`` not FlutterDerivatives,
        ``rho`` not > 0, or there is no p-k flutter onset (``reference.found`` false
        or a divergence) to differentiate.

    Examples
    --------
    The paper's B/D = 12.5 deck (Tables 2-3 derivatives): a 10 % larger ``A1*``
    lowers the onset by about 2.5 %, a 10 % larger ``A2*`` raises it by about 2 %.

    >>> import numpy as np
    >>> from indicial import presets
    >>> from indicial.identify.sensitivity import onset_sensitivity
    >>> fd = presets.STREAMLINED_MODEL.derivatives(np.linspace(1.0, 20.0, 40))
    >>> s = onset_sensitivity(presets.STREAMLINED_SECTION, fd, presets.RHO)
    >>> round(s.U, 2), round(s.relative["A1"], 2), round(s.relative["A2"], 2)
    (15.25, -0.25, 0.21)
    """
    from ..analysis.flutter import eigen_flutter
    from ..structure.modal import ModalStructure, Section3
    from ..structure.section import Section

    if not isinstance(section, (Section, Section3, ModalStructure)):
        raise ValueError(f"section must be a Section, Section3 or ModalStructure, got "
                         f"{type(section).__name__}")
    fd = _check_derivatives(derivatives)
    rho = _checks.positive("rho", rho)
    ref = eigen_flutter(section, fd, rho) if reference is None else reference
    if not getattr(ref, "found", False) or ref.kind != "flutter":
        raise ValueError(
            f"reference must be a p-k flutter onset (found, kind 'flutter') to "
            f"differentiate, got: {getattr(ref, 'message', ref)!r}"
        )
    U_c, lam_c = float(ref.U), complex(ref.eigenvalue)
    if lam_c.imag < 0:
        lam_c = lam_c.conjugate()
    absolute, X0 = _onset_gradient(*_pk_form(section, fd, rho), U_c, lam_c)
    relative = {name: float(absolute[name] * X0[i] / U_c) for i, name in enumerate(absolute)}
    return OnsetSensitivity(U_c, float(ref.f), float(ref.U_red), absolute, relative)



def _pk_form(section, fd, rho):
    """``(matrix(U, omega, X), X_at(U, omega), names)``: the p-k state matrix for
    derivative values ``X``, the data's values at ``U_red = 2 pi U / (omega B)`` and
    their names: the eight of a 2-DoF Section, else all 18 (the multimode p-k's)."""
    from ..structure.section import Section

    B = section.B
    if isinstance(section, Section):
        return ((lambda U, omega, X: _pk_matrix(section, rho, U, omega, X)),
                (lambda U, omega: fd.values(2 * np.pi * U / (omega * B), extrapolate=True)),
                NAMES)
    from ..analysis.pk import _PK
    from ..structure.modal import as_structure

    pk = _PK(as_structure(section), fd, rho, extrapolate=True)
    return ((lambda U, omega, X: pk.matrix_of(X, omega)),
            (lambda U, omega: fd.values_all(2 * np.pi * U / (omega * B), extrapolate=True)),
            ALL_NAMES)


def _onset_gradient(matrix, X_at, names, U_c, lam_c):
    """``dU_c/dX_j`` by name (see :func:`onset_sensitivity`) at the onset ``U_c`` with
    the eigenvalue ``lam_c`` (upper half plane), and the derivatives ``X`` there;
    ``matrix``, ``X_at`` and ``names`` of :func:`_pk_form`."""
    omega_c = lam_c.imag

    def Lam(U, omega):
        lam = np.linalg.eigvals(matrix(U, omega, X_at(U, omega)))
        return lam[np.argmin(np.abs(lam - lam_c))]

    hU, hw = 1e-6 * U_c, 1e-6 * omega_c
    a = (Lam(U_c + hU, omega_c) - Lam(U_c - hU, omega_c)) / (2 * hU)
    dw = (Lam(U_c, omega_c + hw) - Lam(U_c, omega_c - hw)) / (2 * hw)
    p, q = dw.real, dw.imag
    X0 = X_at(U_c, omega_c)
    A0 = matrix(U_c, omega_c, X0)
    lam, V = np.linalg.eig(A0)
    j = int(np.argmin(np.abs(lam - lam_c)))
    v = V[:, j]
    lamL, W = np.linalg.eig(A0.conj().T)  # left eigenvectors: A^H u = conj(lambda) u
    u = W[:, int(np.argmin(np.abs(lamL - np.conj(lam[j]))))]
    denom = np.vdot(u, v)
    zero = np.zeros(len(names))
    base = matrix(U_c, omega_c, zero)
    den = a.real + p * a.imag / (1 - q)
    absolute = {}
    for i, name in enumerate(names):
        unit = zero.copy()
        unit[i] = 1.0
        dA = matrix(U_c, omega_c, unit) - base  # A is affine in X
        e = np.vdot(u, dA @ v) / denom
        absolute[name] = float(-(e.real + p * e.imag / (1 - q)) / den)
    return absolute, X0


#: flutter_weights' defaults: the floor of each derivative's weight (relative to the
#: largest) and the width, in log(U_red), and floor of the weights over the points.
_DERIVATIVE_FLOOR = 0.05
_POINT_WIDTH = 0.5
_POINT_FLOOR = 0.2


def flutter_weights(section, derivatives: FlutterDerivatives, rho: float, reference=None, *,
                    derivative_floor: float = _DERIVATIVE_FLOOR,
                    point_width: float = _POINT_WIDTH,
                    point_floor: float = _POINT_FLOOR) -> np.ndarray:
    """Weights of the fit's residuals that serve the flutter onset of ``section``.

    A misfit ``dX_j`` of derivative ``j`` near the flutter reduced velocity moves the
    onset by ``(dU_c/dX_j) dX_j`` (:func:`onset_sensitivity`). The fit divides each
    derivative's residual by the root mean square ``s_j`` of its data, so the weight
    of derivative ``j`` is ``|dU_c/dX_j| s_j``, relative to the largest and floored at
    ``derivative_floor`` (every derivative still constrains the model). Over the
    points, ``exp(-(ln(U_red / U_red,c) / point_width)^2 / 2)`` floored at
    ``point_floor`` emphasises the data around the flutter reduced velocity
    ``U_red,c``, where the onset is decided, and keeps the rest in the fit.

    Parameters
    ----------
    section : Section, Section3 or ModalStructure
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.
    rho : float
        Air density [kg/m^3].
    reference : FlutterResult, optional
        :func:`indicial.eigen_flutter` of the derivatives (computed when not given).
    derivative_floor, point_floor : float, optional
        Smallest weight of a derivative and of a point, in ``[0, 1]``.
    point_width : float, optional
        Width in ``ln U_red`` of the emphasis around the flutter reduced velocity,
        ``> 0``.

    Returns
    -------
    ndarray, shape (8, n) or (18, n)
        Weights per derivative (H1-H4, A1-A4 on a 2-DoF Section, else all 18 in
        ``ALL_NAMES``' order) and point, largest 1; pass them as ``weights`` to
        :func:`fit_indicial` (or by name to :func:`~indicial.identify.entries.fit_entries`).

    Raises
    ------
    ValueError
        As :func:`onset_sensitivity`, or for a floor outside ``[0, 1]`` or a width not
        ``> 0``.
    """
    derivative_floor = _checks.in_range("derivative_floor", derivative_floor, 0.0, 1.0)
    point_floor = _checks.in_range("point_floor", point_floor, 0.0, 1.0)
    point_width = _checks.positive("point_width", point_width)
    fd = _check_derivatives(derivatives)
    s = onset_sensitivity(section, fd, rho, reference)
    names = tuple(s.absolute)
    scale = _scales(fd.as_array() if names == NAMES else fd.as_array_all())
    w = np.abs([s.absolute[k] for k in names]) * scale
    w = np.maximum(w / w.max(), derivative_floor) if w.max() > 0 else np.ones(len(names))
    z = np.log(fd.U_red / s.U_red) / point_width
    p = np.maximum(np.exp(-0.5 * z**2), point_floor)
    return w[:, None] * (p / p.max())[None, :]
