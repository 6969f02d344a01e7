"""Flutter derivatives H1*-H4*, A1*-A4* and their flat-plate (Theodorsen) values.

:class:`FlutterDerivatives` always holds **Scanlan & Tomko's** convention: heave
positive downwards, lift positive downwards, moment positive nose-up, against the
reduced velocity ``U_red = U / (f B)`` (``f`` in Hz, ``B`` the full width). The
self-excited forces are then

.. math::

    L = \\tfrac12 \\rho U^2 B \\left[K H_1^* \\frac{\\dot y}{U} + K H_2^* \\frac{B\\dot\\alpha}{U}
        + K^2 H_3^* \\alpha + K^2 H_4^* \\frac{y}{B}\\right], \\quad
    M = \\tfrac12 \\rho U^2 B^2 \\left[K A_1^* \\frac{\\dot y}{U} + K A_2^* \\frac{B\\dot\\alpha}{U}
        + K^2 A_3^* \\alpha + K^2 A_4^* \\frac{y}{B}\\right],

with ``K = omega B / U = 2 pi / U_red``. The paper's ``H_i*`` (lift positive
upwards) are the negatives of these; its ``A_i*`` are the same.

With lateral motion ``p`` (positive downwind) and the drag ``D`` (positive downwind) the
model has 18 derivatives (Scanlan & Jones; Chen, Matsumoto & Kareem):

.. math::

    L += \\tfrac12 \\rho U^2 B [K H_5^* \\dot p/U + K^2 H_6^* p/B], \\quad
    M += \\tfrac12 \\rho U^2 B^2 [K A_5^* \\dot p/U + K^2 A_6^* p/B],

    D = \\tfrac12 \\rho U^2 B [K P_1^* \\dot p/U + K P_2^* B\\dot\\alpha/U + K^2 P_3^* \\alpha
        + K^2 P_4^* p/B + K P_5^* \\dot y/U + K^2 P_6^* y/B].

A table that gives only some of them holds zeros for the others and says which were
given (:attr:`FlutterDerivatives.given`).
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .._support import checks as _checks

NAMES = ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")
#: The lateral (drag and lateral-motion) derivatives of the three-component model.
EXTRA_NAMES = ("H5", "H6", "A5", "A6", "P1", "P2", "P3", "P4", "P5", "P6")
#: All 18 derivatives, in the order of :meth:`FlutterDerivatives.values_all`.
ALL_NAMES = NAMES + EXTRA_NAMES
INTERPOLATIONS = ("pchip", "cubic", "linear")
EXTRAPOLATIONS = ("interpolant", "constant")


@dataclass(frozen=True, eq=False)
class FlutterDerivatives:
    """Flutter derivatives on an increasing grid of reduced velocity.

    Parameters
    ----------
    U_red : array_like
        Reduced velocities ``U / (f B)`` [-], strictly increasing, positive.
    H1, H2, H3, H4, A1, A2, A3, A4 : array_like
        The derivatives at ``U_red`` in Scanlan & Tomko's convention [-].
    H5, H6, A5, A6, P1, P2, P3, P4, P5, P6 : array_like, optional
        The lateral derivatives (keywords only; see the module docstring). Those not
        given are zero, and :attr:`given` does not list them.
    interpolation : {"pchip", "cubic", "linear"}, optional
        How values between grid points are obtained: a shape-preserving piecewise
        cubic Hermite interpolant (default; no overshoot on scattered measured data),
        a not-a-knot cubic spline (smooth analytic curves; through 3 points it is the
        parabola, through 2 the line), or straight lines.
    source : str, optional
        Where the numbers come from (free text, kept with the data).
    extrapolation : {"interpolant", "constant"}, optional
        Keyword only. What ``extrapolate=True`` does outside the measured range:
        continue the interpolant (default), or hold the first and last values (the
        IABSE TG3.1 benchmark's choice for its measured tables).

    Raises
    ------
    ValueError
        If the grid is not strictly increasing and positive, an array has another
        length than the grid, or a value is NaN or infinite.

    Examples
    --------
    >>> import numpy as np
    >>> from indicial import flat_plate_derivatives
    >>> fd = flat_plate_derivatives(np.linspace(1.0, 20.0, 40))
    >>> fd.U_red_range
    (1.0, 20.0)
    >>> round(float(fd.at(10.0).H1[0]), 3)
    -6.582
    """

    U_red: np.ndarray
    H1: np.ndarray
    H2: np.ndarray
    H3: np.ndarray
    H4: np.ndarray
    A1: np.ndarray
    A2: np.ndarray
    A3: np.ndarray
    A4: np.ndarray
    interpolation: str = "pchip"
    source: str = ""
    _: dataclasses.KW_ONLY
    H5: np.ndarray | None = None
    H6: np.ndarray | None = None
    A5: np.ndarray | None = None
    A6: np.ndarray | None = None
    P1: np.ndarray | None = None
    P2: np.ndarray | None = None
    P3: np.ndarray | None = None
    P4: np.ndarray | None = None
    P5: np.ndarray | None = None
    P6: np.ndarray | None = None
    extrapolation: str = "interpolant"
    given: tuple[str, ...] = field(init=False)
    _interpolant: object = field(init=False, repr=False)

    def __post_init__(self):
        grid = _checks.increasing("U_red", self.U_red)
        if grid[0] <= 0:
            raise ValueError(f"U_red must be > 0, got U_red[0] = {_checks.show(grid[0])}")
        _checks.choice("interpolation", self.interpolation, INTERPOLATIONS)
        _checks.choice("extrapolation", self.extrapolation, EXTRAPOLATIONS)
        if grid.size < 2:
            raise ValueError(f"U_red needs at least 2 points, got {grid.size}")
        object.__setattr__(self, "U_red", grid)
        given = NAMES + tuple(n for n in EXTRA_NAMES if getattr(self, n) is not None)
        object.__setattr__(self, "given", given)
        for name in ALL_NAMES:
            value = getattr(self, name)
            if value is None:
                value = np.zeros(grid.shape)
            arr = _checks.finite_array(name, value, ndim=1)
            if arr.shape != grid.shape:
                raise ValueError(
                    f"{name} must have one value per U_red point ({grid.size}), got {arr.size}"
                )
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        grid.setflags(write=False)
        object.__setattr__(self, "_interpolant", None)

    @classmethod
    def from_array(cls, U_red, values, given=None, **kwargs) -> "FlutterDerivatives":
        """Build from an ``(8, n)`` array ordered H1-H4, A1-A4, or ``(18, n)`` (:data:`ALL_NAMES`).

        With 18 rows, ``given`` (names) says which lateral derivatives were given; the
        default is those with a nonzero value.
        """
        values = _checks.real_array("values", values)
        if values.ndim != 2 or values.shape[0] not in (8, 18):
            raise ValueError(f"values must have shape (8, n) or (18, n), got {values.shape}")
        if values.shape[0] == 18:
            if given is None:
                given = [n for n, row in zip(EXTRA_NAMES, values[8:]) if np.any(row != 0)]
            unknown = sorted(set(given) - set(ALL_NAMES))
            if unknown:
                raise ValueError(f"given has unknown derivatives {unknown}; valid: "
                                 f"{', '.join(ALL_NAMES)}")
            kwargs.update({n: row for n, row in zip(EXTRA_NAMES, values[8:]) if n in given})
        return cls(U_red, *values[:8], **kwargs)

    def as_array(self) -> np.ndarray:
        """The derivatives as an ``(8, n)`` array ordered H1-H4, A1-A4."""
        return np.vstack([getattr(self, n) for n in NAMES])

    def as_array_all(self) -> np.ndarray:
        """All 18 derivatives as an ``(18, n)`` array ordered as :data:`ALL_NAMES`."""
        return np.vstack([getattr(self, n) for n in ALL_NAMES])

    @property
    def has_lateral(self) -> bool:
        """Whether any lateral derivative (H5, H6, A5, A6, P1-P6) is nonzero."""
        return any(np.any(getattr(self, n) != 0) for n in EXTRA_NAMES)

    @property
    def U_red_range(self) -> tuple[float, float]:
        """The measured range ``(min, max)`` of reduced velocity."""
        return float(self.U_red[0]), float(self.U_red[-1])

    def __len__(self) -> int:
        return self.U_red.size

    def _build(self):
        from scipy.interpolate import CubicSpline, PchipInterpolator, interp1d

        y = self.as_array_all().T
        # the grid has >= 2 points; CubicSpline's not-a-knot spline is then the line
        # through 2 points, the parabola through 3: "cubic" never falls back to linear
        if self.interpolation == "pchip":
            f = PchipInterpolator(self.U_red, y, axis=0, extrapolate=True)
        elif self.interpolation == "cubic":
            f = CubicSpline(self.U_red, y, axis=0, extrapolate=True)
        else:
            f = interp1d(self.U_red, y, axis=0, fill_value="extrapolate", assume_sorted=True)
        object.__setattr__(self, "_interpolant", f)
        return f

    def values(self, U_red, extrapolate: bool = False) -> np.ndarray:
        """Interpolated derivatives at ``U_red`` as an array of shape ``(8,) + shape(U_red)``.

        Raises
        ------
        ValueError
            If a reduced velocity is not a finite number > 0, or lies outside
            :attr:`U_red_range` and ``extrapolate`` is false.
        """
        return self.values_all(U_red, extrapolate)[:8]

    def values_all(self, U_red, extrapolate: bool = False) -> np.ndarray:
        """All 18 derivatives at ``U_red``, shape ``(18,) + shape(U_red)`` (:data:`ALL_NAMES`).

        Raises as :meth:`values`.
        """
        x = _checks.positive_array("U_red", U_red)
        extrapolate = _checks.flag("extrapolate", extrapolate)
        lo, hi = self.U_red_range
        if not extrapolate:
            bad = ~((x >= lo) & (x <= hi))
            if bad.any():
                raise ValueError(
                    f"U_red = {_checks.show(x[bad].flat[0])} is outside the measured range "
                    f"[{lo:g}, {hi:g}]; pass extrapolate=True to extrapolate"
                )
        if self.extrapolation == "constant":
            x = np.clip(x, lo, hi)
        f = self._interpolant or self._build()
        return np.moveaxis(np.asarray(f(x)), -1, 0)

    def at(self, U_red, extrapolate: bool = False) -> "FlutterDerivatives":
        """The derivatives interpolated onto another increasing grid ``U_red``."""
        grid = np.atleast_1d(np.asarray(U_red, dtype=float))
        vals = self.values_all(grid, extrapolate=extrapolate)
        if grid.size == 1:  # a one-point grid cannot be interpolated again
            grid = np.array([grid[0], np.nextafter(grid[0], np.inf)])
            vals = np.repeat(vals, 2, axis=1)
        return FlutterDerivatives.from_array(
            grid, vals, given=self.given, interpolation=self.interpolation, source=self.source,
            extrapolation=self.extrapolation,
        )


@dataclass(frozen=True, eq=False)
class ExactDerivatives:
    """Flutter derivatives given by a formula, evaluated exactly at any reduced velocity.

    Where :class:`FlutterDerivatives` holds a table and interpolates it, this holds a
    function of ``U_red`` (Theodorsen's closed forms, or a load model's transfer
    functions) and evaluates it wherever it is asked: :func:`indicial.eigen_flutter`
    then solves the p-k problem with no interpolation error. It has the
    ``values``/``U_red_range`` interface of :class:`FlutterDerivatives`, valid for
    every ``U_red > 0``.

    Parameters
    ----------
    function : callable
        ``function(U_red) -> ndarray`` of shape ``(8,) + shape(U_red)``, ordered
        H1-H4, A1-A4, Scanlan & Tomko's convention, or ``(18,) + shape(U_red)``
        ordered as :data:`ALL_NAMES`.
    source : str, optional
        What the formula is.
    elastic_axis : float, optional
        The elastic axis ``a`` the moments are about, if they depend on it; the p-k
        analysis then requires ``section.a`` to match.

    Examples
    --------
    >>> from indicial import theodorsen_derivatives
    >>> exact = theodorsen_derivatives()
    >>> round(float(exact.values(10.0)[0]), 3)
    -6.582
    """

    function: Callable[[np.ndarray], np.ndarray]
    source: str = ""
    elastic_axis: float | None = None

    @property
    def U_red_range(self) -> tuple[float, float]:
        """``(0, inf)``: a formula covers every reduced velocity."""
        return 0.0, float("inf")

    def values(self, U_red, extrapolate: bool = False) -> np.ndarray:
        """The derivatives at ``U_red`` (any shape, ``> 0``), shape ``(8,) + shape(U_red)``.

        ``extrapolate`` is accepted for the interface of :class:`FlutterDerivatives`
        and has no effect.
        """
        return self.values_all(U_red)[:8]

    def values_all(self, U_red, extrapolate: bool = False) -> np.ndarray:
        """All 18 derivatives at ``U_red`` (:data:`ALL_NAMES`; zeros where the formula has none)."""
        x = _checks.finite_array("U_red", U_red)
        if (x <= 0).any():
            raise ValueError(f"U_red must be > 0, got {_checks.show(x[x <= 0].flat[0])}")
        v = np.asarray(self.function(x), dtype=float)
        if v.shape[0] == 8:
            v = np.concatenate([v, np.zeros((10,) + v.shape[1:])])
        return v

    @property
    def has_lateral(self) -> bool:
        """Whether the formula has lateral derivatives (probed at U_red = 1, 10, 100)."""
        return bool(np.any(self.values_all(np.array([1.0, 10.0, 100.0]))[8:] != 0))

    def at(self, U_red, interpolation: str = "cubic") -> FlutterDerivatives:
        """Tabulate on an increasing grid ``U_red``, as :class:`FlutterDerivatives`."""
        grid = _checks.increasing("U_red", U_red)
        if grid[0] <= 0:
            raise ValueError(f"U_red must be > 0, got U_red[0] = {_checks.show(grid[0])}")
        return FlutterDerivatives.from_array(
            grid, self.values_all(grid), interpolation=interpolation, source=self.source
        )


def theodorsen_derivatives(a: float = 0.0, approximation: str = "exact") -> ExactDerivatives:
    """Theodorsen's flat-plate flutter derivatives as exact functions of ``U_red``.

    For the moment about an elastic axis at ``a`` half-chords aft of mid-chord, with
    ``K = 2 pi / U_red``, ``C(K/2) = F + i G``, ``e = a + 1/2`` and
    ``c = (1/2 - a)/2`` (Scanlan & Tomko's convention, added mass included):

    ``H1* = -2 pi F/K``, ``H2* = -pi/(2K) - 2 pi (G + K c F)/K^2``,
    ``H3* = -2 pi (F - K c G)/K^2 - pi a/4``, ``H4* = pi/2 + 2 pi G/K``,
    ``A1* = pi e F/K``, ``A2* = pi e (G + K c F)/K^2 - pi c/(2K)``,
    ``A3* = pi e (F - K c G)/K^2 + pi (1/8 + a^2)/8``, ``A4* = -pi e G/K - pi a/4``.

    They follow from Theodorsen's lift and moment for harmonic heave and torsion
    (see :func:`indicial.thin_airfoil`); at ``a = 0`` they are the mid-chord forms of
    :func:`flat_plate_derivatives` (Simiu & Scanlan).

    Parameters
    ----------
    a : float, optional
        Elastic axis aft of mid-chord in half-chords, in ``[-1, 1]``.
    approximation : {"exact", "jones"}, optional
        ``C(k)`` exact (Hankel functions) or R.T. Jones' rational approximation
        (:func:`indicial.theodorsen`).

    Returns
    -------
    ExactDerivatives

    Raises
    ------
    ValueError
        If ``a`` is outside ``[-1, 1]`` or ``approximation`` is unknown.

    References
    ----------
    T. Theodorsen, NACA Report 496 (1935).
    E. Simiu, R.H. Scanlan, *Wind Effects on Structures*, 3rd ed., Wiley (1996).
    """
    from .functions import APPROXIMATIONS, theodorsen

    a = _checks.in_range("a", a, -1.0, 1.0)
    _checks.choice("approximation", approximation, APPROXIMATIONS)

    def evaluate(U_red):
        K = 2 * np.pi / np.asarray(U_red, dtype=float)
        C = np.asarray(theodorsen(K / 2, approximation=approximation))
        F, G = C.real, C.imag
        pi = np.pi
        e, c = a + 0.5, (0.5 - a) / 2
        return np.stack(
            [
                -2 * pi * F / K,
                -pi / (2 * K) - 2 * pi * (G + K * c * F) / K**2,
                -2 * pi * (F - K * c * G) / K**2 - pi * a / 4,
                pi / 2 + 2 * pi * G / K,
                pi * e * F / K,
                pi * e * (G + K * c * F) / K**2 - pi * c / (2 * K),
                pi * e * (F - K * c * G) / K**2 + pi * (0.125 + a * a) / 8,
                -pi * e * G / K - pi * a / 4,
            ]
        )

    where = "mid-chord" if a == 0 else f"a = {a:g}"
    return ExactDerivatives(
        evaluate,
        source=f"Theodorsen flat plate ({approximation} C(k)), moment about {where}",
        elastic_axis=a,
    )


def flat_plate_derivatives(
    U_red, interpolation: str = "cubic", *, a: float = 0.0, approximation: str = "exact"
) -> FlutterDerivatives:
    """Theodorsen's flat-plate flutter derivatives (Scanlan's convention) on a grid.

    With ``K = 2 pi / U_red`` and ``C(K/2) = F + i G`` (:func:`indicial.theodorsen`):
    ``H1* = -2 pi F / K``, ``H2* = -pi/(2K) (1 + F + 4G/K)``,
    ``H3* = -2 pi/K^2 (F - K G / 4)``, ``H4* = pi/2 (1 + 4G/K)``,
    ``A1* = pi F/(2K)``, ``A2* = -pi/(8K) (1 - F - 4G/K)``,
    ``A3* = pi/(2K^2) (K^2/32 + F - K G/4)``, ``A4* = -pi G/(2K)``;
    moment about mid-chord, added-mass terms included. For another elastic axis see
    :func:`theodorsen_derivatives`, which this tabulates.

    Parameters
    ----------
    U_red : array_like
        Increasing grid of reduced velocities ``U / (f B)`` [-].
    interpolation : str, optional
        Interpolation of the returned :class:`FlutterDerivatives` (default ``"cubic"``:
        these are smooth analytic curves).
    a : float, optional
        Elastic axis aft of mid-chord in half-chords (default 0, mid-chord).
    approximation : {"exact", "jones"}, optional
        ``C(k)`` exact or R.T. Jones' rational approximation.

    Raises
    ------
    ValueError
        If the grid is not increasing and positive, ``a`` is outside ``[-1, 1]`` or
        ``approximation`` is unknown.

    References
    ----------
    E. Simiu, R.H. Scanlan, *Wind Effects on Structures*, 3rd ed., Wiley (1996).
    """
    return theodorsen_derivatives(a, approximation).at(U_red, interpolation=interpolation)
