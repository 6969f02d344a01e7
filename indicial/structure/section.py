"""The 2-DoF deck section: heave and torsion on springs and dampers.

Conventions (paper Sec. 2; the conventions page of the docs): heave ``y`` positive
**downwards**, torsion ``alpha`` positive nose-up (it increases the angle of attack).
The equations of motion per unit length are

.. math::

    M \\ddot q + C \\dot q + K q = \\begin{bmatrix} -F_L \\\\ M_\\alpha \\end{bmatrix},
    \\qquad q = (y, \\alpha),

with the lift ``F_L`` positive upwards and the moment positive nose-up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._support import checks as _checks


@dataclass(frozen=True)
class Section:
    """A rigid deck section with one heave and one torsion degree of freedom.

    Parameters
    ----------
    m : float
        Mass per unit length [kg/m].
    I : float
        Mass moment of inertia per unit length about the elastic axis [kg m^2/m].
    f_heave, f_torsion : float
        Uncoupled natural frequencies in still air, ``sqrt(k_y/m)/(2 pi)`` and
        ``sqrt(k_alpha/I)/(2 pi)`` [Hz].
    zeta_heave, zeta_torsion : float
        Structural damping ratios [-], in ``[0, 1)``.
    B : float
        Deck width (chord) [m]; the half-chord is ``b = B/2``.
    a : float, optional
        Position of the elastic axis aft of mid-chord, in half-chords (Theodorsen's
        ``a``), in ``[-1, 1]``. Default 0: the paper's symmetric section.
    x_alpha : float, optional
        Position of the centre of mass aft of the elastic axis, in half-chords
        (static unbalance), in ``[-1, 1]``. Default 0.

    Warns
    -----
    PlausibilityWarning
        For a width, frequency or damping ratio outside the range of real decks and
        wind-tunnel models (a width in mm, a frequency in rad/s, a damping ratio in
        percent).

    Raises
    ------
    ValueError
        If a mass, inertia, frequency or width is not a finite positive number, a
        damping ratio is outside ``[0, 1)``, ``a`` or ``x_alpha`` is outside
        ``[-1, 1]``, or the mass matrix is not positive definite
        (``I <= m (x_alpha b)^2``).

    Examples
    --------
    The streamlined section of the paper's Table 1:

    >>> from indicial import Section
    >>> s = Section(m=3.810, I=0.037, f_heave=5.87, f_torsion=8.30,
    ...             zeta_heave=0.0018, zeta_torsion=0.0028, B=0.375)
    >>> round(s.k_heave, 1), round(s.b, 4)
    (5182.9, 0.1875)
    """

    m: float
    I: float  # noqa: E741 - the paper's symbol
    f_heave: float
    f_torsion: float
    zeta_heave: float
    zeta_torsion: float
    B: float
    a: float = 0.0
    x_alpha: float = 0.0
    _matrices: tuple = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self):
        checked = {
            "m": _checks.positive("m", self.m),
            "I": _checks.positive("I", self.I),
            "f_heave": _checks.positive("f_heave", self.f_heave),
            "f_torsion": _checks.positive("f_torsion", self.f_torsion),
            "zeta_heave": _checks.in_range("zeta_heave", self.zeta_heave, 0.0, 1.0, hi_open=True),
            "zeta_torsion": _checks.in_range(
                "zeta_torsion", self.zeta_torsion, 0.0, 1.0, hi_open=True
            ),
            "B": _checks.positive("B", self.B),
            "a": _checks.in_range("a", self.a, -1.0, 1.0),
            "x_alpha": _checks.in_range("x_alpha", self.x_alpha, -1.0, 1.0),
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        _plausible_section(self, ("f_heave", "f_torsion"), ("zeta_heave", "zeta_torsion"))
        S = self.m * self.x_alpha * self.b
        if self.I * self.m - S * S <= 0.0:
            raise ValueError(
                f"the mass matrix [[m, m x_alpha b], [m x_alpha b, I]] must be positive "
                f"definite: need I > m (x_alpha b)^2 = {S * S / self.m:.6g}, got I = {self.I!r} "
                f"with x_alpha = {self.x_alpha!r}"
            )
        M = np.array([[self.m, S], [S, self.I]])
        with np.errstate(over="ignore"):
            omega = 2 * np.pi * np.array([self.f_heave, self.f_torsion])
            k = np.array([self.m, self.I]) * omega**2
        for name, kk in zip(("f_heave", "f_torsion"), k):
            value = getattr(self, name)
            if not np.isfinite(kk):
                raise ValueError(
                    f"{name} = {value!r} Hz makes the stiffness overflow (m (2 pi f)^2 = inf); "
                    f"a deck frequency is 0.01-50 Hz"
                )
        C = np.diag([self.c_heave, self.c_torsion])
        K = np.diag([self.k_heave, self.k_torsion])
        for arr in (M, C, K):
            arr.setflags(write=False)
        object.__setattr__(self, "_matrices", (M, C, K))

    @property
    def b(self) -> float:
        """Half-chord ``B/2`` [m]."""
        return 0.5 * self.B

    @property
    def omega_heave(self) -> float:
        """Heave circular frequency [rad/s]."""
        return 2.0 * np.pi * self.f_heave

    @property
    def omega_torsion(self) -> float:
        """Torsion circular frequency [rad/s]."""
        return 2.0 * np.pi * self.f_torsion

    @property
    def k_heave(self) -> float:
        """Heave stiffness ``m omega_y^2`` [N/m per m]."""
        return self.m * self.omega_heave**2

    @property
    def k_torsion(self) -> float:
        """Torsional stiffness ``I omega_alpha^2`` [N m/rad per m]."""
        return self.I * self.omega_torsion**2

    @property
    def c_heave(self) -> float:
        """Heave damping ``2 m omega_y zeta_y`` [N s/m per m]."""
        return 2.0 * self.m * self.omega_heave * self.zeta_heave

    @property
    def c_torsion(self) -> float:
        """Torsional damping ``2 I omega_alpha zeta_alpha`` [N m s/rad per m]."""
        return 2.0 * self.I * self.omega_torsion * self.zeta_torsion

    @property
    def mass_matrix(self) -> np.ndarray:
        """Structural mass matrix on ``(y, alpha)``, coupled by the static unbalance."""
        return self._matrices[0]

    @property
    def damping_matrix(self) -> np.ndarray:
        """Structural damping matrix on ``(y, alpha)``."""
        return self._matrices[1]

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """Structural stiffness matrix on ``(y, alpha)``."""
        return self._matrices[2]

    def reduced_velocity(self, U: float, f: float | None = None) -> float:
        """``U / (f B)`` with ``f`` the torsion frequency unless given [-].

        Raises
        ------
        ValueError
            If ``U`` is negative or ``f`` is not > 0 (or either is not finite).
        """
        U = _checks.non_negative("U", U)
        f = self.f_torsion if f is None else _checks.positive("f", f)
        return U / (f * self.B)


def _plausible_section(section, frequencies, dampings, stacklevel: int = 5) -> None:
    """Warn for a width, frequencies and damping ratios unlike real decks and models."""
    _checks.plausible_as("B", "B", section.B, stacklevel=stacklevel)
    for name in frequencies:
        _checks.plausible_as("frequency", name, getattr(section, name), stacklevel=stacklevel)
    for name in dampings:
        _checks.plausible_as("damping", name, getattr(section, name), stacklevel=stacklevel)


def invert_mass(mass: np.ndarray) -> np.ndarray:
    """Inverse of a mass matrix that includes the aerodynamic added mass.

    Raises
    ------
    ValueError
        If it is singular (added-mass coefficients that cancel the structure's mass).
    """
    try:
        return np.linalg.inv(mass)
    except np.linalg.LinAlgError:
        raise ValueError(
            "the mass matrix plus the aerodynamic added mass is singular; check the "
            "model's rate (added-mass) coefficients"
        ) from None
