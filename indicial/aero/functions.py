"""Indicial functions and the classic functions of thin-airfoil theory.

An indicial function is the response of a force to a unit step of one input, in
dimensionless time ``s = U t / b`` (``b`` the half-chord):

.. math:: \\Phi(s) = a_0 - \\sum_i a_i e^{-b_i s}.

Each exponential group is one first-order lag, hence one aerodynamic state in
:func:`indicial.state_space`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks

#: Decay rates ``b_i`` an indicial function may have [-, per half-chord of travel]:
#: where the state space, whose lag roots ``-b_i U / (B/2)`` share one eigenvalue
#: problem with the structure's ``i omega``, still resolves the structural roots.
#: Measured on the streamlined section (B/D = 12.5 model with two of its groups at
#: ``b``): the state-space onset equals the p-k onset for ``b`` from 1e-12 to 1e11 (the
#: quasi-steady terms written as lags of tests/test_flutter.py); from 3e11 the lag roots
#: (about 1e13 1/s) bury the flutter root's growth in round-off, and at 1e-20 a lag
#: root within round-off of 0 comes out unstable (a divergence at 0.1-0.9 m/s). Either
#: way the group means nothing for a deck, whose reduced frequencies ``omega (B/2) / U``
#: are about 0.003-30: a faster one has decayed at once (leave it out: its transfer
#: ``a_i ik / (b_i + ik)`` is 0), a slower one never decays (a constant).
DECAY_RATE_RANGE = (1e-10, 1e11)


@dataclass(frozen=True)
class IndicialFunction:
    """``Phi(s) = a0 - sum_i a_i exp(-b_i s)`` in dimensionless time ``s = U t / b``.

    Parameters
    ----------
    terms : sequence of (a_i, b_i)
        The exponential groups; ``a_i`` any sign, ``b_i`` (a memory that fades) in
        ``[1e-10, 1e11]`` (:data:`DECAY_RATE_RANGE`: beyond, the state space cannot
        resolve the lag root against the structure's roots, and the group is
        instantaneous or never decays against the reduced frequencies of any deck).
        An empty sequence gives the quasi-steady function ``Phi = a0``.
    a0 : float, optional
        The asymptotic (quasi-steady) value, 1 in all of the paper's tables.

    Raises
    ------
    ValueError
        If a coefficient is not finite, a ``b_i`` is outside ``[1e-10, 1e11]``, or a term
        is not a pair.

    Examples
    --------
    R.T. Jones' approximation of Wagner's function:

    >>> from indicial import IndicialFunction
    >>> phi = IndicialFunction([(0.165, 0.0455), (0.335, 0.3)])
    >>> round(float(phi(0.0)), 3), round(float(phi(1e9)), 3)
    (0.5, 1.0)
    """

    terms: tuple[tuple[float, float], ...]
    a0: float = 1.0

    def __post_init__(self):
        clean = []
        for i, term in enumerate(self.terms):
            try:
                a, b = term
            except (TypeError, ValueError):
                raise ValueError(
                    f"terms[{i}] must be a pair (a_i, b_i), got {term!r}"
                ) from None
            a = _checks.finite(f"terms[{i}] a_{i + 1}", a)
            b = _checks.finite(f"terms[{i}] b_{i + 1}", b)
            if b <= 0.0:
                raise ValueError(
                    f"terms[{i}] b_{i + 1} must be > 0 (a memory that fades), got {b!r}"
                )
            lo, hi = DECAY_RATE_RANGE
            if not lo <= b <= hi:
                raise ValueError(
                    f"terms[{i}] b_{i + 1} must lie in [{lo:g}, {hi:g}], got {b!r}: beyond, "
                    f"the state space's lag root -b U/(B/2) is lost in round-off against "
                    f"the structure's frequencies; for a deck (reduced frequencies "
                    f"0.003-30) a faster group has decayed at once (leave it out) and a "
                    f"slower one never decays (a constant)"
                )
            clean.append((a, b))
        object.__setattr__(self, "terms", tuple(clean))
        object.__setattr__(self, "a0", _checks.finite("a0", self.a0))

    @property
    def a(self) -> np.ndarray:
        """The amplitudes ``a_i``."""
        return np.array([t[0] for t in self.terms], dtype=float)

    @property
    def b(self) -> np.ndarray:
        """The decay rates ``b_i`` (per unit of ``s``)."""
        return np.array([t[1] for t in self.terms], dtype=float)

    @property
    def n_groups(self) -> int:
        """Number of exponential groups (aerodynamic states)."""
        return len(self.terms)

    @property
    def initial(self) -> float:
        """``Phi(0) = a0 - sum a_i``: the instantaneous response to a step."""
        return self.a0 - float(np.sum(self.a))

    def __call__(self, s):
        """Evaluate ``Phi(s)``; ``s`` a scalar or an array of dimensionless times ``>= 0``.

        Raises
        ------
        ValueError
            If an ``s`` is negative (before the step) or not finite.
        """
        s = _checks.non_negative_array("s", s)
        out = np.full(s.shape, self.a0)
        for a, b in self.terms:
            out = out - a * np.exp(-b * s)
        return out

    def derivative(self, s):
        """``dPhi/ds = sum_i a_i b_i exp(-b_i s)``, the kernel of the convolution.

        Raises
        ------
        ValueError
            If an ``s`` is negative (before the step) or not finite.
        """
        s = _checks.non_negative_array("s", s)
        out = np.zeros(s.shape)
        for a, b in self.terms:
            out = out + a * b * np.exp(-b * s)
        return out

    def transfer(self, k):
        """Harmonic transfer function at half-chord reduced frequency ``k = omega b / U``.

        For an input ``u = exp(i k s)`` the steady-state response of the Duhamel
        integral ``int Phi(s - sigma) du(sigma)`` is ``transfer(k) * u`` with

        .. math:: \\hat\\Phi(k) = a_0 - \\sum_i a_i \\frac{i k}{b_i + i k}.

        Its real and imaginary parts are the brackets of the paper's Eq. 12-13.

        Raises
        ------
        ValueError
            If a ``k`` is negative or not finite.
        """
        k = _checks.non_negative_array("k", k)
        out = np.full(k.shape, self.a0, dtype=complex)
        for a, b in self.terms:
            out = out - a * (1j * k) / (b + 1j * k)
        return out


def wagner() -> IndicialFunction:
    """Wagner's function in R.T. Jones' (1940) two-exponential approximation.

    ``Phi(s) = 1 - 0.165 exp(-0.0455 s) - 0.335 exp(-0.3 s)``.

    References
    ----------
    R.T. Jones, "The unsteady lift of a wing of finite aspect ratio", NACA Report 681
    (1940).

    Examples
    --------
    Its harmonic transfer function is Jones' rational ``C(k)``:

    >>> from indicial import theodorsen, wagner
    >>> bool(abs(wagner().transfer(0.5) - theodorsen(0.5, approximation="jones")) < 1e-15)
    True
    """
    return IndicialFunction(((0.165, 0.0455), (0.335, 0.3)))


def kuessner() -> IndicialFunction:
    """Kuessner's function (lift on entering a sharp-edged gust), Sears-Sparks approximation.

    ``Psi(s) = 1 - 0.5 exp(-0.13 s) - 0.5 exp(-s)``, ``s = U t / b`` counted from the
    moment the leading edge enters the gust. The input is the gust's angle of attack
    ``w_g / U``; it serves buffeting analyses.

    References
    ----------
    W.R. Sears, B.O. Sparks, "On the reaction of an elastic wing to vertical gusts",
    Journal of the Aeronautical Sciences 9(2) (1941) 64-67.
    R.L. Bisplinghoff, H. Ashley, R.L. Halfman, *Aeroelasticity*, Addison-Wesley (1955),
    Sec. 5-7.

    Examples
    --------
    >>> from indicial import kuessner
    >>> psi = kuessner()
    >>> float(psi(0.0)), round(float(psi(10.0)), 4)
    (0.0, 0.8637)
    """
    return IndicialFunction(((0.5, 0.13), (0.5, 1.0)))


#: R.T. Jones' rational approximation of C(k): 1 - sum a_i ik / (b_i + ik).
_JONES = ((0.165, 0.0455), (0.335, 0.3))
APPROXIMATIONS = ("exact", "jones")
#: Below this ``k`` the exact ``C(k)`` is 1 to double precision (and Hankel overflows).
_K_TINY = 1e-300
_K_HUGE = 1e12


def theodorsen(k, approximation: str = "exact"):
    """Theodorsen's circulation function ``C(k) = F(k) + i G(k)``.

    .. math:: C(k) = \\frac{H_1^{(2)}(k)}{H_1^{(2)}(k) + i H_0^{(2)}(k)}

    or R.T. Jones' rational approximation, the harmonic transfer function of his
    two-exponential Wagner function (:func:`wagner`):

    .. math:: C(k) \\approx 1 - 0.165 \\frac{ik}{0.0455 + ik} - 0.335 \\frac{ik}{0.3 + ik}.

    Parameters
    ----------
    k : float or array_like
        Half-chord reduced frequency ``omega b / U`` [-], ``>= 0``; ``C(0) = 1``, and
        ``C(k) = 1`` for ``k <= 1e-300``, where it equals 1 to double precision.
    approximation : {"exact", "jones"}, optional
        The Hankel-function form (default) or Jones' rational function.

    Returns
    -------
    complex or ndarray of complex

    Raises
    ------
    ValueError
        If ``k`` is negative or not finite, or ``approximation`` is unknown.

    References
    ----------
    T. Theodorsen, "General theory of aerodynamic instability and the mechanism of
    flutter", NACA Report 496 (1935).
    R.T. Jones, "The unsteady lift of a wing of finite aspect ratio", NACA Report 681
    (1940).

    Examples
    --------
    >>> from indicial import theodorsen
    >>> c = theodorsen(0.5)
    >>> round(c.real, 4), round(c.imag, 4)
    (0.5979, -0.1507)
    >>> c = theodorsen(0.5, approximation="jones")
    >>> round(c.real, 4), round(c.imag, 4)
    (0.59, -0.1627)
    """
    from scipy.special import hankel2

    _checks.choice("approximation", approximation, APPROXIMATIONS)
    arr = _checks.finite_array("k", k)
    if (arr < 0).any():
        raise ValueError(f"k must be >= 0, got {_checks.show(arr[arr < 0].flat[0])}")
    if approximation == "jones":
        ik = 1j * arr
        out = 1.0 - sum(a * ik / (b + ik) for a, b in _JONES)
        return complex(out) if out.ndim == 0 else out
    out = np.ones(arr.shape, dtype=complex)
    # Below ~2e-305 scipy's Hankel functions overflow to NaN; C(k) - 1 = O(k log k) is
    # then far below double precision, so C = 1 exactly there.
    pos = (arr > _K_TINY) & (arr <= _K_HUGE)
    kp = arr[pos]
    h1 = hankel2(1, kp)
    h0 = hankel2(0, kp)
    out[pos] = h1 / (h1 + 1j * h0)
    # Above ~1e16 they are NaN too; there C = 1/2 - i/(8k) to O(1/k^2), far below
    # double precision (the Hankel asymptotics; 1.25e-9 off at k = 1e8 already).
    big = arr > _K_HUGE
    out[big] = 0.5 - 1j / (8.0 * arr[big])
    return complex(out[()]) if out.ndim == 0 else out
