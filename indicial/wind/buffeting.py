"""Buffeting: turbulence forces on the deck and the response, three ways, one model.

Forces (quasi-steady, linearised; Davenport 1962, Scanlan 1978)
---------------------------------------------------------------
With the gusts ``u`` (along-wind, downwind) and ``w`` (vertical, **upwards**: it raises
the angle of attack by ``w / V``), the forces per unit length in the library's sense
(drag downwind, lift up, moment nose-up) are

.. math::

    \\begin{bmatrix} F_D \\\\ F_L \\\\ M \\end{bmatrix} = \\tfrac12 \\rho V B
    \\begin{bmatrix} 2 (D/B) C_D & (D/B) C_D' - C_L \\\\
                     2 C_L & C_L' + (D/B) C_D \\\\
                     2 B C_M & B C_M' \\end{bmatrix}
    \\chi \\begin{bmatrix} u \\\\ w \\end{bmatrix},

``C_D`` on the depth ``D``, ``C_L`` on ``B``, ``C_M`` on ``B^2`` (nose-up), slopes per
radian: the IABSE TG3.1 benchmark's load matrix (``conventions.json``) with its moment
row negated, since its moment is ``rx`` (nose-down for wind along ``+y``) and the
library's is nose-up. The admittance ``chi`` multiplies the force **amplitude** (it
enters the PSD squared):

* ``"none"``: ``chi = 1`` (quasi-steady);
* ``"davenport"``: ``chi(x) = 2 (7x - 1 + e^{-7x}) / (7x)^2``, ``x = f B / V`` (the
  benchmark's choice, the same for every entry);
* ``"sears"``: Sears' function ``S(k) = [J0(k) - i J1(k)] C(k) + i J1(k)``,
  ``k = 2 pi f b / V`` (thin airfoil, gust referred to mid-chord);
* an :class:`~indicial.IndicialFunction` ``Psi`` (e.g. :func:`~indicial.kuessner`):
  the forces are ``Psi * d(gust)`` in ``s = V t / b``, i.e. lag states
  ``dz/dt = (V/b)(gust/V - b_i z)`` like the self-excited forces; ``chi(k) =
  Psi.transfer(k)``.

Generalised forces: ``Q = integral Phi(x)^T diag(1, -1, 1) F(x) dx`` on the span, by
Gauss points on each element between deck nodes with linearly interpolated mode shapes
(``gauss`` per element): lumping the turbulence at the nodes assumes full coherence
over an element, wrong where the gust coherence length is shorter (IABSE 2a). The
inputs of the state-space model are ``force_signs * Q`` (:func:`indicial.state_space`).

Response
--------
* :meth:`Buffeting.spectral`: ``S_qq = H S_ff H^*`` with ``H(f)`` the frequency response
  of the aeroelastic state-space model (structure and self-excited lag states) and
  ``S_ff`` the modal load spectra (the double span integral with the coherence), then
  physical responses at chosen nodes; RMS by the trapezoidal rule on a grid that
  resolves every resonance (points clustered by ``tan`` around each pole).
* :meth:`Buffeting.covariance`: one LTI system (structure, self-excited lag states,
  admittance lag states, turbulence filters driven by white noise); the stationary
  covariance from one Lyapunov equation. The spanwise coherence enters by a rational
  model of the modal load matrix per unit gust spectrum,
  ``K(n) = E R(n) E^T ~ K_inf + sum_j K_j / (1 + (n / n_j)^2)`` in the reduced frequency
  ``n = f L / V``: fixed real poles a constant ratio apart, symmetric matrices ``K_j``
  from one linear least-squares fit (:meth:`Buffeting.coherence_model`). Each term is
  the gust filter followed by a first-order low-pass, times a constant matrix; the
  covariance is linear in the load spectrum, so the terms add up in the Lyapunov
  equation's source. ``coherence_error`` reports the model's largest relative
  Frobenius error over the band (0 for a section, where ``K`` is constant; about
  5e-4 on IABSE 2a with poles a factor 2 apart), ``filter_error`` the filters' own.
  On IABSE 2a the covariance RMS is within 0.3 % of the converged spectral RMS at 15,
  45 and 60 m/s (``benchmarks/bench_buffeting.py``, ``tests/test_buffeting.py``).
* :meth:`Buffeting.time`: gusts at the Gauss points simulated by the spectral
  representation (:func:`indicial.wind.turbulence.simulate_wind`), the admittance applied to
  their Fourier amplitudes (exact on the periodic record), projected on the modes and
  fed through :func:`indicial.simulate`; RMS and Welch PSD of the record, with the
  standard error of the RMS from the spectral PSD.

Spectra are one-sided per Hz throughout; RMS in m (lateral, vertical) and rad (torsion).

References
----------
A.G. Davenport, "Buffeting of a suspension bridge by storm winds", J. Struct. Div. ASCE
88 (1962) 233-268. R.H. Scanlan, "The action of flexible bridges under wind, II:
buffeting theory", J. Sound Vib. 60 (1978) 201-211, doi:10.1016/S0022-460X(78)80029-7.
W.R. Sears, "Some aspects of non-stationary airfoil theory and its practical
application", J. Aeronaut. Sci. 8 (1941) 104-108.
L. Caracoglia, N.P. Jones, "Time domain vs. frequency domain characterization of
aeroelastic forces for bridge deck sections", J. Wind Eng. Ind. Aerodyn. 91 (2003)
371-402, doi:10.1016/S0167-6105(02)00399-6.
B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by vector
fitting", IEEE Trans. Power Delivery 14 (1999) 1052-1061 (its residue step, with the
poles fixed, is the coherence model's fit).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .._support import checks as _checks
from ..aero.functions import IndicialFunction, theodorsen
from ..structure.modal import _FORCE_ON_DOF, ModalStructure, as_structure
from .turbulence import (
    COMPONENTS,
    Turbulence,
    coherent_products,
    fit_filter,
    reduced_spectrum,
    scaled_matrices,
    simulate_wind,
    synthesize,
)

ADMITTANCES = ("none", "davenport", "sears")
AERODYNAMICS = ("model", "derivatives")
#: Shaping-filter fits shared by every model with the same target (:meth:`Buffeting._fit`),
#: oldest dropped first beyond 64.
_FITS: dict = {}
METHODS = ("spectral", "covariance", "time")
RESPONSES = ("lateral", "vertical", "torsion")


# --------------------------------------------------------------------------- forces


@dataclass(frozen=True)
class StaticCoefficients:
    """Static force coefficients of the deck at its mean angle of attack.

    Parameters
    ----------
    Cd, dCd : float
        Drag coefficient on the depth ``D`` and its slope [1/rad].
    Cl, dCl : float
        Lift coefficient (up) on the width ``B`` and its slope [1/rad].
    Cm, dCm : float
        Moment coefficient (nose-up) on ``B^2`` and its slope [1/rad].
    D : float, optional
        Reference depth of the drag [m]; default the width ``B`` of the structure.

    Examples
    --------
    The Storebaelt deck of IABSE TG3.1 step 1.1c:

    >>> from indicial.wind.buffeting import StaticCoefficients
    >>> c = StaticCoefficients(Cd=0.59675, dCd=2.0925, Cl=0.067, dCl=4.37, Cm=0.028, dCm=1.17, D=4.0)
    >>> c.matrix(31.0).shape
    (3, 2)
    """

    Cd: float = 0.0
    dCd: float = 0.0
    Cl: float = 0.0
    dCl: float = 0.0
    Cm: float = 0.0
    dCm: float = 0.0
    D: float | None = None

    def __post_init__(self):
        for nm in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm"):
            object.__setattr__(self, nm, _checks.finite(nm, getattr(self, nm)))
        if self.D is not None:
            object.__setattr__(self, "D", _checks.positive("D", self.D))

    @classmethod
    def from_mapping(cls, values) -> "StaticCoefficients":
        """From a mapping with keys ``Cd, dCd, Cl, dCl, Cm, dCm`` (and optionally ``D``).

        Raises
        ------
        ValueError
            If a coefficient is missing (buffeting forces need all six).
        """
        missing = [k for k in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm") if k not in values]
        if missing:
            raise ValueError(
                f"static coefficients missing for the buffeting forces: {', '.join(missing)} "
                f"(give Cd, dCd, Cl, dCl, Cm, dCm; 0 where a force has none)")
        return cls(**{k: values[k] for k in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm")},
                   D=values.get("D"))

    def matrix(self, B: float) -> np.ndarray:
        """The load matrix over ``rho V B / 2`` (rows drag, lift, moment; columns u, w)."""
        B = _checks.positive("B", B)
        r = (B if self.D is None else self.D) / B
        return np.array([
            [2 * r * self.Cd, r * self.dCd - self.Cl],
            [2 * self.Cl, self.dCl + r * self.Cd],
            [2 * B * self.Cm, B * self.dCm],
        ])


def davenport_admittance(x) -> np.ndarray:
    """Davenport's admittance ``chi(x) = 2 (7x - 1 + exp(-7x)) / (7x)^2``, ``x = f B / V``.

    It multiplies the force amplitude (the benchmark's use); ``chi(0) = 1``.

    Examples
    --------
    >>> from indicial.wind.buffeting import davenport_admittance
    >>> float(davenport_admittance(0.0)), round(float(davenport_admittance(1.0)), 4)
    (1.0, 0.2449)
    """
    x = _checks.non_negative_array("x", x)
    y = 7.0 * x
    out = np.ones(y.shape)
    small = y < 1e-4
    ys = y[~small]
    out[~small] = 2.0 * (ys - 1.0 + np.exp(-ys)) / ys**2
    out[small] = 1.0 - y[small] / 3.0  # series 1 - y/3 + y^2/12
    return out


def sears(k) -> np.ndarray:
    """Sears' function ``[J0(k) - i J1(k)] C(k) + i J1(k)`` at ``k = omega b / V``.

    The lift on a thin airfoil in a sinusoidal vertical gust, referred to mid-chord,
    over its quasi-steady value. ``|S|^2 ~ 1 / (1 + 2 pi k)`` (Liepmann).

    Examples
    --------
    >>> from indicial.wind.buffeting import sears
    >>> round(abs(complex(sears(0.5))), 4)
    0.5265
    """
    from scipy.special import j0, j1

    k = _checks.non_negative_array("k", k)
    return (j0(k) - 1j * j1(k)) * theodorsen(k) + 1j * j1(k)


def _admittance_kind(admittance):
    if isinstance(admittance, IndicialFunction):
        if not np.isclose(admittance.a0, 1.0):
            raise ValueError(
                f"admittance: an indicial admittance must tend to the quasi-steady force "
                f"(a0 = 1), got a0 = {admittance.a0!r}")
        return "indicial"
    if isinstance(admittance, str):
        return _checks.choice("admittance", admittance, ADMITTANCES)
    raise ValueError(
        f"admittance must be one of {', '.join(ADMITTANCES)} or an IndicialFunction (e.g. "
        f"kuessner()), got {admittance!r}")


# --------------------------------------------------------------------------- span


def span_points(structure: ModalStructure, gauss: int, subdivide: int = 1):
    """Integration points along the span: ``(x, weights, shapes (n, 3, N))``.

    ``gauss = 0``: the structure's own nodes and weights (lumped); otherwise ``gauss``
    Gauss-Legendre points in each of ``subdivide`` equal parts of every element, with
    linearly interpolated shapes. The coherence has a kink at zero separation, so the
    double integral converges with the part length (about second order), not with
    ``gauss``: parts short against the coherence length ``V / (C f)`` are what matter.
    """
    st = structure
    if gauss == 0 or st.n_nodes == 1:
        return st.x.copy(), st.weights.copy(), st.shapes.copy()
    g, gw = np.polynomial.legendre.leggauss(gauss)
    x0, x1 = st.x[:-1], st.x[1:]
    h = x1 - x0
    t = ((np.arange(subdivide)[:, None] + 0.5 * (g[None, :] + 1.0)) / subdivide).ravel()
    gw = np.tile(gw, subdivide) / subdivide
    xs = (x0[:, None] + h[:, None] * t[None, :]).ravel()
    ws = (0.5 * h[:, None] * gw[None, :]).ravel()
    S0, S1 = st.shapes[:-1], st.shapes[1:]
    shapes = (S0[:, None] * (1 - t)[None, :, None, None] + S1[:, None] * t[None, :, None, None])
    return xs, ws, shapes.reshape(-1, 3, st.n_coordinates)


def node_shapes(structure: ModalStructure, nodes):
    """Shapes (3 x N per node) and labels of the response points.

    A one-strip structure (a section) has one response point, labelled without ``@``;
    a bridge takes positions along the span ``nodes`` [m] (numbers or strings, written
    as given) and interpolates its shapes linearly; default midspan and quarter span.
    """
    st = structure
    if st.n_nodes == 1:
        if nodes is not None:
            raise ValueError("nodes: a section has one strip; give nodes only for a bridge")
        return [("", st.shapes[0])]
    if nodes is None:
        lo, hi = st.x[0], st.x[-1]
        mid = 0.5 * (lo + hi)
        nodes = [mid, 0.5 * (lo + mid)]
    if isinstance(nodes, (str, bytes)) or not len(nodes):
        raise ValueError(f"nodes must be one or more positions along the span [m], x in "
                         f"[{st.x[0]:g}, {st.x[-1]:g}] m, got {nodes!r}")
    out = []
    for item in nodes:
        try:  # a string as written (the command line's); True is not x = 1
            xv = _checks.finite("nodes", float(item) if isinstance(item, str) else item)
        except ValueError:
            raise ValueError(f"nodes must be positions along the span [m], got {item!r}") from None
        label = item if isinstance(item, str) else f"{xv:g}"
        if not st.x[0] - 1e-9 <= xv <= st.x[-1] + 1e-9:
            raise ValueError(
                f"nodes: {item!r} is outside the deck, x in [{st.x[0]:g}, {st.x[-1]:g}] m")
        shp = np.stack([[np.interp(xv, st.x, st.shapes[:, c, j]) for j in
                         range(st.n_coordinates)] for c in range(3)])
        if not shp.any():
            raise ValueError(
                f"nodes: {item!r} is where no mode moves the deck (every mode shape is 0 "
                f"there, e.g. a support), so it has no response; give positions where "
                f"the modes move, between the supports of x in [{st.x[0]:g}, {st.x[-1]:g}] m")
        out.append((f"@{label}", shp))
    return out


#: Smallest spectral grid, ``(n_base, n_peak)``: on the IABSE cases 1.1a, 1.1c and 2a
#: (15-60 m/s) it gives the RMS within 0.7 % of a converged grid (1600, 801); (50, 21)
#: is 3-7 % off and (1, 1) 2-6 times the answer.
GRID_MINIMUM = (100, 51)


def _grid_sizes(n_base, n_peak) -> tuple[int, int]:
    """``n_base`` and ``n_peak`` checked against :data:`GRID_MINIMUM`."""
    out = []
    for name, value, least in zip(("n_base", "n_peak"), (n_base, n_peak), GRID_MINIMUM):
        n = _checks.integer(name, value)
        if n < least:
            raise ValueError(
                f"{name} must be an integer >= {least}, got {value!r}: fewer frequencies "
                f"leave the resonant peaks unresolved (the RMS is within 1 % of a converged "
                f"grid from n_base = {GRID_MINIMUM[0]}, n_peak = {GRID_MINIMUM[1]} on)")
        out.append(n)
    return out[0], out[1]


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class BuffetingResult:
    """RMS (and PSD) of the buffeting response at one wind speed by one method.

    Attributes
    ----------
    method : str
        ``"spectral"``, ``"covariance"`` or ``"time"``.
    U : float
        Mean wind speed [m/s].
    rms : dict
        Response name -> RMS [m or rad]: ``lateral``, ``vertical``, ``torsion`` on a
        section, ``vertical@X`` etc. on a bridge (``lateral`` only where there is
        lateral motion); the modal coordinates as ``q:<name>``.
    f, psd : ndarray, dict or None
        Frequencies [Hz] and response name -> one-sided PSD [m^2/Hz or rad^2/Hz]
        (spectral and time methods).
    info : dict
        Method details: ``filter_error``, ``coherence_error``, ``n_states`` (covariance);
        ``rms_standard_error`` (relative, time); the grid size (spectral).
    """

    method: str
    U: float
    rms: dict
    f: np.ndarray | None = None
    psd: dict | None = None
    info: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- the model


@dataclass(frozen=True, eq=False)
class Buffeting:
    """A structure with self-excited and buffeting forces in turbulent wind.

    Parameters
    ----------
    structure : Section, Section3 or ModalStructure
    model : IndicialModel or LoadModel or None
        The self-excited load model (``None``: no self-excited forces).
    rho : float
        Air density [kg/m^3].
    coefficients : StaticCoefficients or mapping
        Static coefficients and slopes (all six are needed).
    turbulence : Turbulence
    admittance : {"none", "davenport", "sears"} or IndicialFunction
        Aerodynamic admittance (module docstring), the same for every entry.
    gauss : int
        Gauss points per element (or part of one) of the span integral (0: lumped at
        the nodes).
    subdivide : int
        Equal parts of each element, each with ``gauss`` points (:func:`span_points`).
    nodes : sequence of float, optional
        Default response positions along a bridge [m] (:func:`node_shapes`); without
        them, midspan and quarter of the deck.
    derivatives : FlutterDerivatives or ExactDerivatives, optional
        The flutter derivatives behind the load model, for
        ``spectral(..., aerodynamics="derivatives")``.

    Examples
    --------
    IABSE TG3.1 step 1.1a (flat plate, 2-DoF), quasi-steady, no self-excited forces:

    >>> from indicial import Section
    >>> from indicial.wind.buffeting import Buffeting, StaticCoefficients
    >>> from indicial.wind.turbulence import Turbulence
    >>> sec = Section(22740, 2.47e6, 0.1, 0.278, 0.003, 0.003, 31.0)
    >>> buf = Buffeting(sec, None, 1.22, StaticCoefficients(dCl=6.283, dCm=1.571),
    ...                 Turbulence(0.0, 0.05, 200.0, 20.0))
    >>> r = buf.covariance(20.0)
    >>> sorted(r.rms)
    ['q:alpha', 'q:y', 'torsion', 'vertical']
    """

    structure: object
    model: object
    rho: float
    coefficients: object
    turbulence: Turbulence
    admittance: object = "none"
    gauss: int = 2
    subdivide: int = 4
    nodes: tuple | None = None
    derivatives: object = None
    _cache: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self):
        from ..aero.loads import LoadModel, as_load_model

        st = as_structure(self.structure)
        object.__setattr__(self, "structure", st)
        object.__setattr__(self, "model", LoadModel(name="none") if self.model is None
                           else as_load_model(self.model))
        object.__setattr__(self, "rho", _checks.positive("rho", self.rho))
        coef = self.coefficients
        if coef is None:
            raise ValueError("coefficients: static coefficients are needed for buffeting forces")
        if not isinstance(coef, StaticCoefficients):
            try:
                coef = StaticCoefficients.from_mapping(coef)
            except TypeError:
                raise ValueError(
                    f"coefficients must be StaticCoefficients or a mapping, got {coef!r}"
                ) from None
        object.__setattr__(self, "coefficients", coef)
        if not isinstance(self.turbulence, Turbulence):
            raise ValueError(f"turbulence must be a Turbulence, got {self.turbulence!r}")
        _admittance_kind(self.admittance)
        object.__setattr__(self, "gauss", _checks.integer("gauss", self.gauss, minimum=0))
        object.__setattr__(self, "subdivide",
                           _checks.integer("subdivide", self.subdivide, minimum=1))
        if self.nodes is not None:
            if st.n_nodes == 1:
                raise ValueError("nodes: a section has one strip; give nodes only for a bridge")
            object.__setattr__(self, "nodes", tuple(self.nodes))
            node_shapes(st, self.nodes)  # positions on the deck, or a clear error
        xs, ws, shapes = span_points(st, self.gauss, self.subdivide)
        # load direction of each point and gust per unit (rho V B / 2): (2, N, n_points)
        P = ws[:, None, None] * np.einsum("j,kcj,c->kjc", st.force_signs, shapes,
                                          _FORCE_ON_DOF)  # (n, N, 3)
        A = coef.matrix(st.B)  # (3, 2)
        E = np.einsum("kjc,cg->gjk", P, A)
        object.__setattr__(self, "_points", xs)
        object.__setattr__(self, "_E", E)

    # ------------------------------------------------------------------ helpers

    @property
    def admittance_kind(self) -> str:
        return _admittance_kind(self.admittance)

    @property
    def is_coherent(self) -> bool:
        """Whether the gusts are fully coherent over the load points (one strip)."""
        return self._points.size == 1

    def _assembly(self):
        if "asm" not in self._cache:
            from ..analysis.statespace import assemble

            self._cache["asm"] = assemble(self.structure, self.model, self.rho)
        return self._cache["asm"]

    def chi(self, f, U: float) -> np.ndarray:
        """The admittance at frequencies ``f`` [Hz] and speed ``U`` (complex)."""
        f = np.asarray(f, dtype=float)
        kind = self.admittance_kind
        B = self.structure.B
        if kind == "none":
            return np.ones(f.shape, dtype=complex)
        if kind == "davenport":
            return davenport_admittance(f * B / U).astype(complex)
        k = 2 * np.pi * f * (B / 2) / U
        if kind == "sears":
            return sears(k)
        return self.admittance.transfer(k)

    def _state_matrix(self, U: float) -> np.ndarray:
        asm = self._assembly()
        A = asm.A(U)
        lam = np.linalg.eigvals(A)
        if np.max(lam.real) >= 0.0:
            raise ValueError(
                f"U = {U!r} m/s: the aeroelastic system is unstable (flutter or divergence, "
                f"largest growth rate {np.max(lam.real):.3g} 1/s): no stationary buffeting "
                f"response; choose U below the flutter onset")
        return A

    def modal_frequencies(self, U: float) -> np.ndarray:
        """In-wind natural frequencies [Hz] and decay rates [1/s] of the oscillating poles."""
        lam = np.linalg.eigvals(self._state_matrix(U))
        osc = lam[lam.imag > 1e-9]
        return np.abs(osc.imag) / (2 * np.pi), -osc.real

    def check_band(self, U: float, band) -> tuple[float, float]:
        """The frequency band [Hz]: default ``(f_1 / 1000, 5 f_max)``; it must cover the modes.

        Raises
        ------
        ValueError
            If ``band`` does not contain every in-wind natural frequency.
        """
        fr, _ = self.modal_frequencies(U)
        if fr.size == 0:
            fr = np.sqrt(np.diag(self.structure.stiffness) / np.diag(self.structure.mass)) / (2 * np.pi)
        if band is None:
            return float(fr.min() / 1000.0), float(5.0 * fr.max())
        try:
            lo, hi = (float(v) for v in band)
        except (TypeError, ValueError):
            raise ValueError(f"band must be two frequencies (f_lo, f_hi) [Hz], got {band!r}") from None
        if not 0 < lo < hi < np.inf:
            raise ValueError(f"band must satisfy 0 < f_lo < f_hi, got {band!r}")
        if fr.min() < lo or fr.max() > hi:
            raise ValueError(
                f"band = {band!r} Hz does not cover the modes: the in-wind natural "
                f"frequencies are {fr.min():.4g}-{fr.max():.4g} Hz at U = {U:g} m/s")
        return lo, hi

    def frequency_grid(self, U: float, band, n_base: int = 400, n_peak: int = 201) -> np.ndarray:
        """Frequencies [Hz]: 0, a log grid over ``band`` and ``tan``-clustered points at each pole.

        Raises
        ------
        ValueError
            If ``n_base < 100`` or ``n_peak < 51`` (:data:`GRID_MINIMUM`), or the band
            does not cover the modes.
        """
        n_base, n_peak = _grid_sizes(n_base, n_peak)
        lo, hi = self.check_band(U, band)
        fr, decay = self.modal_frequencies(U)
        parts = [np.zeros(1), np.geomspace(lo, hi, n_base)]
        theta = np.linspace(-0.5 * np.pi, 0.5 * np.pi, n_peak + 2)[1:-1] * 0.995
        for fk, dk in zip(fr, decay):
            width = dk / (2 * np.pi)  # half-power half-width [Hz]
            pts = fk + width * np.tan(theta)
            parts.append(pts[(pts > lo) & (pts < hi)])
        return np.unique(np.concatenate(parts))

    def frequency_response(self, f, U: float, aerodynamics: str = "model") -> np.ndarray:
        """``H(f)`` from the inputs (``force_signs * Q``) to ``q``: shape (n_f, N, N).

        ``aerodynamics="model"``: of the state-space model (the self-excited load
        model's lag states); ``"derivatives"``: from the flutter derivatives
        themselves at each frequency (:func:`derivative_frequency_response`).
        """
        _checks.choice("aerodynamics", aerodynamics, AERODYNAMICS)
        if aerodynamics == "derivatives":
            if self.derivatives is None:
                raise ValueError(
                    "aerodynamics='derivatives' needs the flutter derivatives: give "
                    "Buffeting(derivatives=...) (read_buffeting_case does for measured data)")
            self._state_matrix(U)  # below the model's flutter onset, or a clear error
            return derivative_frequency_response(self.structure, self.derivatives, self.rho,
                                                 f, U)
        return _frequency_response(self._state_matrix(U), self._assembly(), f)

    def load_psd(self, f, U: float) -> np.ndarray:
        """Cross-spectral matrix of the inputs ``force_signs * Q`` [N^2/Hz]: (n_f, N, N)."""
        U = _checks.positive("U", U)
        f = _checks.non_negative_array("f", f)
        scale = (0.5 * self.rho * U * self.structure.B) ** 2
        chi2 = np.abs(self.chi(f, U)) ** 2
        out = np.zeros((f.size, self.structure.n_coordinates, self.structure.n_coordinates))
        for c, comp in enumerate(COMPONENTS):
            S = self.turbulence.psd(comp, f, U) * chi2 * scale
            E = self._E[c]
            if not E.any() or not S.any():
                continue
            if self.is_coherent:
                out += S[:, None, None] * np.outer(E[:, 0], E[:, 0])[None]
                continue
            K = coherent_products(E, self._points, self.turbulence.decay(comp) * f / U)
            out += S[:, None, None] * K
        return out

    def _responses(self, nodes):
        st = self.structure
        named = []
        for label, shp in node_shapes(st, self.nodes if nodes is None else nodes):
            for c, comp in enumerate(RESPONSES):
                if c == 0 and not st.uses_lateral:
                    continue
                if not shp[c].any() and label:
                    continue
                named.append((comp + label, shp[c]))
        for j, nm in enumerate(st.coordinates):
            e = np.zeros(st.n_coordinates)
            e[j] = 1.0
            named.append((f"q:{nm}", e))
        return named

    # ------------------------------------------------------------------ methods

    def spectral(self, U: float, nodes=None, *, band=None, n_base: int = 400,
                 n_peak: int = 201, aerodynamics: str = "model") -> BuffetingResult:
        """RMS and PSD by the frequency-domain integral (module docstring).

        Parameters
        ----------
        U : float
            Mean wind speed [m/s].
        nodes : sequence, optional
            Response positions along a bridge [m] (default midspan and quarter span).
        band : (float, float), optional
            Integration band [Hz] (default ``(f_1 / 1000, 5 f_max)``, plus ``f = 0``);
            it must cover the in-wind natural frequencies.
        n_base, n_peak : int
            Log-spaced points over the band, and points clustered at each pole; at
            least 100 and 51 (:data:`GRID_MINIMUM`: fewer leave the resonant peaks
            unresolved, and the RMS is wrong by up to several times).
        aerodynamics : {"model", "derivatives"}
            The self-excited forces of the load model (the same as the covariance and
            time methods), or the flutter derivatives themselves at each frequency (the
            frequency-domain practice, e.g. the IABSE benchmark's): the difference is
            the load model's fit error in the response. The grid clusters its points
            at the model's poles either way.
        """
        U = _checks.positive("U", U)
        f = self.frequency_grid(U, band, n_base, n_peak)
        Sff = self.load_psd(f, U)
        return self._spectral_from(U, f, Sff, nodes, aerodynamics=aerodynamics)

    def _spectral_from(self, U, f, Sff, nodes, method="spectral", info=None,
                       aerodynamics="model"):
        H = self.frequency_response(f, U, aerodynamics)
        Sqq = np.einsum("fij,fjk,flk->fil", H, Sff, H.conj()).real
        psd, rms = {}, {}
        for name, row in self._responses(nodes):
            s = np.einsum("i,fij,j->f", row, Sqq, row)
            psd[name] = s
            rms[name] = float(math.sqrt(max(np.trapezoid(s, f), 0.0)))
        info = dict(info or {}, n_frequencies=int(f.size), band=(float(f[1]), float(f[-1])),
                    aerodynamics=aerodynamics)
        return BuffetingResult(method, U, rms, f=f, psd=psd, info=info)

    # covariance ---------------------------------------------------------------

    def _n_band(self, comp: str, U: float, band) -> tuple[float, float]:
        """The band in reduced frequency ``n = f L / V``, widened to half decades so that
        nearby wind speeds share the filters and the coherence model (both depend on
        ``n`` only)."""
        lo, hi = self.check_band(U, band)
        L = self.turbulence.length(comp)
        return (float(10 ** (np.floor(2 * np.log10(lo * L / U)) / 2)),
                float(10 ** (np.ceil(2 * np.log10(hi * L / U)) / 2)))

    def coherence_model(self, comp: str, n_band, coherence_tol: float = 0.005):
        """The rational coherence model of one gust component (cached).

        The modal load matrix per unit gust spectrum, ``K(n) = E R(n) E^T`` with the
        coherence ``R_kl(n) = exp(-C n |x_k - x_l| / L)`` at the load points, written as

        .. math:: K(n) \\approx K_\\infty + \\sum_j \\frac{K_j}{1 + (n / n_j)^2},

        fixed real poles ``n_j`` spaced by a constant ratio over ``n_band`` and the
        symmetric matrices ``K_j`` from one linear least-squares fit (relative Frobenius
        error, equal weight per log-frequency). The ratio is the widest of 3, 2, 1.5,
        1.25 whose largest relative error on a grid twice as fine as the fit's is within
        ``coherence_tol``. Each term is a scalar spectrum (the gust's times a first-order
        low-pass) times a constant matrix, so it is one more filter state in the
        covariance model. For one strip ``K`` is constant: ``K_inf = e e^T``, no poles.

        Returns
        -------
        CoherenceModel or None
            ``None`` when the component has no turbulence or no load.

        Raises
        ------
        ValueError
            If no ratio reaches ``coherence_tol`` (the error reached is given).
        """
        coherence_tol = _checks.positive("coherence_tol", coherence_tol)
        key = ("coherence", comp, n_band, coherence_tol)
        if key in self._cache:
            return self._cache[key]
        E = self._E[COMPONENTS.index(comp)]
        if not E.any() or self.turbulence.intensity(comp) == 0.0:
            out = None
        elif self.is_coherent:
            out = CoherenceModel(np.zeros(0), np.outer(E[:, 0], E[:, 0])[None], 0.0, 0.0)
        else:
            out = _fit_coherence(E, self._points, self.turbulence.decay(comp)
                                 / self.turbulence.length(comp), n_band, coherence_tol)
        self._cache[key] = out
        return out

    def _fit(self, comp, band_n, tol, max_order):
        """Filter of the gust spectrum times ``|chi|^2`` in reduced frequency (cached
        for the process); an indicial admittance is not in it (it is cascaded as lag
        states)."""
        kind = self.admittance_kind
        B, L = self.structure.B, self.turbulence.length(comp)
        # the target depends on these only: models that share them share the fit
        key = (comp, self.turbulence.kind, kind if kind != "indicial" else "none",
               float(B / L), band_n, float(tol), int(max_order))
        if key in _FITS:
            return _FITS[key]

        def target(n):
            val = reduced_spectrum(n, comp, self.turbulence.kind)
            if kind == "davenport":
                val = val * davenport_admittance(n * B / L) ** 2
            elif kind == "sears":
                val = val * np.abs(sears(2 * np.pi * n * (B / 2) / L)) ** 2
            return val

        fit = fit_filter(target, band_n, tol=tol, max_order=max_order)
        if len(_FITS) >= 64:
            _FITS.pop(next(iter(_FITS)))
        _FITS[key] = fit
        return fit

    def _channels(self, U: float, band, tol: float, max_order: int, coherence_tol: float):
        """The covariance model's terms: ``(component, fit, n_j or None, K_j, model)``,
        each a scalar spectrum (the gust filter, then a low-pass at ``n_j``) times a
        constant load matrix."""
        out = []
        for comp in COMPONENTS:
            n_band = self._n_band(comp, U, band)
            model = self.coherence_model(comp, n_band, coherence_tol)
            if model is None:
                continue
            fit = self._fit(comp, n_band, tol, max_order)
            for j, K in enumerate(model.matrices):
                out.append((comp, fit, model.poles[j] if j < model.poles.size else None, K,
                            model))
        return out

    def _filter(self, comp, fit, U, pole=None):
        """``(A, B, C)`` in time of one term: gust filter (times rho U B / 2), then the
        indicial admittance's lag states when there is one, then the coherence model's
        low-pass ``1 / (1 + i n / n_j)`` when ``pole = n_j`` is given."""
        L = self.turbulence.length(comp)
        Af, Bf, Cf = scaled_matrices(fit, U, self.turbulence.sigma(comp, U), L)
        Cf = Cf * (0.5 * self.rho * U * self.structure.B)
        if self.admittance_kind == "indicial":
            Af, Bf, Cf = _cascade_indicial(Af, Bf, Cf, self.admittance, U, self.structure.b)
        if pole is not None:
            w = 2 * np.pi * pole * U / L
            m = Af.shape[0]
            A = np.zeros((m + 1, m + 1))
            A[:m, :m] = Af
            A[m, :m] = w * Cf[0]
            A[m, m] = -w
            C = np.zeros((1, m + 1))
            C[0, m] = 1.0
            Af, Bf, Cf = A, np.vstack([Bf, [[0.0]]]), C
        return Af, Bf, Cf

    def covariance(self, U: float, nodes=None, *, band=None, tol: float = 0.02,
                   max_order: int = 10, coherence_tol: float = 0.005) -> BuffetingResult:
        """RMS from the stationary covariance of one LTI system (Lyapunov equation).

        Parameters
        ----------
        U : float
            Mean wind speed [m/s].
        nodes : sequence, optional
            As in :meth:`spectral`.
        band : (float, float), optional
            The band [Hz] over which each filter matches its spectrum within ``tol``
            and the coherence model its target within ``coherence_tol`` (default as in
            :meth:`spectral`); it must cover the modes.
        tol, max_order
            Filter accuracy and largest order (:func:`indicial.wind.turbulence.fit_filter`).
        coherence_tol : float
            Largest relative error of the modal load matrix in the rational coherence
            model (:meth:`coherence_model`).

        Returns
        -------
        BuffetingResult
            ``info``: ``filter_error`` (largest relative PSD error of the filters over
            the band), ``coherence_error`` (of the coherence model, 0 for a section),
            ``coherence_ratio`` (its pole spacing), ``n_states`` (of the equivalent LTI
            system), ``n_channels``, ``filter_orders``, ``seconds_filters``.
        """
        U = _checks.positive("U", U)
        A_ae = self._state_matrix(U)
        asm = self._assembly()
        N = asm.n_coordinates
        lo, hi = self.check_band(U, band)
        t0 = time.perf_counter()
        channels = self._channels(U, band, tol, max_order, coherence_tol)
        t_fit = time.perf_counter() - t0
        # The load spectrum is a sum of terms s_j(f) K_j, s_j the spectrum of a filter
        # driven by white noise. The covariance is linear in the load spectrum: with
        # y_j the filter output, E[x w^T] = int_0^inf e^(A t) G_j R_j(t) dt = Psi_j G_j,
        # G_j = B K_j B^T, Psi_j = V diag(zeta_j) V^-1 and zeta_j(lam) = int R_j(t)
        # e^(lam t) dt = -C (A_f + lam I)^-1 P_f C^T (P_f the filter's covariance). One
        # Lyapunov equation A P + P A^T + sum_j (Psi_j G_j + G_j Psi_j^T) = 0 then
        # gives the covariance of the whole system (structure, lag states, filters).
        lam, Vs = np.linalg.eig(A_ae)
        Vi = np.linalg.inv(Vs)
        Q = np.zeros_like(A_ae)
        n_filter = 0
        for comp, fit, pole, K, _ in channels:
            Af, Bf, Cf = self._filter(comp, fit, U, pole)
            n_filter += Af.shape[0]
            Pff = white_noise_covariance(Af, Bf, 1.0)
            m = Af.shape[0]
            Z = np.linalg.solve(Af[None] + lam[:, None, None] * np.eye(m)[None],
                                np.broadcast_to((Pff @ Cf[0])[None, :, None], (lam.size, m, 1)))
            zeta = -(Z[:, :, 0] @ Cf[0])
            PG = ((Vs * zeta[None, :]) @ (Vi @ (asm.B @ K @ asm.B.T))).real
            Q += PG + PG.T
        # A P + P A^T + Q = 0: P = V Pt V^T with Pt_ij = -Qt_ij / (lam_i + lam_j)
        Qt = Vi @ Q @ Vi.T
        P = (Vs @ (-Qt / (lam[:, None] + lam[None, :])) @ Vs.T).real
        if np.abs(A_ae @ P + P @ A_ae.T + Q).max() > 1e-8 * max(np.abs(Q).max(), 1e-300):
            from scipy.linalg import solve_continuous_lyapunov

            P = solve_continuous_lyapunov(A_ae, -Q)  # an ill-conditioned eigenbasis
        Pqq = 0.5 * (P[:N, :N] + P[:N, :N].T)
        rms = {name: float(math.sqrt(max(row @ Pqq @ row, 0.0)))
               for name, row in self._responses(nodes)}
        fits = {id(ch[1]): ch[1] for ch in channels}.values()
        models = {id(ch[4]): ch[4] for ch in channels}.values()
        info = {"filter_error": float(max((f.max_error for f in fits), default=0.0)),
                "filter_orders": [f.order for f in fits],
                "n_states": int(A_ae.shape[0] + n_filter), "n_channels": len(channels),
                "band": (lo, hi), "seconds_filters": t_fit,
                "coherence_error": float(max((m.error for m in models), default=0.0)),
                "coherence_ratio": [m.ratio for m in models]}
        return BuffetingResult("covariance", U, rms, info=info)

    def covariance_load_psd(self, f, U: float, *, band=None, tol: float = 0.02,
                            max_order: int = 10, coherence_tol: float = 0.005) -> np.ndarray:
        """The load spectra that :meth:`covariance` represents (filters and coherence model).

        ``sum_j |H_j(i 2 pi f)|^2 K_j``, shape (n_f, N, N): the spectral method fed
        with these gives the covariance method's RMS up to its frequency integral, which
        separates the Lyapunov solution from the filters' and the coherence model's
        errors.
        """
        U = _checks.positive("U", U)
        f = _checks.non_negative_array("f", f)
        out = np.zeros((f.size, self.structure.n_coordinates, self.structure.n_coordinates))
        s = 2j * np.pi * f
        for comp, fit, pole, K, _ in self._channels(U, band, tol, max_order, coherence_tol):
            Af, Bf, Cf = self._filter(comp, fit, U, pole)
            m = Af.shape[0]
            X = np.linalg.solve(s[:, None, None] * np.eye(m)[None] - Af[None],
                                np.broadcast_to(Bf[None], (s.size, m, 1)))
            H = X[:, :, 0] @ Cf[0]
            out += (np.abs(H) ** 2)[:, None, None] * K[None]
        return out

    def coherence_error(self, U: float, band=None, coherence_tol: float = 0.005) -> float:
        """Largest relative Frobenius error of the modal load matrix in the coherence
        model (:meth:`coherence_model`) over the band at ``U``, all components."""
        errs = [self.coherence_model(c, self._n_band(c, U, band), coherence_tol)
                for c in COMPONENTS]
        return float(max((m.error for m in errs if m is not None), default=0.0))

    # time ---------------------------------------------------------------------

    def generalised_forces(self, wind, U: float, n_samples: int | None = None) -> np.ndarray:
        """Inputs ``force_signs * Q(t)`` (N, n) from a :class:`~indicial.wind.turbulence.WindField`
        at this model's load points, the admittance applied to the Fourier amplitudes."""
        coef = wind.coefficients  # (2, n_points, n_f)
        if coef.shape[1] != self._points.size:
            raise ValueError(
                f"wind: the field has {coef.shape[1]} points, the load integral {self._points.size}")
        scale = 0.5 * self.rho * U * self.structure.B
        chi = self.chi(wind.frequencies, U)
        Qc = scale * np.einsum("cjk,ckf->jf", self._E, coef) * chi[None, :]
        return synthesize(Qc, wind.t.size if n_samples is None else n_samples)

    def time(self, U: float, nodes=None, *, duration: float = 3600.0, dt: float | None = None,
             seed=None, discard: float | None = None, nperseg: int | None = None) -> BuffetingResult:
        """RMS and Welch PSD from simulated wind fed through :func:`indicial.simulate`.

        Parameters
        ----------
        U : float
            Mean wind speed [m/s].
        nodes : sequence, optional
            As in :meth:`spectral`.
        duration : float
            Length of the recorded (and simulated-wind) record [s].
        dt : float, optional
            Time step [s]; default ``1 / (20 f_max)``.
        seed : int, optional
            Seed of the wind field (same seed, same result).
        discard : float, optional
            Start-up time thrown away [s], default five times the slowest decay time;
            the wind is periodic with period ``duration``, so it is repeated over it.
        nperseg : int, optional
            Welch segment length (default ``n / 8``).

        Returns
        -------
        BuffetingResult
            ``info['rms_standard_error']``: the relative standard error of each RMS,
            ``sqrt(integral S^2 df / duration) / (2 sigma^2)`` from the spectral PSD
            (the sampling error of one record of this length).
        """
        from scipy.signal import welch

        from ..analysis.response import simulate

        U = _checks.positive("U", U)
        duration = _checks.positive("duration", duration)
        fr, decay = self.modal_frequencies(U)
        if dt is None:
            dt = 1.0 / (20.0 * fr.max())
        dt = _checks.positive("dt", dt)
        if discard is None:
            discard = 5.0 / decay.min()
        discard = _checks.non_negative("discard", discard)
        need = 2 * self._points.size * (duration / dt) * 24.0  # Fourier amplitudes + series
        if need > 2.0 * 2**30:
            raise ValueError(
                f"duration: a wind field of {duration:g} s at dt = {dt:.3g} s on "
                f"{self._points.size} load points needs about {need / 2**30:.1f} GiB; shorten "
                f"the record, raise dt, or use fewer points (Buffeting(gauss=2, subdivide=1))")
        wind = simulate_wind(self.turbulence, U, self._points, duration, dt, seed=seed)
        n_t = wind.t.size
        reps = int(math.ceil(discard / duration)) + 1
        Q = self.generalised_forces(wind, U)
        Q = np.tile(Q, (1, reps))
        n_total = Q.shape[1]
        t_end = (n_total - 1) * dt
        res = simulate(self.structure, self.model, U, self.rho, t_end, dt,
                       forces=Q[:, :int(math.floor(t_end / dt + 1e-6)) + 1])
        q = res.q[:, -n_t:]
        rms, psd = {}, {}
        nper = nperseg or max(n_t // 8, 16)
        spec = self.spectral(U, nodes)
        se = {}
        for name, row in self._responses(nodes):
            r = row @ q
            rms[name] = float(np.sqrt(np.mean(r**2)))
            fw, p = welch(r, fs=1.0 / dt, nperseg=nper)
            psd[name] = p
            s = spec.psd[name]
            var = np.trapezoid(s, spec.f)
            se[name] = float(math.sqrt(np.trapezoid(s**2, spec.f) / duration) / (2 * var)) \
                if var > 0 else 0.0
        info = {"rms_standard_error": se, "duration": duration, "dt": dt, "discard": discard,
                "seed": seed, "spectral_rms": spec.rms}
        return BuffetingResult("time", U, rms, f=fw, psd=psd, info=info)

    def run(self, U: float, method: str, nodes=None, **kwargs) -> BuffetingResult:
        """One of :meth:`spectral`, :meth:`covariance`, :meth:`time` by name."""
        _checks.choice("method", method, METHODS)
        return getattr(self, method)(U, nodes, **kwargs)


# --------------------------------------------------------------------------- coherence


@dataclass(frozen=True, eq=False)
class CoherenceModel:
    """``K(n) ~ sum_j K_j / (1 + (n / n_j)^2) + K_inf`` (:meth:`Buffeting.coherence_model`).

    Attributes
    ----------
    poles : ndarray
        ``n_j`` (reduced frequencies ``f L / V``), ascending; empty for one strip.
    matrices : ndarray
        ``K_j`` then ``K_inf``, shape ``(poles.size + 1, N, N)``, symmetric.
    error : float
        Largest relative Frobenius error over the band (checked on a grid twice as fine
        as the fit's).
    ratio : float
        ``n_{j+1} / n_j`` (0 for one strip).
    """

    poles: np.ndarray
    matrices: np.ndarray
    error: float
    ratio: float

    def __call__(self, n) -> np.ndarray:
        """The model's ``K(n)``, shape ``(n.size, N, N)``."""
        n = np.atleast_1d(np.asarray(n, dtype=float))
        return np.einsum("fj,jab->fab", _lorentz(n, self.poles), self.matrices)


def _lorentz(n, poles):
    """Columns ``1 / (1 + (n / n_j)^2)`` and a last column of ones."""
    return np.concatenate([1.0 / (1.0 + (n[:, None] / poles[None, :]) ** 2),
                           np.ones((n.size, 1))], axis=1)


def _fit_coherence(E, x, a, n_band, tol, ratios=(3.0, 2.0, 1.5, 1.25)) -> CoherenceModel:
    """Fit :class:`CoherenceModel` to ``E R(n) E^T``, ``R = exp(-a n |dx|)`` (``a = C / L``)."""
    n_lo, n_hi = n_band
    fine = np.geomspace(n_lo, n_hi, 801)
    K = coherent_products(E, x, a * fine)
    size = np.linalg.norm(K, axis=(1, 2))
    fit, check = slice(0, None, 2), slice(1, None, 2)
    best = None
    for ratio in ratios:
        count = int(np.ceil(np.log(n_hi / n_lo) / np.log(ratio))) + 1
        poles = n_lo * ratio ** np.arange(count)
        D = _lorentz(fine, poles) / size[:, None]
        Y = K.reshape(fine.size, -1) / size[:, None]
        coef = np.linalg.lstsq(D[fit], Y[fit], rcond=None)[0]
        err = float(np.max(np.linalg.norm(D[check] @ coef - Y[check], axis=1)))
        mats = coef.reshape(-1, *K.shape[1:])
        model = CoherenceModel(poles, 0.5 * (mats + mats.transpose(0, 2, 1)), err, ratio)
        if best is None or err < best.error:
            best = model
        if err <= tol:
            return model
    raise ValueError(
        f"coherence_tol = {tol!r}: the rational coherence model reaches a largest relative "
        f"error of {best.error:.3g} (poles {best.ratio:g} apart) on n in "
        f"[{n_lo:.3g}, {n_hi:.3g}]; loosen coherence_tol or narrow the band")


def _cascade_indicial(Af, Bf, Cf, fn: IndicialFunction, U: float, b: float):
    """Filter followed by the indicial admittance's lag states (one per group)."""
    m, g = Af.shape[0], fn.n_groups
    A = np.zeros((m + g, m + g))
    A[:m, :m] = Af
    B = np.zeros((m + g, 1))
    B[:m] = Bf
    for i, (a_i, b_i) in enumerate(fn.terms):
        # dz/dt = (U/b)(gust/U - b_i z): the gust enters over U, the force is scaled
        # back by U below, so z here carries the gust itself: dz/dt = (U/b)(g - b_i z)
        A[m + i, :m] = (U / b) * Cf[0]
        A[m + i, m + i] = -(U / b) * b_i
    C = np.zeros((1, m + g))
    C[0, :m] = fn.initial * Cf[0]
    for i, (a_i, b_i) in enumerate(fn.terms):
        C[0, m + i] = a_i * b_i
    return A, B, C


def white_noise_covariance(A: np.ndarray, B: np.ndarray, psd: float = 1.0) -> np.ndarray:
    """Stationary covariance of ``x' = A x + B xi``, ``xi`` white of one-sided PSD ``psd``
    per Hz (intensity ``psd / 2``): ``A P + P A^T + (psd / 2) B B^T = 0``
    (``scipy.linalg.solve_continuous_lyapunov``).

    Examples
    --------
    A first-order lag ``x' = -a x + xi``: ``var = psd / (4 a)``.

    >>> import numpy as np
    >>> from indicial.wind.buffeting import white_noise_covariance
    >>> float(white_noise_covariance(np.array([[-2.0]]), np.array([[1.0]]), 1.0)[0, 0])
    0.125
    """
    from scipy.linalg import solve_continuous_lyapunov

    A = np.asarray(A, dtype=float)
    Q = 0.5 * psd * (B @ B.T)
    n = A.shape[0]

    def residual(P):
        return np.abs(A @ P + P @ A.T + Q).max() / max(np.abs(Q).max(), 1e-300)

    P = None
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        # in the eigenbasis: Pt_ij = -Qt_ij / (lam_i + lam_j), exact for a stable A and
        # free of scipy's relative test on lam_i + lam_j (lightly damped modes of a
        # matrix with large entries trip it); kept only if its residual is small
        Vi = np.linalg.inv(V)
        P = (V @ (-(Vi @ Q @ Vi.T) / (lam[:, None] + lam[None, :])) @ V.T).real
        if residual(P) > 1e-9:
            P = None
    if P is None and n <= 40:  # small (a filter with close poles): the Kronecker form
        eye = np.eye(n)
        try:
            P = np.linalg.solve(np.kron(eye, A) + np.kron(A, eye),
                                -Q.reshape(-1)).reshape(n, n)
        except np.linalg.LinAlgError:
            P = solve_continuous_lyapunov(A, -Q)
    elif P is None:
        P = solve_continuous_lyapunov(A, -Q)
    return 0.5 * (P + P.T)


def _frequency_response(A, asm, f):
    N = asm.n_coordinates
    f = np.asarray(f, dtype=float)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e10:
        Vi_B = np.linalg.solve(V, asm.B)
        s = 2j * np.pi * f
        return np.einsum("ik,fk,kj->fij", V[:N], 1.0 / (s[:, None] - lam[None, :]), Vi_B)
    eye = np.eye(A.shape[0])
    return np.stack([np.linalg.solve(2j * np.pi * fk * eye - A, asm.B)[:N] for fk in f])


def derivative_frequency_response(structure, derivatives, rho: float, f, U: float) -> np.ndarray:
    """Frequency response from flutter derivatives, without a load model.

    ``H(f) = [K - K_ae - w^2 M + i w (C - C_ae)]^-1 diag(force_signs)``, ``w = 2 pi f``,
    with the aerodynamic stiffness and damping of the multimode p-k
    (:func:`indicial.eigen_flutter`) from the 18 derivatives at ``U_red = U / (f B)``,
    held constant outside their table; below the table's lowest frequency the
    aerodynamic matrices keep their values at its end (the quasi-steady limit).
    The inputs are those of :func:`frequency_response`; shape ``(n_f, N, N)``.
    """
    from ..analysis.pk import _PK

    st = as_structure(structure)
    U = _checks.positive("U", U)
    f = _checks.non_negative_array("f", f)
    pk = _PK(st, derivatives, _checks.positive("rho", rho), extrapolate=True)
    signs = np.diag(st.force_signs.astype(float))
    # below the table's lowest frequency (U_red beyond its end) the aerodynamic stiffness
    # and damping are held at their values there: the quasi-steady limit, exact where
    # the derivatives grow as U_red^2 (stiffness) and U_red (damping)
    hi = min(float(derivatives.U_red_range[1]), 1e9)
    w_end = 2 * np.pi * U / (st.B * hi)
    end = pk.aero(U, w_end)
    out = np.empty((f.size, st.n_coordinates, st.n_coordinates), dtype=complex)
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        Kae, Cae, _ = end if w < w_end else pk.aero(U, w)
        Z = st.stiffness - Kae - w * w * st.mass + 1j * w * (st.damping - Cae)
        out[k] = np.linalg.solve(Z, signs)
    return out


def frequency_response(structure, model, U: float, rho: float, f) -> np.ndarray:
    """Frequency response of the aeroelastic system from its inputs to ``q``.

    ``H(f) = [I 0] (i 2 pi f I - A(U))^-1 B`` of :func:`indicial.state_space` (inputs:
    external generalised forces times ``force_signs``; a section: lift up, moment
    nose-up), shape ``(n_f, N, N)``.

    Examples
    --------
    A single-DoF oscillator: ``H(0) = 1 / k``.

    >>> import numpy as np
    >>> from indicial.structure.modal import ModalStructure
    >>> from indicial.wind.buffeting import frequency_response
    >>> st = ModalStructure([[2.0]], [[0.4]], [[50.0]], np.ones((1, 3, 1)), [1.0], B=1.0)
    >>> complex(frequency_response(st, None, 1.0, 1.2, [0.0])[0, 0, 0]).real
    0.02
    """
    from ..aero.loads import LoadModel
    from ..analysis.statespace import assemble

    asm = assemble(structure, LoadModel() if model is None else model, rho)
    U = _checks.positive("U", U)
    return _frequency_response(asm.A(U), asm, _checks.non_negative_array("f", f))


def white_noise_response(structure, model, U: float, rho: float, psd) -> np.ndarray:
    """Covariance of ``q`` under white-noise inputs of one-sided PSD matrix ``psd`` per Hz.

    The inputs are those of :func:`indicial.state_space`; ``psd`` (N x N, symmetric
    positive semi-definite) [N^2/Hz]. The Lyapunov equation of the aeroelastic system.

    Raises
    ------
    ValueError
        If the system is unstable at ``U``, or ``psd`` has the wrong shape.
    """
    from ..aero.loads import LoadModel
    from ..analysis.statespace import assemble

    asm = assemble(structure, LoadModel() if model is None else model, rho)
    U = _checks.positive("U", U)
    N = asm.n_coordinates
    G = np.atleast_2d(_checks.finite_array("psd", psd))
    if G.shape != (N, N):
        raise ValueError(f"psd must be {N} x {N}, got shape {G.shape}")
    A = asm.A(U)
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise ValueError(f"U = {U!r} m/s: the aeroelastic system is unstable")
    lam, vec = np.linalg.eigh(0.5 * (G + G.T))
    if lam.min() < -1e-12 * max(abs(lam).max(), 1e-300):
        raise ValueError("psd must be positive semi-definite")
    root = vec * np.sqrt(np.clip(lam, 0.0, None))
    P = white_noise_covariance(A, asm.B @ root, 1.0)
    return P[:N, :N]


# --------------------------------------------------------------------------- cases

#: The flat plate's static slopes (section-models.json, step 1.1a).
_FLAT_PLATE_STATIC = dict(Cd=0.0, dCd=0.0, Cl=0.0, dCl=2 * np.pi, Cm=0.0, dCm=np.pi / 2)


@dataclass(frozen=True, eq=False)
class BuffetingCase:
    """A :class:`Buffeting` model read from a bridge case, with what was decided.

    Attributes
    ----------
    name : str
    buffeting : Buffeting
    notes : tuple of str
        Each convention decision, one sentence.
    """

    name: str
    buffeting: Buffeting
    notes: tuple[str, ...]


def read_buffeting_case(name_or_path, *, admittance=None, turbulence: dict | None = None,
                        gauss: int = 2, subdivide: int = 4) -> BuffetingCase:
    """A buffeting model from a bridge case (:func:`indicial.cases.bridges.read_bridge_case`).

    Static coefficients: the case's ``[bridge.aerodynamics] static`` table (and ``D``),
    the flat plate's ``dCl = 2 pi``, ``dCm = pi / 2`` for a flat-plate case. Their moment
    is taken in the sense of the case's torsion: where the mode shapes are read with
    ``alpha = +rx`` (the IABSE 2a benchmark's recipe), ``Cm`` and ``dCm`` change sign,
    which is the benchmark's "flip, then use Cm and dCm as given" (the full-bridge page
    of the docs); on the section cases (``theta`` nose-down in the source) the
    benchmark's load matrix with its moment negated is the library's nose-up one.
    Turbulence: the file's ``[bridge.wind]`` table (keys of :class:`Turbulence`; the
    IABSE cases carry the benchmark's), ``turbulence`` overrides keys.
    Admittance: ``[bridge.wind] admittance``, else Davenport's (the benchmark's).
    Default response positions along a bridge: ``[bridge.wind] nodes`` [m], else
    midspan and quarter of the deck (:func:`node_shapes`).
    Self-excited forces: the case's load model, else a rational (Roger) fit with two
    lags of its flutter derivatives on their measured range
    (:func:`indicial.identify.rational.fit_rational`, as ``indicial flutter`` fits them).

    Raises
    ------
    ValueError
        If the case has no turbulence and none is given, or no static coefficients.
    """
    from ..cases.bridges import read_bridge_case

    case = read_bridge_case(name_or_path)
    notes = []
    table = {}
    if case.path is not None:
        try:
            import tomllib
        except ModuleNotFoundError:  # Python < 3.11
            import tomli as tomllib
        with open(case.path, "rb") as fh:
            table = tomllib.load(fh).get("bridge", {})
    aero = table.get("aerodynamics", {})
    static = aero.get("static")
    if static is None and aero.get("kind") == "flat-plate":
        static = dict(_FLAT_PLATE_STATIC)
        notes.append("Static coefficients of the flat plate: dCl = 2 pi, dCm = pi/2 (nose-up), "
                     "no drag (IABSE section-models.json, step 1.1a).")
    if static is None:
        raise ValueError(
            f"coefficients: the case {case.name!r} has no static coefficients "
            f"([bridge.aerodynamics] static), which buffeting forces need")
    if not isinstance(static, dict):
        raise ValueError(f"{case.path}: [bridge.aerodynamics] static must be a table of Cd, "
                         f"dCd, Cl, dCl, Cm, dCm (and D), got {static!r}")
    static = dict(static)
    if "D" in aero and "D" not in static:
        static["D"] = aero["D"]
    convention = table.get("modes", {}).get("convention", "")
    if "rx-nose-up" in convention:
        static["Cm"], static["dCm"] = -static["Cm"], -static["dCm"]
        notes.append("Torsion alpha = +rx (the benchmark's recipe): its Cm and dCm enter with "
                     "reversed sign, i.e. the benchmark's flip with Cm, dCm as given.")
    try:
        coefficients = StaticCoefficients.from_mapping(static)
    except ValueError as err:
        raise ValueError(f"{case.path}: [bridge.aerodynamics] static: {err}") from None
    wind = dict(table.get("wind", {}))  # its keys are checked by read_bridge_case
    adm = wind.pop("admittance", None)
    nodes = wind.pop("nodes", None)
    if nodes is not None:  # the positions as the file gives them, or an error naming it
        try:
            node_shapes(case.structure, nodes)
        except ValueError as err:
            raise ValueError(f"{case.path}: [bridge.wind] nodes = {nodes!r}: {err}") from None
    base = wind
    if base:
        notes.append(f"Turbulence from the case file's [bridge.wind] table: {base}.")
    elif not turbulence:
        raise ValueError(
            f"turbulence: the case {case.name!r} has no [bridge.wind] table; give "
            f"Iu, Iw, Lu, Lw")
    base.update(turbulence or {})
    turb = Turbulence(**base)
    if admittance is None:
        admittance = adm or "davenport"
    model = case.load_model
    if model is None:
        from ..identify.rational import fit_rational

        # over the measured range only, as `indicial flutter` does: a table padded far
        # beyond its measurements (IABSE: U_red 0.05-500) lets the padding dominate the
        # least squares, and on 2a the heave damping H1* at the modes came out 20-30 %
        # short, the vertical RMS up to 20 % high (tests/test_iabse_buffeting.py)
        span = case.measured_range
        fit = fit_rational(case.aerodynamics, n_lags=2, U_red_range=span)
        model = fit.model
        where = "all of them" if span is None else f"U_red {span[0]:g}-{span[1]:g}, measured"
        notes.append(f"Self-excited forces: Roger rational fit with two lags of the case's "
                     f"flutter derivatives ({where}; {fit!r}).")
    buf = Buffeting(case.structure, model, case.rho, coefficients, turb, admittance=admittance,
                    gauss=gauss, subdivide=subdivide, nodes=nodes,
                    derivatives=case.aerodynamics)
    return BuffetingCase(case.name, buf, tuple(notes))
