"""Input validation shared by the public constructors and functions.

Every check raises :class:`ValueError` whose message names the parameter, the value
that was given and what would be valid. Nothing is clipped silently, and nothing is
converted that is not already a number: ``True`` is not 1 and ``"10"`` is not 10
(:func:`finite` and the array checks refuse booleans and strings; :func:`flag` wants a
real ``True`` or ``False``).

Values that are valid but unlikely for a bridge deck or a wind-tunnel model (an air
density of 1250, a width of 375 m, a damping ratio of 0.3) are not errors: they give
a :class:`PlausibilityWarning` (:func:`plausible`), which ``warnings.simplefilter(
"ignore", indicial.PlausibilityWarning)`` silences.
"""

from __future__ import annotations

import math
import warnings

import numpy as np


class PlausibilityWarning(UserWarning):
    """A valid input outside the range of real bridge decks and wind-tunnel models.

    Issued by :func:`plausible` (e.g. an air density of 1250 kg/m^3: grams, not kg);
    silence it with ``warnings.simplefilter("ignore", indicial.PlausibilityWarning)``.
    """


#: Plausible ranges: quantity -> (lo, hi, unit, what a value outside usually means).
#: They cover full-scale decks and wind-tunnel section models alike (the paper's
#: model is B = 0.375 m, f = 8.3 Hz; a long-span deck B = 30 m, f = 0.1 Hz).
RANGES = {
    "rho": (0.5, 2.0, "kg/m^3",
            "air is about 1.2 kg/m^3 at sea level (a density in g/m^3, or the wind speed "
            "and the density swapped?)"),
    "B": (0.05, 100.0, "m", "deck widths are 0.05-100 m (a width in mm?)"),
    "frequency": (0.01, 50.0, "Hz",
                  "deck and section-model frequencies are 0.01-50 Hz (rad/s instead of Hz?)"),
    "damping": (0.0, 0.2, "-",
                "a damping ratio is a fraction: 0.3 % is 0.003 (a value in percent?)"),
    "U": (0.0, 150.0, "m/s", "wind speeds of interest are below about 150 m/s"),
}


def plausible(name: str, value: float, lo: float, hi: float, hint: str = "", *,
              unit: str = "", stacklevel: int = 3) -> bool:
    """Warn (:class:`PlausibilityWarning`) when ``value`` lies outside ``[lo, hi]``.

    Parameters
    ----------
    name : str
        The parameter, as the caller's user knows it (``"rho"``, ``"section.B"``).
    value : float
        An already validated number.
    lo, hi : float
        The plausible range.
    hint : str, optional
        What a value outside usually means, appended to the message.
    unit : str, optional
        Unit of ``value``, shown after it.
    stacklevel : int, optional
        Passed to :func:`warnings.warn`; the default points at the caller's caller
        (the user's line when the public function calls this).

    Returns
    -------
    bool
        Whether ``value`` is plausible (no warning was issued).

    Examples
    --------
    >>> import warnings
    >>> from indicial._support.checks import plausible, PlausibilityWarning
    >>> plausible("rho", 1.25, 0.5, 2.0)
    True
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     plausible("rho", 1250.0, 0.5, 2.0, "a density in g/m^3?", unit="kg/m^3")
    False
    >>> print(caught[0].message)
    rho = 1250 kg/m^3 is outside the plausible range 0.5-2 kg/m^3; a density in g/m^3?
    """
    if lo <= value <= hi:
        return True
    unit = "" if unit == "-" else unit  # a ratio: "0.3", not "0.3 -"
    shown = f"{value:g}" + (f" {unit}" if unit else "")
    span = f"{lo:g}-{hi:g}" + (f" {unit}" if unit else "")
    message = f"{name} = {shown} is outside the plausible range {span}"
    warnings.warn(message + (f"; {hint}" if hint else ""), PlausibilityWarning,
                  stacklevel=stacklevel)
    return False


def plausible_as(kind: str, name: str, value: float, *, stacklevel: int = 4) -> bool:
    """:func:`plausible` with the range of :data:`RANGES` ``[kind]``.

    Examples
    --------
    >>> from indicial._support.checks import plausible_as
    >>> plausible_as("B", "B", 0.375), plausible_as("frequency", "f_torsion", 8.3)
    (True, True)
    """
    lo, hi, unit, hint = RANGES[kind]
    return plausible(name, value, lo, hi, hint, unit=unit, stacklevel=stacklevel)


def air_density(name: str, value, *, stacklevel: int = 4) -> float:
    """An air density [kg/m^3]: a finite number > 0, with a warning outside 0.5-2.

    Examples
    --------
    >>> from indicial._support.checks import air_density
    >>> air_density("rho", 1.25)
    1.25
    """
    x = positive(name, value)
    plausible_as("rho", name, x, stacklevel=stacklevel + 1)
    return x


def show(value) -> str:
    """``repr`` of a value, with NumPy scalars shown as plain Python numbers."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def _is_complex(value) -> bool:
    """Whether ``value`` is a complex number or holds complex numbers.

    ``float()`` and ``np.asarray(..., dtype=float)`` would drop the imaginary part of a
    NumPy complex with only a ComplexWarning; callers reject such values instead.
    """
    if isinstance(value, (complex, np.complexfloating)):
        return True
    dtype = getattr(value, "dtype", None)
    return dtype is not None and np.issubdtype(dtype, np.complexfloating)


def _not_a_number(value) -> str | None:
    """Why ``value`` is refused as a number although ``float()`` takes it, else None."""
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if isinstance(value, (str, bytes, np.str_, np.bytes_)):
        return "a string"
    return None


def finite(name: str, value) -> float:
    """Return ``value`` as a float after checking that it is a finite number.

    Booleans and strings are refused (``float(True)`` is 1.0, ``float("10")`` 10.0):
    a number must be given as a number.

    Examples
    --------
    >>> from indicial._support.checks import finite
    >>> finite("U", "10")
    Traceback (most recent call last):
    ...
    ValueError: U must be a real number, got a string '10'
    """
    if _is_complex(value):
        raise ValueError(f"{name} must be a real number, got the complex {show(value)}")
    why = _not_a_number(value)
    if why is not None:
        raise ValueError(f"{name} must be a real number, got {why} {show(value)}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {show(value)}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {show(value)}")
    return x


def positive(name: str, value) -> float:
    """A finite number > 0."""
    x = finite(name, value)
    if x <= 0.0:
        raise ValueError(f"{name} must be > 0, got {show(value)}")
    return x


def non_negative(name: str, value) -> float:
    """A finite number >= 0."""
    x = finite(name, value)
    if x < 0.0:
        raise ValueError(f"{name} must be >= 0, got {show(value)}")
    return x


def in_range(name: str, value, lo: float, hi: float, *, hi_open: bool = False) -> float:
    """A finite number in ``[lo, hi]`` (or ``[lo, hi)`` with ``hi_open``)."""
    x = finite(name, value)
    if x < lo or x > hi or (hi_open and x == hi):
        bracket = ")" if hi_open else "]"
        raise ValueError(f"{name} must lie in [{lo:g}, {hi:g}{bracket}, got {show(value)}")
    return x


def real_array(name: str, values) -> np.ndarray:
    """``values`` as a float array; complex values are refused, not truncated."""
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.dtype.kind in "bUS":
        what = "booleans" if arr.dtype.kind == "b" else "strings"
        shown = repr(values)
        shown = shown if len(shown) <= 60 else f"of dtype {arr.dtype}, shape {arr.shape}"
        raise ValueError(f"{name} must be an array of real numbers, got {what} {shown}")
    if arr is not None and _is_complex(arr):
        # np.asarray(..., dtype=float) would drop the imaginary part with a mere warning
        nonzero = np.argwhere(arr.imag != 0)
        if nonzero.size:
            at = tuple(int(i) for i in nonzero[0])
            detail = f"{show(arr[at])} at index {at}"
        else:
            detail = f"dtype {arr.dtype}, imaginary parts 0; pass .real to drop them"
        raise ValueError(f"{name} must be real, got a complex array ({detail})")
    try:
        return np.asarray(values if arr is None else arr, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {values!r}") from None


def finite_array(name: str, values, *, ndim: int | None = None) -> np.ndarray:
    """A float array with no NaN or inf (and no complex values)."""
    arr = real_array(name, values)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        where = np.argwhere(bad)[0]
        raise ValueError(
            f"{name} must be finite everywhere, got {show(arr[tuple(where)])} at index {tuple(int(i) for i in where)}"
        )
    return arr


def _bound_array(name: str, values, bad, valid: str) -> np.ndarray:
    arr = finite_array(name, values)
    wrong = bad(arr)
    if wrong.any():
        where = tuple(int(i) for i in np.argwhere(wrong)[0])
        at = f" at index {where}" if arr.ndim else ""
        raise ValueError(f"{name} must be {valid}, got {show(arr[where])}{at}")
    return arr


def positive_array(name: str, values) -> np.ndarray:
    """A float array (any shape) of finite numbers > 0."""
    return _bound_array(name, values, lambda a: a <= 0.0, "> 0")


def non_negative_array(name: str, values) -> np.ndarray:
    """A float array (any shape) of finite numbers >= 0."""
    return _bound_array(name, values, lambda a: a < 0.0, ">= 0")


def increasing(name: str, values) -> np.ndarray:
    """A 1-D finite array, strictly increasing."""
    arr = finite_array(name, values, ndim=1)
    steps = np.diff(arr)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise ValueError(
            f"{name} must be strictly increasing, but {name}[{i}] = {show(arr[i])} "
            f"is followed by {show(arr[i + 1])}"
        )
    return arr


def flag(name: str, value) -> bool:
    """A truth value given as ``True`` or ``False`` (or a NumPy bool), nothing else.

    ``"no"``, ``0`` or ``None`` would be taken for true or false by ``if value:``;
    they are refused.

    Examples
    --------
    >>> from indicial._support.checks import flag
    >>> flag("extrapolate", True)
    True
    >>> flag("extrapolate", "no")
    Traceback (most recent call last):
    ...
    ValueError: extrapolate must be True or False, got 'no'
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {show(value)}")
    return bool(value)


def choice(name: str, value, options) -> str:
    """One of a fixed set of strings."""
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; got {show(value)}")
    return value


def integer(name: str, value, *, minimum: int | None = None) -> int:
    """An integer (a float with an integral value is accepted), optionally >= minimum."""
    if _not_a_number(value) is not None or _is_complex(value):
        raise ValueError(f"{name} must be an integer, got {show(value)}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an integer, got {show(value)}") from None
    if not math.isfinite(x) or x != int(x):
        raise ValueError(f"{name} must be an integer, got {show(value)}")
    n = int(x)
    if minimum is not None and n < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {show(value)}")
    return n


class AccuracyWarning(UserWarning):
    """A result whose own error estimate is larger than its method can vouch for.

    Issued where a number is computed but cannot be trusted as it stands (a step too
    coarse for the modes, a frequency grid that has not converged, an onset outside the
    measured data); the message names the estimate and what would make it reliable.
    """


class AtRestWarning(UserWarning):
    """A run that starts at rest with no external forces: its response is zero."""


def at_rest(x0, forces=None, *, what: str = "x0", stacklevel: int = 3) -> bool:
    """Warn (:class:`AtRestWarning`) when a run can only stay at rest.

    A linear system released from ``x0 = 0`` with no external forces (or forces that
    are zero everywhere) stays at zero: the run would be a file of zeros.

    Returns
    -------
    bool
        Whether the run is at rest (the warning was issued).

    Examples
    --------
    >>> import warnings
    >>> from indicial._support.checks import at_rest
    >>> at_rest((0.0, 0.01, 0.0, 0.0))
    False
    """
    state = np.asarray(x0, dtype=float)
    if np.any(state != 0.0):
        return False
    if forces is not None and np.any(np.asarray(forces) != 0.0):
        return False
    warnings.warn(f"{what} is zero and there are no external forces: the section stays at "
                  f"rest and every output is zero (give an initial displacement)",
                  AtRestWarning, stacklevel=stacklevel)
    return True
