"""Static force coefficients of a deck section and the quasi-steady load matrix of gusts.

With the gusts ``u`` (along-wind, downwind) and ``w`` (vertical, **upwards**: it raises
the angle of attack by ``w / V``), the quasi-steady, linearised forces per unit length in
the library's sense (drag downwind, lift up, moment nose-up; Davenport 1962, Scanlan
1978) are ``[F_D, F_L, M] = (rho V B / 2) A [u, w]`` with the load matrix
:meth:`StaticCoefficients.matrix`

.. math::

    A = \\begin{bmatrix} 2 (D/B) C_D & (D/B) C_D' - C_L \\\\
                     2 C_L & C_L' + (D/B) C_D \\\\
                     2 B C_M & B C_M' \\end{bmatrix},

``C_D`` on the depth ``D``, ``C_L`` on ``B``, ``C_M`` on ``B^2`` (nose-up), slopes per
radian (:mod:`indicial.wind.buffeting` applies the admittance and integrates on the span).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._support import checks as _checks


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

    >>> from indicial.aero.static import StaticCoefficients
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
