"""Sign conventions and reduced-velocity definitions of flutter derivatives.

The library holds flutter derivatives in **Scanlan & Tomko's** convention
(:class:`indicial.FlutterDerivatives`): heave positive downwards, lift positive
downwards, moment and torsion positive nose-up, against ``U_red = U / (f B)``. Data
sets come in other conventions; this module converts them on the way in and out.
All three conventions normalise with the full width ``B`` and ``K = omega B / U``
(the forces are ``q B [K H1 ... + K^2 H4 ...]`` and ``q B^2 [K A1 ... ]``); they differ
only in signs:

``"scanlan"``
    Scanlan & Tomko (1971): heave down, lift down. No change.
``"airfoil"``
    The paper's (Costa & Borri 2006, Sec. 2): heave down, lift **up**. Its ``H_i*``
    are the negatives of Scanlan's, its ``A_i*`` the same (the documentation's conventions page).
``"ntnu"``
    NTNU / Stroemmen: vertical ``z`` positive **up**, lift up, torsion and moment as
    Scanlan's, with ``C_ae = 1/2 rho B^2 omega [[H1, H2 B], [A1 B, A2 B^2]]`` and
    ``K_ae = 1/2 rho B^2 omega^2 [[H4, H3 B], [A4 B, A3 B^2]]`` on ``(z, theta)``.
    Flipping both the force and the motion leaves ``H1, H4`` unchanged; flipping one
    of them negates ``H2, H3`` (lift on torsion) and ``A1, A4`` (moment on heave).
    Its data usually come against ``U / (omega B)``.

The NTNU signs were checked on the Langenuen data (the NTNU wind-tunnel data set, 16
girder heights x 2 test series) with the quasi-steady limits of
:func:`quasi_steady_slopes`. LN22, 3500 mm, at ``U/(omega B) = 14.2``: the raw values
give ``-K H1 = +3.02`` but ``-K^2 H3 = -2.90``, ``K A1 = -0.88`` but ``K^2 A3 = +0.91``;
the pairs disagree in sign in all 32 series as read, and agree in 30 of 32 once ``H3``
and ``A1`` are negated (``dC_L/dalpha ~ 2-3.7``, ``dC_M/dalpha ~ 0.8-1.1`` per radian,
positive as for a box girder; the two exceptions have lift estimates near zero at
their highest reduced velocity, -0.3 and -0.7). ``H2, H4, A4`` have no quasi-steady limit of their
own. Two weaker checks support the stated signs: after conversion 95 % of the points
below ``U/(fB) = 12`` have the flat plate's sign of ``H2``; and one-group fits of the
paper's model (which ties ``H1`` to ``H4`` and ``H2`` to ``H3`` as real and imaginary
parts of one transfer function) fit worse with ``H4`` flipped in 26 of 32 series
(median cost +17 %) and with ``A4`` flipped in 31 of 32 (+7 %); flipping ``H2`` changes
the cost by about 1 %, so the fit does not decide ``H2``.

References
----------
R.H. Scanlan, J.J. Tomko, "Airfoil and bridge deck flutter derivatives", J. Eng. Mech.
Div. ASCE 97 (1971) 1717-1737.
E.N. Stroemmen, *Theory of Bridge Aerodynamics*, 2nd ed., Springer (2010).
M. Costa, C. Borri, "Application of indicial functions in bridge deck aeroelasticity",
J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881, doi:10.1016/j.jweia.2006.06.004.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks
from .derivatives import ALL_NAMES, EXTRA_NAMES, NAMES, FlutterDerivatives

CONVENTIONS = ("scanlan", "airfoil", "ntnu")

#: Sign of each derivative (H1-H4, A1-A4) in a convention relative to Scanlan & Tomko's.
SIGNS = {
    "scanlan": (1, 1, 1, 1, 1, 1, 1, 1),
    "airfoil": (-1, -1, -1, -1, 1, 1, 1, 1),
    "ntnu": (1, -1, -1, 1, -1, 1, 1, -1),
}

#: Sign of each lateral derivative (H5, H6, A5, A6, P1-P6) in a convention relative to
#: Scanlan & Tomko's: the lift on the lateral motion (H5, H6) follows the lift's sign, the
#: drag on the heave (P5, P6) the heave's; "ntnu" as the Langenuen data's README checked
#: with the quasi-steady limits (H5, H6, P5, P6 negated with z up, lift up).
EXTRA_SIGNS = {
    "scanlan": (1,) * 10,
    "airfoil": (-1, -1, 1, 1, 1, 1, 1, 1, 1, 1),
    "ntnu": (-1, -1, 1, 1, 1, 1, 1, 1, -1, -1),
}

#: Reduced-velocity definitions and the factor that turns each into ``U / (f B)``.
REDUCED_VELOCITIES = {
    "U/(fB)": 1.0,
    "U/(omega B)": 2.0 * np.pi,
    "U/(omega b)": np.pi,
    "U/(fb)": 0.5,
}

#: The reduced velocity a convention's data usually come with.
DEFAULT_REDUCED_VELOCITY = {"scanlan": "U/(fB)", "airfoil": "U/(fB)", "ntnu": "U/(omega B)"}


def _convention(convention) -> str:
    return _checks.choice("convention", convention, CONVENTIONS)


def _reduced_velocity(reduced_velocity, convention: str) -> str:
    if reduced_velocity is None:
        return DEFAULT_REDUCED_VELOCITY[convention]
    return _checks.choice("reduced_velocity", reduced_velocity, tuple(REDUCED_VELOCITIES))


def _values(values, n: int) -> tuple[np.ndarray, list]:
    """An ``(8, n)`` or ``(18, n)`` array from an array or a mapping name -> values, and
    the lateral derivatives given. A mapping gives H1-H4, A1-A4 and any of the lateral
    ones (the others are zero)."""
    if isinstance(values, Mapping):
        missing = [k for k in NAMES if k not in values]
        if missing:
            raise ValueError(
                f"values must give all of {', '.join(NAMES)}; missing {', '.join(missing)}"
            )
        unknown = sorted(set(values) - set(ALL_NAMES))
        if unknown:
            raise ValueError(f"values has unknown derivatives {unknown}; valid: "
                             f"{', '.join(ALL_NAMES)}")
        given = [k for k in EXTRA_NAMES if k in values]
        rows = []
        for k in NAMES + tuple(given):
            arr = _checks.finite_array(k, values[k], ndim=1)
            if arr.size != n:
                raise ValueError(f"{k} must have one value per U_red point ({n}), got {arr.size}")
            rows.append(arr)
        if not given:
            return np.vstack(rows), given
        full = dict(zip(NAMES + tuple(given), rows))
        return np.vstack([full.get(k, np.zeros(n)) for k in ALL_NAMES]), given
    arr = _checks.finite_array("values", values)
    if arr.shape not in ((8, n), (18, n)):
        raise ValueError(
            f"values must have shape (8, {n}) (H1-H4, A1-A4 at each U_red) or (18, {n}) "
            f"(ALL_NAMES), got {arr.shape}"
        )
    return arr, (list(EXTRA_NAMES) if arr.shape[0] == 18 else [])


def _signs(convention: str, n_rows: int) -> np.ndarray:
    """The signs of ``n_rows`` (8 or 18) derivatives in ``convention``, as a column."""
    signs = SIGNS[convention] + (EXTRA_SIGNS[convention] if n_rows == 18 else ())
    return np.asarray(signs, dtype=float)[:, None]


def to_scanlan(
    U_red,
    values,
    convention: str,
    reduced_velocity: str | None = None,
    *,
    interpolation: str = "pchip",
    source: str = "",
) -> FlutterDerivatives:
    """Flutter derivatives given in ``convention`` as Scanlan & Tomko's.

    Parameters
    ----------
    U_red : array_like
        Reduced velocities in the definition ``reduced_velocity``, strictly increasing.
    values : array_like, shape (8, n) or (18, n), or mapping
        H1-H4, A1-A4 in ``convention`` at ``U_red`` (an array ordered H1-H4, A1-A4, or
        all 18 in ``ALL_NAMES``' order, or a mapping from names to arrays: H1-H4, A1-A4
        and any of the lateral ones, :data:`EXTRA_SIGNS`).
    convention : {"scanlan", "airfoil", "ntnu"}
        See the module docstring.
    reduced_velocity : {"U/(fB)", "U/(omega B)", "U/(omega b)", "U/(fb)"}, optional
        Definition of ``U_red`` (``f`` in Hz, ``omega`` in rad/s, ``B`` the full width,
        ``b = B/2``); default that of the convention (:data:`DEFAULT_REDUCED_VELOCITY`).
    interpolation, source : str, optional
        Passed to :class:`FlutterDerivatives`.

    Returns
    -------
    FlutterDerivatives
        Scanlan & Tomko's convention against ``U / (f B)``.

    Raises
    ------
    ValueError
        On an unknown convention or reduced-velocity definition, a ``U_red`` that is
        not positive and strictly increasing (reported in the caller's definition),
        values of the wrong shape or length, or NaN.

    Examples
    --------
    NTNU data at ``U/(omega B) = 1`` (``U/(fB) = 2 pi``): ``H3`` and ``A1`` change sign.

    >>> from indicial.aero.conventions import to_scanlan
    >>> fd = to_scanlan([1.0, 2.0], [[-1, -2], [1, 2], [3, 4], [0, 0],
    ...                              [-1, -2], [0, 0], [1, 2], [0, 0]], "ntnu")
    >>> round(float(fd.U_red[0]), 4), float(fd.H3[0]), float(fd.A1[0])
    (6.2832, -3.0, 1.0)
    """
    convention = _convention(convention)
    reduced_velocity = _reduced_velocity(reduced_velocity, convention)
    # checked before converting, so that errors quote the caller's own numbers
    grid = _checks.increasing("U_red", U_red)
    if grid.size and grid[0] <= 0:
        raise ValueError(f"U_red must be > 0, got U_red[0] = {_checks.show(grid[0])}")
    vals, given = _values(values, grid.size)
    return FlutterDerivatives.from_array(
        grid * REDUCED_VELOCITIES[reduced_velocity],
        vals * _signs(convention, vals.shape[0]),
        given=given if vals.shape[0] == 18 else None,
        interpolation=interpolation,
        source=source,
    )


def from_scanlan(
    derivatives: FlutterDerivatives, convention: str, reduced_velocity: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Scanlan & Tomko's derivatives expressed in another convention.

    Parameters
    ----------
    derivatives : FlutterDerivatives
    convention : {"scanlan", "airfoil", "ntnu"}
    reduced_velocity : str, optional
        Definition of the returned reduced velocity; default that of the convention.

    Returns
    -------
    U_red : ndarray, shape (n,)
        Reduced velocities in the definition ``reduced_velocity``.
    values : ndarray, shape (8, n)
        H1-H4, A1-A4 in ``convention``.

    Raises
    ------
    ValueError
        On an unknown convention or reduced-velocity definition.

    Examples
    --------
    >>> import numpy as np
    >>> from indicial import flat_plate_derivatives
    >>> from indicial.aero.conventions import from_scanlan
    >>> fd = flat_plate_derivatives([4.0, 8.0])
    >>> U_red, values = from_scanlan(fd, "airfoil")
    >>> bool(np.allclose(values[0], -fd.H1)), bool(np.allclose(values[4], fd.A1))
    (True, True)
    """
    if not isinstance(derivatives, FlutterDerivatives):
        raise ValueError(
            f"derivatives must be FlutterDerivatives, got {type(derivatives).__name__}"
        )
    convention = _convention(convention)
    reduced_velocity = _reduced_velocity(reduced_velocity, convention)
    signs = np.asarray(SIGNS[convention], dtype=float)[:, None]
    return (
        derivatives.U_red / REDUCED_VELOCITIES[reduced_velocity],
        derivatives.as_array() * signs,
    )


@dataclass(frozen=True)
class QuasiSteadySlopes:
    """Estimates of the static slopes from the derivatives at one reduced velocity.

    In Scanlan & Tomko's convention quasi-steady flow gives ``H1* = K H3* = -C_L'/K``
    and ``A1* = K A3* = C_M'/K`` as ``K = 2 pi / U_red -> 0``: the two estimates of
    each slope must agree in sign (and roughly in size) if the convention is right.

    Attributes
    ----------
    U_red : float
        The reduced velocity ``U/(fB)`` of the estimate (the highest of the data).
    CL_from_H1, CL_from_H3 : float
        ``-K H1*`` and ``-K^2 H3*`` [1/rad].
    CM_from_A1, CM_from_A3 : float
        ``K A1*`` and ``K^2 A3*`` [1/rad].
    """

    U_red: float
    CL_from_H1: float
    CL_from_H3: float
    CM_from_A1: float
    CM_from_A3: float

    @property
    def consistent(self) -> bool:
        """Whether both pairs of estimates agree in sign."""
        return bool(
            np.sign(self.CL_from_H1) == np.sign(self.CL_from_H3)
            and np.sign(self.CM_from_A1) == np.sign(self.CM_from_A3)
        )


def quasi_steady_slopes(derivatives: FlutterDerivatives) -> QuasiSteadySlopes:
    """Quasi-steady slopes implied by the derivatives at their highest reduced velocity.

    A check of a data set's sign convention: see :class:`QuasiSteadySlopes`.

    Parameters
    ----------
    derivatives : FlutterDerivatives
        Scanlan & Tomko's convention.

    Returns
    -------
    QuasiSteadySlopes

    Examples
    --------
    Theodorsen's flat plate tends to ``dC_L/dalpha = 2 pi`` and, about mid-chord,
    ``dC_M/dalpha = pi/2``, slowly (``C(k) - 1 ~ k log k``): at ``U_red = 1000``

    >>> from indicial import flat_plate_derivatives
    >>> from indicial.aero.conventions import quasi_steady_slopes
    >>> qs = quasi_steady_slopes(flat_plate_derivatives([100.0, 1000.0]))
    >>> round(qs.CL_from_H1, 2), round(qs.CL_from_H3, 2), qs.consistent
    (6.25, 6.25, True)
    """
    if not isinstance(derivatives, FlutterDerivatives):
        raise ValueError(
            f"derivatives must be FlutterDerivatives, got {type(derivatives).__name__}"
        )
    i = int(np.argmax(derivatives.U_red))
    U_red = float(derivatives.U_red[i])
    K = 2 * np.pi / U_red
    return QuasiSteadySlopes(
        U_red,
        float(-K * derivatives.H1[i]),
        float(-K * K * derivatives.H3[i]),
        float(K * derivatives.A1[i]),
        float(K * K * derivatives.A3[i]),
    )


#: The paper's smoothing: third-order polynomials, second order for A2* (Sec. 5.1.1, 5.2.1).
PAPER_ORDERS = {"H1": 3, "H2": 3, "H3": 3, "H4": 3, "A1": 3, "A2": 2, "A3": 3, "A4": 3}


def smooth_polynomial(
    derivatives: FlutterDerivatives,
    orders: int | Mapping[str, int] | None = None,
    U_red=None,
) -> FlutterDerivatives:
    """Least-squares polynomials in ``U_red`` through discrete derivatives (paper Sec. 5).

    The paper interpolates measured derivatives "by means of polynomial functions, with
    a third-order polynomial approximation for all aeroelastic derivatives and a second
    order approximation chosen for A2*" before identifying the indicial coefficients.

    Parameters
    ----------
    derivatives : FlutterDerivatives
    orders : int or mapping, optional
        Polynomial order for every derivative, or per derivative name (missing names
        take 3). Default :data:`PAPER_ORDERS`.
    U_red : array_like, optional
        Increasing grid to evaluate the polynomials on; default the data's own, and it
        must lie inside the data's range (polynomials extrapolate badly).

    Returns
    -------
    FlutterDerivatives
        With cubic interpolation (the curves are smooth).

    Raises
    ------
    ValueError
        If an order is negative or not smaller than the number of points, or the grid
        leaves the data's range.

    Examples
    --------
    A cubic reproduces a cubic:

    >>> import numpy as np
    >>> from indicial import FlutterDerivatives
    >>> from indicial.aero.conventions import smooth_polynomial
    >>> x = np.linspace(1, 5, 6)
    >>> fd = FlutterDerivatives.from_array(x, np.vstack([x**3] * 8))
    >>> bool(np.allclose(smooth_polynomial(fd, orders=3).H1, x**3))
    True
    """
    if not isinstance(derivatives, FlutterDerivatives):
        raise ValueError(
            f"derivatives must be FlutterDerivatives, got {type(derivatives).__name__}"
        )
    if orders is None:
        orders = PAPER_ORDERS
    if isinstance(orders, Mapping):
        unknown = sorted(set(orders) - set(NAMES))
        if unknown:
            raise ValueError(f"orders has unknown derivatives {unknown}; valid: {', '.join(NAMES)}")
        per = {k: orders.get(k, 3) for k in NAMES}
    else:
        per = dict.fromkeys(NAMES, orders)
    n = len(derivatives)
    for k, order in per.items():
        if not isinstance(order, (int, np.integer)) or order < 0 or order >= n:
            raise ValueError(
                f"orders[{k!r}] must be an integer in [0, {n - 1}] (fewer than the {n} "
                f"points), got {order!r}"
            )
    lo, hi = derivatives.U_red_range
    grid = derivatives.U_red if U_red is None else _checks.increasing("U_red", U_red)
    if grid[0] < lo or grid[-1] > hi:
        raise ValueError(
            f"U_red must lie inside the data's range [{lo:g}, {hi:g}], got "
            f"[{grid[0]:g}, {grid[-1]:g}]"
        )
    P = np.polynomial.Polynomial
    rows = [P.fit(derivatives.U_red, getattr(derivatives, k), per[k])(grid) for k in NAMES]
    note = "smoothed with polynomials of order " + ", ".join(f"{k} {per[k]}" for k in NAMES)
    source = f"{derivatives.source}; {note}" if derivatives.source else note
    return FlutterDerivatives.from_array(grid, np.vstack(rows), interpolation="cubic", source=source)
