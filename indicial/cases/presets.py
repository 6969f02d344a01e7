"""The paper's sections, indicial models and published flutter results.

All numbers are typed in from M. Costa, C. Borri, "Application of indicial functions
in bridge deck aeroelasticity", J. Wind Eng. Ind. Aerodyn. 94 (2006) 859-881,
doi:10.1016/j.jweia.2006.06.004, with these corrections (the documentation's conventions page lists them all):

* Table 5 prints ``B (m) 0.10`` in its first row; that is the half-chord, ``B = 0.20 m``.
* Tables 2, 6 and 8 write ``Phi_Lx, Phi_Lz, Phi_Mx, Phi_Mz`` for the torsion functions
  ``Phi_La, Phi_Ma``; Tables 3, 7, 9 give the slopes per radian.
* The paper does not print the air density; ``RHO = 1.25 kg/m^3`` reproduces its tables.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..aero.functions import IndicialFunction
from ..aero.loads import IndicialModel
from ..structure.section import Section

#: Air density that reproduces the paper's Tables 4 and 10 [kg/m^3] (model.md).
RHO = 1.25

#: Table 1: rectangular section B/D = 12.5 ("streamlined").
STREAMLINED_SECTION = Section(
    m=3.810, I=0.037, f_heave=5.87, f_torsion=8.30,
    zeta_heave=0.0018, zeta_torsion=0.0028, B=0.375,
)

#: Table 5: rectangular section B/D = 5 ("bluff"); B = 2 b = 0.20 m.
BLUFF_SECTION = Section(
    m=3.157, I=0.010, f_heave=3.90, f_torsion=7.70,
    zeta_heave=0.0016, zeta_torsion=0.0055, B=0.20,
)

#: Tables 2-3: B/D = 12.5, one exponential group per function.
STREAMLINED_MODEL = IndicialModel(
    CL_slope=6.48,
    CM_slope=1.04,
    lift_heave=IndicialFunction([(0.9711, 2.146)]),
    lift_torsion=IndicialFunction([(1.0218, 0.6636)]),
    moment_heave=IndicialFunction([(0.2022, 19.6084)]),
    moment_torsion=IndicialFunction([(0.9541, 2.0731)]),
    name="B/D = 12.5, Tables 2-3",
)

#: Tables 6-7: B/D = 5, one exponential group per function.
BLUFF_MODEL_1 = IndicialModel(
    CL_slope=7.84,
    CM_slope=-1.26,
    lift_heave=IndicialFunction([(1.0147, 0.7437)]),
    lift_torsion=IndicialFunction([(0.9589, 0.5770)]),
    moment_heave=IndicialFunction([(1.6047, 0.1723)]),
    moment_torsion=IndicialFunction([(1.6732, 0.1445)]),
    name="B/D = 5, Tables 6-7 (one group)",
)

#: Tables 8-9: B/D = 5, one group for lift, two groups for moment.
BLUFF_MODEL_2 = IndicialModel(
    CL_slope=7.84,
    CM_slope=-0.74,
    lift_heave=IndicialFunction([(1.0147, 0.7437)]),
    lift_torsion=IndicialFunction([(0.9589, 0.5770)]),
    moment_heave=IndicialFunction([(4.5639, 0.3838), (-3.4781, 1.7768)]),
    moment_torsion=IndicialFunction([(6.6924, 0.3688), (-5.6613, 0.8585)]),
    name="B/D = 5, Tables 8-9 (two groups for moment)",
)


@dataclass(frozen=True)
class Case:
    """A section with a load model, as the paper pairs them."""

    key: str
    section: Section
    model: IndicialModel
    description: str


#: The paper's three section-model pairs, by key.
CASES = {
    "streamlined": Case(
        "streamlined", STREAMLINED_SECTION, STREAMLINED_MODEL,
        "B/D = 12.5, Table 1 with Tables 2-3",
    ),
    "bluff-1": Case(
        "bluff-1", BLUFF_SECTION, BLUFF_MODEL_1, "B/D = 5, Table 5 with Tables 6-7"
    ),
    "bluff-2": Case(
        "bluff-2", BLUFF_SECTION, BLUFF_MODEL_2, "B/D = 5, Table 5 with Tables 8-9"
    ),
}


@dataclass(frozen=True)
class PublishedRow:
    """One row of the paper's Table 4 or 10."""

    table: int
    row: str
    method: str
    U: float  # [m/s]
    f: float  # [Hz]
    U_red: float  # U / (f B)


#: Table 4: comparison of flutter analyses, B/D = 12.5.
TABLE_4 = (
    PublishedRow(4, "a", "Eigenvalue analysis (Theodorsen)", 19.90, 6.84, 7.76),
    PublishedRow(4, "b", "Eigenvalue analysis (measured derivatives)", 17.42, 7.04, 6.60),
    PublishedRow(4, "c", "Indicial function model", 15.35, 7.32, 5.43),
    PublishedRow(4, "d", "Wind tunnel tests", 15.54, 7.37, 5.75),
)

#: Table 10: comparison of flutter analyses, B/D = 5.
TABLE_10 = (
    PublishedRow(10, "a", "Eigenvalue analysis (Theodorsen)", 20.32, 5.19, 19.59),
    PublishedRow(10, "b", "Eigenvalue analysis (measured derivatives)", 6.65, 7.18, 4.63),
    PublishedRow(10, "c", "Indicial function model (1 group)", 5.35, 7.59, 4.06),
    PublishedRow(10, "d", "Indicial function model (2 groups)", 7.20, 7.36, 5.30),
    PublishedRow(10, "e", "Wind tunnel tests", 6.90, 7.34, 5.06),
)
