"""Identification that serves the flutter onset, on real wind-tunnel data (issue 11).

The Langenuen deck (NTNU wind tunnel, ``../shared/data/langenuen-ntnu``; skipped where
the folder is absent), fitted for the heavy full-scale section of issue 11. The
reference every fit is judged by is p-k on the measured derivatives themselves
(:func:`indicial.eigen_flutter`, a second, independent method), searched over 80-400
m/s as in the issue. The all-series sweep is ``benchmarks/bench_identify.py``.
"""

from __future__ import annotations

import pytest

from indicial import Section, eigen_flutter
from indicial.aero.conventions import to_scanlan
from indicial.identify.paper import fit_indicial
from indicial.identify.selection import compare_groups

from .conftest import ntnu_series

RHO = 1.25  # kg/m^3, issue 11
#: issue 11's heavy section (B = 31 m): flutter at U/(fB) = 11-24, inside the data
HEAVY = Section(m=90960.0, I=9.88e6, f_heave=0.1, f_torsion=0.278, zeta_heave=0.003,
                zeta_torsion=0.003, B=31.0)
U_RANGE = (80.0, 400.0)  # m/s, issue 11


def series(shared_data, campaign, height, block):
    V, values, _ = ntnu_series(shared_data, campaign, height, block)
    return to_scanlan(V, values, "ntnu", source=f"Langenuen {campaign} {height} mm {block}")


@pytest.mark.parametrize(
    "campaign, height, block",
    [
        # one group misses p-k on the data by 27 % here (measured, benchmark): the
        # tallest girder, flutter at the bottom of the data
        ("LN20", 7000, 1),
        # the derivatives alone, two groups: 7.4 % off (measured, benchmark)
        ("LN22", 4000, 1),
    ],
)
def test_two_groups_fitted_for_the_section_reproduce_pk_on_the_data(
        shared_data, campaign, height, block):
    """Issue 11's target with two groups: the onset within 5 % of p-k on the measured
    derivatives, on the same branch and frequency (the check passes). Measured
    (benchmark, the 28 series with a p-k onset): 27 within 5 %, the other flagged;
    here -3.5 % and +1.4 %."""
    fd = series(shared_data, campaign, height, block)
    fit = fit_indicial(fd, 2, section=HEAVY, rho=RHO, U_range=U_RANGE)
    ref = eigen_flutter(HEAVY, fd, RHO, U_min=U_RANGE[0], U_max=U_RANGE[1])
    assert ref.found and fit.reference.U == pytest.approx(ref.U, rel=1e-9)
    assert fit.physical, fit.onset_flags
    assert fit.onset.kind == "flutter" and fit.onset.branch == ref.branch
    assert abs(fit.onset.U / ref.U - 1) < 0.05
    assert fit.onset.f == pytest.approx(ref.f, rel=0.05)
    assert fit.converged


def test_compare_groups_recommends_two_groups_for_the_tallest_girder(shared_data):
    """LN20, 7000 mm, first block: one group is far off p-k on the data (measured
    -27 %), two groups are not (-3.5 %); neither is flagged, neither is within the
    default 2 %, so the rule takes the closest, and says so."""
    fd = series(shared_data, "LN20", 7000, 1)
    cmp = compare_groups(fd, HEAVY, RHO, groups=(1, 2), U_range=U_RANGE)
    one, two = cmp.choices
    assert abs(one.onset_error) > 0.15 and abs(two.onset_error) < 0.05
    assert cmp.recommended is two
    assert "closest" in cmp.rule and "recommended" in cmp.table()


# ----------------------------------------------- three components (issue 18)


def series_all(shared_data, campaign, height, block):
    """One series with all 18 derivatives, NTNU convention converted (the data's README:
    H2, H3, A1, A4, H5, H6, P5, P6 negated), against U/(fB); each row's reduced velocity
    the mean of its 18 (heave and torsion tests differ slightly)."""
    import csv

    import numpy as np

    from indicial.aero.derivatives import ALL_NAMES

    path = shared_data / "langenuen-ntnu" / "flutter-derivatives.csv"
    with open(path, newline="", encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(fh) if r["campaign"] == campaign
                and r["girder_height_mm"] == str(height)]
    wanted = range(0, 8) if block == 1 else range(8, 16)
    V, values = [], {n: [] for n in ALL_NAMES}
    for i in wanted:
        by_name = {r["AD"]: r for r in rows if int(r["row"]) == i}
        V.append(np.mean([float(by_name[n]["Vred_U_over_omegaB"]) for n in ALL_NAMES]))
        for n in ALL_NAMES:
            values[n].append(float(by_name[n]["value"]))
    order = np.argsort(V)
    return to_scanlan(np.asarray(V)[order], {n: np.asarray(v)[order] for n, v in values.items()},
                      "ntnu", source=f"Langenuen {campaign} {height} mm {block}, 18")


@pytest.mark.parametrize("campaign, height, block", [
    # issue 18: the two-lag Roger fit put a static divergence at 70.13 m/s where the data
    # flutter in torsion at 70.48; measured here -0.45 % (per-entry, 2 rates)
    ("LN21", 5200, 1),
    # measured -0.18 %
    ("LN20", 5800, 1),
])
def test_three_components_on_the_11c_section_reproduce_pk_on_the_data(
        shared_data, campaign, height, block):
    from indicial.cases.bridges import read_bridge_case
    from indicial.cases.identified import identify_case

    fd = series_all(shared_data, campaign, height, block)
    c = read_bridge_case("iabse-1.1c")  # a 3-DoF section with B = 31 m, as the deck's
    ref = eigen_flutter(c.structure, fd, c.rho)
    idf = identify_case(c.structure, fd, c.rho, reference=ref)
    assert ref.found and ref.branch == "torsion"
    assert idf.passed, idf.report()
    assert abs(idf.selected.check.onset_error) < 0.02
    assert idf.selected.check.unstable_at is None


#: tests/test_identify.py's light section: flutter at U/(fB) = 6-9, the heave mode far
#: above the data's reduced frequencies in light wind
LIGHT = Section(m=15000.0, I=1.2e6, f_heave=0.14, f_torsion=0.35, zeta_heave=0.005,
                zeta_torsion=0.005, B=31.0)


def test_a_two_group_fit_is_stable_below_the_datas_onset(shared_data):
    """Issue 18: fitted without the stability scan, this series' two-group model has
    lift_heave amplitudes summing to 34 (a negative heave damping at high frequency) and
    its heave mode is unstable from 0.16 m/s (benchmark --guard; flutter_onset does not
    see it, it starts above). The scan in the check and the refit with the heave-damping
    guard make the state space stable up to the data's onset, which it still meets."""
    from indicial.identify.guarantees import stability_scan

    fd = series(shared_data, "LN20", 5500, 1)
    fit = fit_indicial(fd, 2, section=LIGHT, rho=RHO)
    ref = fit.reference
    assert ref.found and fit.physical, fit.onset_flags
    assert "heave-damping guard" in fit.message
    assert stability_scan(LIGHT, fit.model, RHO, 0.99 * ref.U)[0] is None
    amplitude = sum(a for a, _ in fit.model.lift_heave.terms)
    assert fit.model.CL_slope * (1.0 - amplitude) >= -1e-9
    assert abs(fit.onset.U / ref.U - 1) < 0.05
