"""Aerodynamic admittance: how much of a gust's quasi-steady force reaches the deck.

The admittance ``chi`` multiplies the force **amplitude** (it enters the PSD squared):

* ``"none"``: ``chi = 1`` (quasi-steady);
* ``"davenport"``: ``chi(x) = 2 (7x - 1 + e^{-7x}) / (7x)^2``, ``x = f B / V`` (the
  IABSE TG3.1 benchmark's choice, the same for every entry);
* ``"sears"``: Sears' function ``S(k) = [J0(k) - i J1(k)] C(k) + i J1(k)``,
  ``k = 2 pi f b / V`` (thin airfoil, gust referred to mid-chord);
* an :class:`~indicial.IndicialFunction` ``Psi`` (e.g. :func:`~indicial.kuessner`):
  the forces are ``Psi * d(gust)`` in ``s = V t / b``, i.e. lag states
  ``dz/dt = (V/b)(gust/V - b_i z)`` like the self-excited forces; ``chi(k) =
  Psi.transfer(k)``.

References
----------
A.G. Davenport, "Buffeting of a suspension bridge by storm winds", J. Struct. Div. ASCE
88 (1962) 233-268. W.R. Sears, "Some aspects of non-stationary airfoil theory and its
practical application", J. Aeronaut. Sci. 8 (1941) 104-108.
"""

from __future__ import annotations

import numpy as np

from .._support import checks as _checks
from ..aero.functions import IndicialFunction, theodorsen
from .turbulence import fit_filter, reduced_spectrum

ADMITTANCES = ("none", "davenport", "sears")
#: Shaping-filter fits shared by every model with the same target (:func:`_gust_filter`),
#: oldest dropped first beyond 64.
_FITS: dict = {}


def davenport_admittance(x) -> np.ndarray:
    """Davenport's admittance ``chi(x) = 2 (7x - 1 + exp(-7x)) / (7x)^2``, ``x = f B / V``.

    It multiplies the force amplitude (the benchmark's use); ``chi(0) = 1``.

    Examples
    --------
    >>> from indicial.wind.admittance import davenport_admittance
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
    >>> from indicial.wind.admittance import sears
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


def _gust_filter(comp: str, turbulence_kind: str, kind: str, B: float, L: float, band_n,
                 tol: float, max_order: int):
    """Filter of the gust spectrum times ``|chi|^2`` in reduced frequency ``n = f L / V``.

    ``comp`` is ``"u"`` or ``"w"``, ``B`` the deck width and ``L`` the gust's length
    scale [m]; ``kind`` is ``"none"``, ``"davenport"`` or ``"sears"``: an indicial
    admittance is not in the filter (it is cascaded as lag states,
    :func:`_cascade_indicial`). The target depends on ``B / L`` and the other arguments
    only, so models that share them share the fit
    (:func:`~indicial.wind.turbulence.fit_filter`): it is cached for the process.
    """
    key = (comp, turbulence_kind, kind, float(B / L), band_n, float(tol), int(max_order))
    if key in _FITS:
        return _FITS[key]

    def target(n):
        val = reduced_spectrum(n, comp, turbulence_kind)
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
