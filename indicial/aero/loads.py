"""Self-excited load models built from indicial functions.

The general model (:class:`LoadModel`) is a matrix of indicial functions from three
dimensionless inputs to two forces. With ``q = rho U^2 / 2`` and ``s = U t / b``:

.. math::

    \\frac{F_h(s)}{q B^{n_h}} = \\sum_k \\Big[ S_{hk} \\int_0^s \\Phi_{hk}(s-\\sigma)\\,du_k(\\sigma)
        + D_{hk}\\, u_k(s) + E_{hk}\\, \\frac{du_k}{ds}(s) \\Big],

for the forces ``h`` = lift (positive upwards, ``n = 1``), moment about the elastic
axis (positive nose-up, ``n = 2``) and drag (positive downwind, ``n = 1``: normalised
by the width ``B`` like the lift), and the inputs ``k``

* ``heave_velocity``: ``w = y'/U`` (heave positive downwards),
* ``torsion``: ``alpha``,
* ``torsion_velocity``: ``theta = b alpha'/U``,
* ``lateral_velocity``: ``v = p'/U`` (lateral motion ``p`` positive downwind).

With drag and the lateral input the model represents all 18 flutter derivatives
(P1*-P6*, H1*-H6*, A1*-A6*); a model without them is the 2-DoF model of the paper,
and its lateral derivatives are zero.

The convolution is a Duhamel (Stieltjes) integral that includes the jump of ``u``
at ``s = 0``. ``S`` are slopes, ``D`` memoryless (quasi-steady) and ``E``
non-circulatory rate coefficients. The paper's Scanlan-like model
(:class:`IndicialModel`, Eq. 7-10) uses the first two inputs, ``D = E = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from .derivatives import FlutterDerivatives
from .functions import IndicialFunction

FORCES = ("lift", "moment", "drag")
INPUTS = ("heave_velocity", "torsion", "torsion_velocity", "lateral_velocity")
_FORCE_SYMBOL = {"lift": "L", "moment": "M", "drag": "D"}
_INPUT_SYMBOL = {"heave_velocity": "y", "torsion": "a", "torsion_velocity": "t",
                 "lateral_velocity": "p"}
#: Power of ``B`` in each force's normalisation ``q B^n``.
FORCE_POWER = (1, 2, 1)
#: The component of the deck motion (lateral p, heave y, torsion alpha = 0, 1, 2) that
#: each force acts on and each input is made of, and the sign that turns the force into
#: the generalised force on that component (the lift, up, drives the heave, down, with -1).
FORCE_COMPONENT = (1, 2, 0)
FORCE_SIGN = (-1.0, 1.0, 1.0)
INPUT_COMPONENT = (1, 2, 2, 0)
#: Whether the input is made of the velocity (True) or the displacement of its component.
INPUT_IS_RATE = (True, False, True, True)


def _as_function(name: str, value) -> IndicialFunction:
    if isinstance(value, IndicialFunction):
        return value
    try:
        return IndicialFunction(tuple(value))
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"{name} must be an IndicialFunction or a sequence of (a_i, b_i) pairs: {err}"
        ) from None


@dataclass(frozen=True)
class LoadTerm:
    """One entry of the load matrix: ``slope * (Phi * du_input)`` into ``force``."""

    force: str
    input: str
    slope: float
    function: IndicialFunction

    def __post_init__(self):
        _checks.choice("force", self.force, FORCES)
        _checks.choice("input", self.input, INPUTS)
        object.__setattr__(self, "slope", _checks.finite("slope", self.slope))
        object.__setattr__(self, "function", _as_function("function", self.function))

    @property
    def label(self) -> str:
        """Short label such as ``"Ly"`` (lift from heave velocity), as in ``Phi_Ly``."""
        return _FORCE_SYMBOL[self.force] + _INPUT_SYMBOL[self.input]


def _matrix(name: str, value) -> np.ndarray:
    if value is None:
        return np.zeros((3, 4))
    arr = _checks.finite_array(name, value)
    if arr.shape == (2, 3):  # the 2-DoF model: no drag, no lateral input
        arr = np.pad(arr, ((0, 1), (0, 1)))
    if arr.shape != (3, 4):
        raise ValueError(
            f"{name} must have shape (3, 4) (forces {', '.join(FORCES)} x inputs "
            f"{', '.join(INPUTS)}) or (2, 3) (lift, moment x the first three inputs), "
            f"got {arr.shape}"
        )
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class LoadModel:
    """General linear self-excited load model (see the module docstring).

    Parameters
    ----------
    terms : sequence of LoadTerm
        The circulatory (memory) entries; several may share a force and input.
    direct : array_like, shape (3, 4) or (2, 3), optional
        Memoryless coefficients ``D`` on the inputs (rows lift, moment, drag; columns
        heave_velocity, torsion, torsion_velocity, lateral_velocity). A ``(2, 3)``
        array is the 2-DoF part (no drag, no lateral input).
    rate : array_like, shape (3, 4) or (2, 3), optional
        Coefficients ``E`` on the inputs' derivatives in ``s`` (non-circulatory
        added mass, damping): ``dw/ds = b y''/U^2``, ``dalpha/ds = theta``,
        ``dtheta/ds = b^2 alpha''/U^2``, ``dv/ds = b p''/U^2``.
    name : str, optional
        A label for printing.
    elastic_axis : float, optional
        The elastic-axis position ``a`` (half-chords aft of mid-chord) that the moment
        is taken about, when the model depends on it (thin-airfoil theory). The
        state-space build and the p-k analysis then require ``section.a`` to match.
        ``None`` (default): the moment is about the section's elastic axis, whatever
        it is (models identified on the deck as tested).
    """

    terms: tuple[LoadTerm, ...] = ()
    direct: np.ndarray = None
    rate: np.ndarray = None
    name: str = ""
    elastic_axis: float | None = None

    def __post_init__(self):
        terms = tuple(self.terms)
        for i, t in enumerate(terms):
            if not isinstance(t, LoadTerm):
                raise ValueError(f"terms[{i}] must be a LoadTerm, got {t!r}")
        object.__setattr__(self, "terms", terms)
        object.__setattr__(self, "direct", _matrix("direct", self.direct))
        object.__setattr__(self, "rate", _matrix("rate", self.rate))
        if self.elastic_axis is not None:
            object.__setattr__(
                self, "elastic_axis", _checks.in_range("elastic_axis", self.elastic_axis, -1.0, 1.0)
            )

    def check_section(self, section) -> None:
        """Raise ``ValueError`` if the model's ``elastic_axis`` is not ``section.a``."""
        if self.elastic_axis is not None and not np.isclose(
            self.elastic_axis, section.a, rtol=0.0, atol=1e-12
        ):
            raise ValueError(
                f"the load model {self.name!r} takes its moment about the elastic axis "
                f"a = {self.elastic_axis!r}, but the section has a = {section.a!r}; build "
                f"the model with the section's a (e.g. thin_airfoil(a=section.a))"
            )

    def as_load_model(self) -> "LoadModel":
        """This model (the common interface of all load models)."""
        return self

    @property
    def n_states(self) -> int:
        """Number of aerodynamic states: one per exponential group of every term."""
        return sum(t.function.n_groups for t in self.terms)

    @property
    def inputs_used(self) -> tuple[str, ...]:
        """The inputs that any term, direct or rate coefficient depends on."""
        used = {t.input for t in self.terms if t.slope != 0.0}
        for j, name in enumerate(INPUTS):
            if self.direct[:, j].any() or self.rate[:, j].any():
                used.add(name)
        return tuple(n for n in INPUTS if n in used)

    @property
    def is_three_component(self) -> bool:
        """Whether the model has a drag force or a lateral-velocity input."""
        drag, lateral = FORCES.index("drag"), INPUTS.index("lateral_velocity")
        if any(t.slope != 0 and (t.force == "drag" or t.input == "lateral_velocity")
               for t in self.terms):
            return True
        return bool(self.direct[drag].any() or self.direct[:, lateral].any()
                    or self.rate[drag].any() or self.rate[:, lateral].any())

    def harmonic(self, k) -> np.ndarray:
        """Complex gains from the inputs to the normalised forces at reduced frequency ``k``.

        Returns ``G`` of shape ``(3, 4) + shape(k)`` (:data:`FORCES` x :data:`INPUTS`):
        for ``u_j = exp(i k s)`` the steady state force is
        ``F_h / (q B^{n_h}) = G[h, j] exp(i k s)``; ``k = omega b / U``.
        """
        k = np.asarray(k, dtype=float)
        G = np.zeros((3, 4) + k.shape, dtype=complex)
        for t in self.terms:
            h, j = FORCES.index(t.force), INPUTS.index(t.input)
            G[h, j] += t.slope * t.function.transfer(k)
        shape = (3, 4) + (1,) * k.ndim
        G += self.direct.reshape(shape) + self.rate.reshape(shape) * (1j * k)
        return G

    def motion_matrix(self, K) -> np.ndarray:
        """Complex force coefficients on harmonic lateral, heave and torsion motion.

        For ``(p, y, alpha) = (P, Y, A) exp(i omega t)`` returns ``X`` of shape
        ``(3, 3) + shape(K)``, rows drag, lift, moment (drag downwind, lift up, moment
        nose-up, each over ``q B^{n_h}``), columns ``P/B``, ``Y/B``, ``A``;
        ``K = omega B / U``.
        """
        K = np.asarray(K, dtype=float)
        G = self.harmonic(K / 2)[[2, 0, 1]]  # rows drag, lift, moment
        X = np.empty((3, 3) + K.shape, dtype=complex)
        X[:, 0] = G[:, 3] * (1j * K)  # v = p'/U = i K (P/B)
        X[:, 1] = G[:, 0] * (1j * K)  # w = y'/U = i K (Y/B)
        X[:, 2] = G[:, 1] + G[:, 2] * (0.5j * K)  # theta = b alpha'/U = i (K/2) A
        return X

    def motion_coefficients(self, K) -> np.ndarray:
        """Complex force coefficients on harmonic heave and torsion.

        For ``y = Y exp(i omega t)``, ``alpha = A exp(i omega t)`` returns ``X`` of shape
        ``(2, 2) + shape(K)`` with ``F_L/(q B) = X[0,0] Y/B + X[0,1] A`` and
        ``M/(q B^2) = X[1,0] Y/B + X[1,1] A`` (lift up, moment nose-up), where
        ``K = omega B / U``.
        """
        return self.motion_matrix(K)[1:, 1:]

    def derivatives(self, U_red) -> FlutterDerivatives:
        """Flutter derivatives of this model (Scanlan & Tomko's convention).

        For the paper's model these are exactly its Eq. 12-13 (with ``H_i*``
        negated: the paper's lift is positive upwards).

        Parameters
        ----------
        U_red : array_like
            Increasing grid of reduced velocities ``U / (f B)`` [-].
        """
        grid = _checks.increasing("U_red", U_red)
        if grid[0] <= 0:
            raise ValueError(f"U_red must be > 0, got U_red[0] = {_checks.show(grid[0])}")
        return FlutterDerivatives.from_array(
            grid,
            self.derivative_values_all(grid) if self.is_three_component
            else self.derivative_values(grid),
            interpolation="cubic",
            source=f"indicial load model {self.name}".strip(),
        )

    def derivative_values(self, U_red) -> np.ndarray:
        """The flutter derivatives at any ``U_red > 0``, exactly (no grid, no interpolation).

        Returns an array of shape ``(8,) + shape(U_red)`` ordered H1-H4, A1-A4 in
        Scanlan & Tomko's convention; :meth:`derivatives` puts them on a grid.

        Raises
        ------
        ValueError
            If a ``U_red`` is not a finite number > 0.
        """
        return self.derivative_values_all(U_red)[:8]

    def derivative_values_all(self, U_red) -> np.ndarray:
        """All 18 flutter derivatives at any ``U_red > 0``, shape ``(18,) + shape(U_red)``.

        Ordered as :data:`indicial.aero.derivatives.ALL_NAMES` (H1-H4, A1-A4, H5, H6, A5, A6,
        P1-P6), Scanlan & Tomko's convention; the lateral ones are zero for a model
        without drag and lateral input.
        """
        U_red = _checks.positive_array("U_red", U_red)
        K = 2 * np.pi / U_red
        X = self.motion_matrix(K) / K**2
        # Scanlan's lift is down: -X[lift, y] = H4 + i H1, -X[lift, alpha] = H3 + i H2,
        # -X[lift, p] = H6 + i H5; drag and moment carry no sign change.
        D, L, M = X[0], -X[1], X[2]
        return np.stack(
            [
                L[1].imag, L[2].imag, L[2].real, L[1].real,
                M[1].imag, M[2].imag, M[2].real, M[1].real,
                L[0].imag, L[0].real, M[0].imag, M[0].real,
                D[0].imag, D[2].imag, D[2].real, D[0].real, D[1].imag, D[1].real,
            ]
        )


@dataclass(frozen=True)
class IndicialModel:
    """The paper's Scanlan-like indicial load model (Eq. 7-10).

    .. math::

        F_L = q B C_L' [\\Phi_{Ly} * dw + \\Phi_{L\\alpha} * d\\alpha], \\quad
        M = q B^2 C_M' [\\Phi_{My} * dw + \\Phi_{M\\alpha} * d\\alpha],

    with ``w = y'/U`` and ``alpha`` the inputs, lift positive upwards.

    Parameters
    ----------
    CL_slope, CM_slope : float
        ``dC_L/dalpha`` and ``dC_M/dalpha`` [1/rad].
    lift_heave, lift_torsion, moment_heave, moment_torsion : IndicialFunction
        ``Phi_Ly``, ``Phi_La``, ``Phi_My``, ``Phi_Ma``; a sequence of ``(a_i, b_i)``
        pairs is accepted too (with ``a0 = 1``).
    name : str, optional
        A label for printing.

    Examples
    --------
    The streamlined deck of the paper's Tables 2-3:

    >>> from indicial import IndicialModel
    >>> model = IndicialModel(6.48, 1.04, [(0.9711, 2.146)], [(1.0218, 0.6636)],
    ...                       [(0.2022, 19.6084)], [(0.9541, 2.0731)])
    >>> model.as_load_model().n_states
    4
    """

    CL_slope: float
    CM_slope: float
    lift_heave: IndicialFunction
    lift_torsion: IndicialFunction
    moment_heave: IndicialFunction
    moment_torsion: IndicialFunction
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "CL_slope", _checks.finite("CL_slope", self.CL_slope))
        object.__setattr__(self, "CM_slope", _checks.finite("CM_slope", self.CM_slope))
        for attr in ("lift_heave", "lift_torsion", "moment_heave", "moment_torsion"):
            object.__setattr__(self, attr, _as_function(attr, getattr(self, attr)))

    def as_load_model(self) -> LoadModel:
        """The equivalent general :class:`LoadModel` (four terms, two inputs)."""
        return LoadModel(
            terms=(
                LoadTerm("lift", "heave_velocity", self.CL_slope, self.lift_heave),
                LoadTerm("lift", "torsion", self.CL_slope, self.lift_torsion),
                LoadTerm("moment", "heave_velocity", self.CM_slope, self.moment_heave),
                LoadTerm("moment", "torsion", self.CM_slope, self.moment_torsion),
            ),
            name=self.name,
        )

    def derivatives(self, U_red) -> FlutterDerivatives:
        """Flutter derivatives of paper Eq. 12-13, in Scanlan & Tomko's convention."""
        return self.as_load_model().derivatives(U_red)


def as_load_model(model) -> LoadModel:
    """Coerce anything with an ``as_load_model()`` method to a :class:`LoadModel`."""
    convert = getattr(model, "as_load_model", None)
    if convert is None:
        raise ValueError(
            f"model must be an IndicialModel or a LoadModel (or have as_load_model()), "
            f"got {type(model).__name__}"
        )
    return convert()


def require_load_model(name: str, model, function: str):
    """Refuse flutter derivatives where an indicial load model is needed, saying what to use.

    A :class:`~indicial.FlutterDerivatives` describes the loads in the frequency
    domain only; ``flutter_onset``, ``simulate`` and ``time_domain_onset`` need the
    time-domain model (anything with ``as_load_model()``).

    Examples
    --------
    >>> import numpy as np
    >>> from indicial import flat_plate_derivatives
    >>> from indicial.aero.loads import require_load_model
    >>> require_load_model("model", flat_plate_derivatives(np.linspace(1, 10, 5)), "flutter_onset")
    Traceback (most recent call last):
    ...
    ValueError: flutter_onset needs an indicial load model for model (IndicialModel, LoadModel, thin_airfoil(), ...), got FlutterDerivatives: use eigen_flutter(section, derivatives, rho) for the p-k onset from flutter derivatives, or fit_indicial(derivatives, groups) to fit a model to them
    """
    if isinstance(model, FlutterDerivatives):
        raise ValueError(
            f"{function} needs an indicial load model for {name} (IndicialModel, LoadModel, "
            f"thin_airfoil(), ...), got FlutterDerivatives: use eigen_flutter(section, "
            f"derivatives, rho) for the p-k onset from flutter derivatives, or "
            f"fit_indicial(derivatives, groups) to fit a model to them"
        )
    if not hasattr(model, "as_load_model"):
        raise ValueError(f"{function} needs an indicial load model for {name} (IndicialModel, "
                         f"LoadModel, thin_airfoil(), ...), got {type(model).__name__}")
    return model


#: The nine functions of the three-component Scanlan-like model: (attribute, force, input).
THREE_COMPONENT_FUNCTIONS = (
    ("drag_lateral", "drag", "lateral_velocity"),
    ("drag_heave", "drag", "heave_velocity"),
    ("drag_torsion", "drag", "torsion"),
    ("lift_lateral", "lift", "lateral_velocity"),
    ("lift_heave", "lift", "heave_velocity"),
    ("lift_torsion", "lift", "torsion"),
    ("moment_lateral", "moment", "lateral_velocity"),
    ("moment_heave", "moment", "heave_velocity"),
    ("moment_torsion", "moment", "torsion"),
)


@dataclass(frozen=True)
class IndicialModel3:
    """The paper's Scanlan-like model extended to drag and lateral motion (nine functions).

    .. math::

        F_h = q B^{n_h} C_h' \\big[\\Phi_{hp} * dv + \\Phi_{hy} * dw
              + \\Phi_{h\\alpha} * d\\alpha\\big],
        \\qquad h = D, L, M,

    with ``v = p'/U`` (lateral, downwind), ``w = y'/U`` (heave, down) and ``alpha``;
    drag downwind and lift up normalised by ``q B``, the moment by ``q B^2``. Each
    function is an :class:`~indicial.IndicialFunction` (or a sequence of ``(a_i, b_i)``
    pairs with ``a0 = 1``); a function left ``None`` is no term. With only the lift and
    moment functions on ``w`` and ``alpha`` it is :class:`IndicialModel`.

    Parameters
    ----------
    CD_slope, CL_slope, CM_slope : float
        The force slopes ``C_h'`` that scale each force's functions [1/rad].
    drag_lateral, drag_heave, drag_torsion, lift_lateral, lift_heave, lift_torsion,
    moment_lateral, moment_heave, moment_torsion : IndicialFunction, optional
        ``Phi_hk`` for force ``h`` and input ``k``.
    direct : array_like, shape (3, 4), optional
        Memoryless terms, as :class:`LoadModel`'s (quasi-steady lateral terms are often
        constants).
    name : str, optional

    Examples
    --------
    >>> from indicial.aero.loads import IndicialModel3
    >>> m = IndicialModel3(0.3, 6.0, 1.2, lift_heave=[(0.5, 0.3)], lift_torsion=[(0.5, 0.3)],
    ...                    moment_heave=[(0.4, 0.5)], moment_torsion=[(0.4, 0.5)],
    ...                    drag_lateral=[])
    >>> m.as_load_model().n_states, m.as_load_model().is_three_component
    (4, True)
    """

    CD_slope: float
    CL_slope: float
    CM_slope: float
    drag_lateral: IndicialFunction | None = None
    drag_heave: IndicialFunction | None = None
    drag_torsion: IndicialFunction | None = None
    lift_lateral: IndicialFunction | None = None
    lift_heave: IndicialFunction | None = None
    lift_torsion: IndicialFunction | None = None
    moment_lateral: IndicialFunction | None = None
    moment_heave: IndicialFunction | None = None
    moment_torsion: IndicialFunction | None = None
    direct: np.ndarray = None
    name: str = ""

    def __post_init__(self):
        for attr in ("CD_slope", "CL_slope", "CM_slope"):
            object.__setattr__(self, attr, _checks.finite(attr, getattr(self, attr)))
        for attr, _, _ in THREE_COMPONENT_FUNCTIONS:
            value = getattr(self, attr)
            if value is not None:
                object.__setattr__(self, attr, _as_function(attr, value))
        object.__setattr__(self, "direct", _matrix("direct", self.direct))

    def as_load_model(self) -> LoadModel:
        """The equivalent general :class:`LoadModel` (one term per given function)."""
        slope = {"drag": self.CD_slope, "lift": self.CL_slope, "moment": self.CM_slope}
        terms = tuple(LoadTerm(force, inp, slope[force], getattr(self, attr))
                      for attr, force, inp in THREE_COMPONENT_FUNCTIONS
                      if getattr(self, attr) is not None)
        return LoadModel(terms, direct=self.direct, name=self.name)

    def derivatives(self, U_red) -> FlutterDerivatives:
        """All 18 flutter derivatives (Scanlan & Tomko's convention) on a grid."""
        return self.as_load_model().derivatives(U_red)
