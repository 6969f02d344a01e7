"""Load models beyond the paper's: thin-airfoil theory and Lin's formulation.

Both are constructors of the general :class:`indicial.LoadModel` (inputs
``w = y'/U``, ``alpha``, ``theta = b alpha'/U``; lift positive upwards, moment about
the elastic axis positive nose-up, heave positive downwards; ``F_L = q B (...)``,
``M = q B^2 (...)``, ``s = U t / b``).

* :func:`thin_airfoil` is Theodorsen's theory written in the time domain: Wagner's
  function on the three-quarter-chord downwash plus the non-circulatory (added-mass)
  terms. With R.T. Jones' two-exponential Wagner function its flutter derivatives are
  Theodorsen's with Jones' rational ``C(k)`` exactly, so the state-space flutter onset
  equals a p-k analysis with that ``C(k)``.
* :func:`lin_model` is Lin's formulation (paper Eq. 15): quasi-steady terms ``d_hk``
  on the velocities, indicial functions on the displacements.
"""

from __future__ import annotations

import math

import numpy as np

from .._support import checks as _checks
from .functions import IndicialFunction, wagner
from .loads import LoadModel, LoadTerm, _as_function


def thin_airfoil(
    a: float = 0.0,
    function: IndicialFunction | None = None,
    *,
    added_mass: bool = True,
    name: str = "",
) -> LoadModel:
    """Theodorsen's thin-airfoil load model in the time domain.

    With ``Q = w + alpha + (1/2 - a) theta`` the downwash at three-quarter chord over
    ``U`` and ``Phi`` Wagner's function (:func:`indicial.wagner` by default):

    .. math::

        \\frac{F_L}{q B} &= 2\\pi\\,(\\Phi * dQ)
            + \\pi \\Big[\\frac{dw}{ds} + \\theta - a \\frac{d\\theta}{ds}\\Big], \\\\
        \\frac{M}{q B^2} &= \\pi \\big(a + \\tfrac12\\big)(\\Phi * dQ)
            + \\frac{\\pi}{2} \\Big[a \\frac{dw}{ds} - \\big(\\tfrac12 - a\\big)\\theta
            - \\big(\\tfrac18 + a^2\\big) \\frac{d\\theta}{ds}\\Big],

    which is Theodorsen's lift ``pi rho b^2 (h'' + U alpha' - b a alpha'') +
    2 pi rho U b C(k) (h' + U alpha + b (1/2 - a) alpha')`` and moment about the
    elastic axis, with ``h = y`` positive downwards, lift up and moment nose-up
    (Hodges & Pierce Eq. 5.305-5.306 with ``C(k)`` replaced by the indicial response),
    divided by ``q B = rho U^2 b`` and ``q B^2 = 2 rho U^2 b^2``. The circulatory part
    is three :class:`indicial.LoadTerm` per force (one per input, all with ``Phi``),
    the non-circulatory part goes into the ``direct`` and ``rate`` matrices.

    Parameters
    ----------
    a : float, optional
        Elastic axis aft of mid-chord in half-chords, in ``[-1, 1]``; it must be the
        ``a`` of the :class:`indicial.Section` the model is used with, so pass
        ``thin_airfoil(a=section.a)``. The model records it as ``elastic_axis`` and
        :func:`indicial.state_space`, :func:`indicial.flutter_onset` and
        :func:`indicial.eigen_flutter` refuse a section with another ``a``.
    function : IndicialFunction, optional
        The indicial lift function; default :func:`indicial.wagner` (R.T. Jones).
    added_mass : bool, optional
        Include the non-circulatory terms (default). Without them the model is not
        Theodorsen's.
    name : str, optional
        A label; default ``"thin airfoil, a = ..."``.

    Returns
    -------
    LoadModel
        With ``elastic_axis = a``.

    Raises
    ------
    ValueError
        If ``a`` is outside ``[-1, 1]`` or ``function`` is not an indicial function.

    Notes
    -----
    The exact ``C(k)`` is not a finite sum of exponentials, so no load model (and no
    state-space model) has Theodorsen's exact derivatives; with Jones' function the
    model's derivatives are :func:`indicial.theodorsen_derivatives` with
    ``approximation="jones"`` to rounding. For a p-k analysis with the exact ``C(k)``
    pass ``theodorsen_derivatives(a)`` to :func:`indicial.eigen_flutter`.
    The model has one aerodynamic state per exponential group and input (12 with
    Jones' function), not the two of the single downwash input: the load model keeps
    one indicial function per input, and the repeated decay rates are harmless.

    References
    ----------
    T. Theodorsen, "General theory of aerodynamic instability and the mechanism of
    flutter", NACA Report 496 (1935).
    Y.C. Fung, *An Introduction to the Theory of Aeroelasticity*, Dover (1969), Ch. 6.
    D.H. Hodges, G.A. Pierce, *Introduction to Structural Dynamics and Aeroelasticity*,
    2nd ed., Cambridge University Press (2011), Ch. 5.

    Examples
    --------
    >>> import numpy as np
    >>> from indicial import flat_plate_derivatives, thin_airfoil
    >>> model = thin_airfoil(a=-0.2)
    >>> model.n_states
    12
    >>> grid = np.linspace(1.0, 20.0, 5)
    >>> fd = flat_plate_derivatives(grid, a=-0.2, approximation="jones")
    >>> bool(np.allclose(model.derivatives(grid).as_array(), fd.as_array(), rtol=1e-12))
    True
    """
    # long for its docstring (the equations, the sign conventions, the reference); the
    # code below is the circulatory terms and the added-mass matrices
    a = _checks.in_range("a", a, -1.0, 1.0)
    phi = wagner() if function is None else _as_function("function", function)
    pi = math.pi
    lift = {"heave_velocity": 2 * pi, "torsion": 2 * pi, "torsion_velocity": 2 * pi * (0.5 - a)}
    arm = pi * (a + 0.5)  # moment slope / lift slope = (a + 1/2) b, over the extra B
    terms = []
    for inp, slope in lift.items():
        terms.append(LoadTerm("lift", inp, slope, phi))
    for inp, slope in lift.items():
        if arm * slope != 0.0:  # a = -1/2: the lift acts at the elastic axis
            terms.append(LoadTerm("moment", inp, arm * slope / (2 * pi), phi))
    direct = np.zeros((2, 3))
    rate = np.zeros((2, 3))
    if added_mass:
        # columns: heave_velocity, torsion, torsion_velocity
        direct[0, 2] = pi  # U alpha' (apparent camber)
        rate[0, 0] = pi  # h''
        rate[0, 2] = -pi * a  # -b a alpha''
        direct[1, 2] = -0.5 * pi * (0.5 - a)
        rate[1, 0] = 0.5 * pi * a
        rate[1, 2] = -0.5 * pi * (0.125 + a * a)
    return LoadModel(
        terms=tuple(terms),
        direct=direct,
        rate=rate,
        name=name or f"thin airfoil, a = {a:g}",
        elastic_axis=a,
    )


def lin_model(
    CL_slope: float,
    CM_slope: float,
    lift_heave: IndicialFunction,
    lift_torsion: IndicialFunction,
    moment_heave: IndicialFunction,
    moment_torsion: IndicialFunction,
    *,
    d_Ly: float = 0.0,
    d_La: float = 0.0,
    d_My: float = 0.0,
    d_Ma: float = 0.0,
    name: str = "",
) -> LoadModel:
    """Lin's formulation of the self-excited forces (paper Eq. 15) as a load model.

    .. math::

        \\frac{F_L}{q B} &= C_L' \\Big[ d_{Ly} \\frac{\\dot y}{U}
            + d_{L\\alpha} \\frac{B \\dot\\alpha}{U}
            + \\varphi_{Ly} * d\\frac{y}{B} + \\varphi_{L\\alpha} * d\\alpha \\Big], \\\\
        \\frac{M}{q B^2} &= C_M' \\Big[ d_{My} \\frac{\\dot y}{U}
            + d_{M\\alpha} \\frac{B \\dot\\alpha}{U}
            + \\varphi_{My} * d\\frac{y}{B} + \\varphi_{M\\alpha} * d\\alpha \\Big],

    ``*`` the Duhamel (Stieltjes) convolution in ``s = U t / b``: quasi-steady terms on
    the velocities, memory on the displacements. What is taken from the paper's
    printed Eq. 15, and why:

    * the moment factor is ``q B^2``, not ``q B^2 / U`` (the same misprint as Eq. 7, see
      the conventions page of the documentation; ``/U`` would not give a moment);
    * the last integral reads ``phi_Ma(t - sigma) alpha'(sigma)``, not
      ``alpha(sigma)``: the lift's torsion integral has ``alpha'``, and only so are
      all four ``phi`` indicial (step-response) functions like the paper's Eq. 7;
    * the stray comma after ``B alpha'/U`` is dropped, and the first integral's lower
      limit ``-inf`` is ``0`` like the others (the section is at rest before ``s = 0``);
    * the ``phi`` are functions of ``s``, as in Eq. 8 and 11, not of ``t``.

    A heave displacement in uniform flow produces no steady force, and the three-input
    :class:`indicial.LoadModel` has no heave-displacement input: the heave functions
    must therefore have ``a0 = 0``. Their exponential groups become terms on
    ``w`` (``d(y/B)/ds = w/2``).

    Parameters
    ----------
    CL_slope, CM_slope : float
        ``dC_L/dalpha``, ``dC_M/dalpha`` [1/rad].
    lift_heave, moment_heave : IndicialFunction
        ``phi_Ly``, ``phi_My`` on ``y/B``; ``a0`` must be 0.
    lift_torsion, moment_torsion : IndicialFunction
        ``phi_La``, ``phi_Ma`` on ``alpha`` (a sequence of ``(a_i, b_i)`` pairs is
        accepted, with ``a0 = 1``).
    d_Ly, d_La, d_My, d_Ma : float, optional
        Quasi-steady coefficients on ``y'/U`` and ``B alpha'/U``.
    name : str, optional
        A label for printing.

    Returns
    -------
    LoadModel

    Raises
    ------
    ValueError
        If a slope or ``d_hk`` is not finite, a function is not an indicial function,
        or a heave function has ``a0 != 0``.

    References
    ----------
    Y.K. Lin, S.T. Ariaratnam, "Stability of bridge motion in turbulent winds",
    J. Struct. Mech. 8 (1980) 1-15.
    M. Costa, C. Borri, J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881, Eq. 15,
    doi:10.1016/j.jweia.2006.06.004.

    Examples
    --------
    The paper's Scanlan-like lift from heave, ``Phi_Ly = 1 - a e^{-b s}`` on ``w``, is
    Lin's with ``d_Ly = 1 - a`` and ``phi_Ly = 2 a b e^{-b s}`` on ``y/B``:

    >>> import numpy as np
    >>> from indicial import IndicialFunction, lin_model, presets
    >>> paper = presets.STREAMLINED_MODEL
    >>> (a, b), = paper.lift_heave.terms
    >>> (c, e), = paper.moment_heave.terms
    >>> lin = lin_model(paper.CL_slope, paper.CM_slope,
    ...                 IndicialFunction([(-2 * a * b, b)], a0=0.0), paper.lift_torsion,
    ...                 IndicialFunction([(-2 * c * e, e)], a0=0.0), paper.moment_torsion,
    ...                 d_Ly=1 - a, d_My=1 - c)
    >>> grid = np.linspace(1.0, 15.0, 8)
    >>> bool(np.allclose(lin.derivatives(grid).as_array(),
    ...                  paper.derivatives(grid).as_array(), rtol=1e-12, atol=1e-12))
    True
    """
    # long for its docstring (the formulation, its equations and its sources); the code
    # below is the model's assembly
    CL = _checks.finite("CL_slope", CL_slope)
    CM = _checks.finite("CM_slope", CM_slope)
    d = {
        name_: _checks.finite(name_, value)
        for name_, value in (("d_Ly", d_Ly), ("d_La", d_La), ("d_My", d_My), ("d_Ma", d_Ma))
    }
    phi = {
        "lift_heave": _as_function("lift_heave", lift_heave),
        "lift_torsion": _as_function("lift_torsion", lift_torsion),
        "moment_heave": _as_function("moment_heave", moment_heave),
        "moment_torsion": _as_function("moment_torsion", moment_torsion),
    }
    for key in ("lift_heave", "moment_heave"):
        if phi[key].a0 != 0.0:
            raise ValueError(
                f"{key} must have a0 = 0 (a heave displacement in uniform flow gives no "
                f"steady force, and the load model has no heave-displacement input), got "
                f"a0 = {phi[key].a0!r}; pass IndicialFunction(terms, a0=0.0)"
            )

    def on_velocity(f: IndicialFunction) -> IndicialFunction:
        # phi * d(y/B) = sum_i -(a_i/2) z_i with dz_i/ds = w - b_i z_i; a function
        # Psi on w gives Psi(0) w + sum c_i b_i z_i: take c_i = -a_i/(2 b_i), Psi(0) = 0.
        c = [(-a_i / (2.0 * b_i), b_i) for a_i, b_i in f.terms]
        return IndicialFunction(tuple(c), a0=sum(ci for ci, _ in c))

    terms = []
    for force, slope, heave, torsion in (
        ("lift", CL, phi["lift_heave"], phi["lift_torsion"]),
        ("moment", CM, phi["moment_heave"], phi["moment_torsion"]),
    ):
        if heave.n_groups:
            terms.append(LoadTerm(force, "heave_velocity", slope, on_velocity(heave)))
        terms.append(LoadTerm(force, "torsion", slope, torsion))
    # B alpha'/U = 2 theta
    direct = np.array(
        [
            [CL * d["d_Ly"], 0.0, 2.0 * CL * d["d_La"]],
            [CM * d["d_My"], 0.0, 2.0 * CM * d["d_Ma"]],
        ]
    )
    return LoadModel(terms=tuple(terms), direct=direct, name=name or "Lin's formulation")
