"""Flutter onset: state-space eigenvalues against p-k and closed forms."""

import numpy as np
import pytest

from indicial import (
    IndicialFunction,
    IndicialModel,
    Section,
    eigen_flutter,
    flat_plate_derivatives,
    flutter_onset,
    presets,
)

from .conftest import RHO


@pytest.mark.parametrize("case", sorted(presets.CASES))
def test_state_space_agrees_with_pk_on_the_same_model(case):
    """Two independent methods on one model: at neutral stability the harmonic
    forces of the state-space model are exactly Eq. 12-13, so the p-k analysis with
    model.derivatives must find the same onset (issue: within 0.2 %)."""
    c = presets.CASES[case]
    ss = flutter_onset(c.section, c.model, RHO)
    pk = eigen_flutter(c.section, c.model.derivatives(np.linspace(0.3, 40, 400)), RHO)
    assert pk.found and ss.found
    assert pk.U == pytest.approx(ss.U, rel=2e-3)
    assert pk.f == pytest.approx(ss.f, rel=2e-3)
    assert pk.heave_torsion_ratio == pytest.approx(ss.heave_torsion_ratio, rel=1e-2)
    assert pk.phase == pytest.approx(ss.phase, abs=0.5)
    # the critical eigenvalue is on the imaginary axis
    assert abs(ss.eigenvalue.real) < 1e-6 * abs(ss.eigenvalue)
    assert ss.U_red == pytest.approx(ss.U / (ss.f * c.section.B))


def test_tolerance_is_relative_1e6():
    c = presets.CASES["streamlined"]
    a = flutter_onset(c.section, c.model, RHO, rtol=1e-6)
    b = flutter_onset(c.section, c.model, RHO, rtol=1e-11)
    assert a.U == pytest.approx(b.U, rel=1e-6)


def test_quasi_steady_torsional_divergence_closed_form():
    """Phi_Ma = 1 (no memory), no lift: M = q B^2 CM' alpha, so the torsional stiffness
    vanishes at q B^2 CM' = k_alpha: U_D = sqrt(2 k_alpha / (rho B^2 CM'))."""
    s = presets.STREAMLINED_SECTION
    CM = 2.0
    none = IndicialFunction(())
    model = IndicialModel(0.0, CM, none, none, IndicialFunction((), a0=0.0), none)
    r = flutter_onset(s, model, RHO, U_max=100.0)
    U_D = np.sqrt(2 * s.k_torsion / (RHO * s.B**2 * CM))
    assert r.found and r.kind == "divergence"
    assert r.U == pytest.approx(U_D, rel=1e-6)
    assert r.f == 0.0 and r.U_red == np.inf
    # a divergence is no flutter branch (issue 11 item 6); the mode is all torsion
    assert r.branch is None and r.participation[1] > 0.999


def test_nothing_below_U_max_is_reported_as_such():
    c = presets.CASES["streamlined"]
    r = flutter_onset(c.section, c.model, RHO, U_max=10.0)
    assert not r.found
    assert r.U is None and r.f is None and r.kind is None
    assert "10 m/s" in r.message
    assert r.sweep.U[-1] == 10.0
    # and the sweep still carries frequency and damping of both branches
    assert r.sweep.frequency.shape == (2, r.sweep.U.size)
    assert np.all(r.sweep.damping > 0)


def test_sweep_branches_start_at_structural_modes():
    c = presets.CASES["streamlined"]
    r = flutter_onset(c.section, c.model, RHO)
    f0 = r.sweep.frequency[:, 0]
    assert f0 == pytest.approx([5.87, 8.30], rel=0.02)
    # the torsion branch's damping crosses zero at the onset
    d = np.interp(r.U, r.sweep.U, r.sweep.damping[1])
    assert abs(d) < 2e-3


def test_pk_range_is_the_data_range():
    """By default the p-k search covers only wind speeds where both branches'
    reduced velocities lie inside the data, says so, and never clamps."""
    s = presets.STREAMLINED_SECTION
    fd = flat_plate_derivatives(np.linspace(2.0, 6.0, 60))
    r = eigen_flutter(s, fd, RHO)
    lo, hi = r.U_range
    for b in range(2):
        U_red = r.sweep.U / (r.sweep.frequency[b] * s.B)
        assert U_red.min() >= 2.0 and U_red.max() <= 6.0
    assert not r.found  # Theodorsen flutter is at U_red ~ 7.8, outside this data
    assert "no branch" in r.message
    with pytest.raises(ValueError, match="outside the derivatives' range"):
        eigen_flutter(s, fd, RHO, U_min=1.0)


def test_pk_extrapolation_on_request():
    s = presets.STREAMLINED_SECTION
    fd = flat_plate_derivatives(np.linspace(2.0, 6.0, 60))
    r = eigen_flutter(s, fd, RHO, extrapolate=True)
    assert r.found  # extrapolating the flat plate from U_red <= 6 still finds an onset


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"U_max": -1.0}, "U_max must be > 0"),
        ({"rho": 0.0}, "rho must be > 0"),
        ({"n_grid": 2}, "n_grid must be >= 3"),
        ({"rtol": 0.5}, r"rtol must lie in"),
    ],
)
def test_bad_input(kwargs, match):
    c = presets.CASES["streamlined"]
    args = {"rho": RHO} | kwargs
    with pytest.raises(ValueError, match=match):
        flutter_onset(c.section, c.model, **args)


def test_pk_bad_input():
    s = presets.STREAMLINED_SECTION
    with pytest.raises(ValueError, match="derivatives must be FlutterDerivatives"):
        eigen_flutter(s, "Tables 2-3", RHO)
    fd = flat_plate_derivatives(np.linspace(1, 20, 50))
    with pytest.raises(ValueError, match="must exceed U_min"):
        eigen_flutter(s, fd, RHO, U_min=10.0, U_max=5.0)


def test_pk_goes_on_when_a_damped_branch_fails_inside_the_data():
    """A full-scale box girder (B = 31 m, the own-deck tutorial): between about 72 and
    76 m/s the heavily damped heave branch's p-k iteration does not converge. That
    branch is left blank there, the torsion branch goes on, and its flutter is found
    whatever U_max; the thin-airfoil state-space model agrees within 1.5 %."""
    from indicial import Section, thin_airfoil

    s = Section(m=22740.0, I=2.47e6, f_heave=0.1, f_torsion=0.278,
                zeta_heave=0.005, zeta_torsion=0.005, B=31.0)
    fd = flat_plate_derivatives(np.linspace(0.5, 60.0, 600))
    wide = eigen_flutter(s, fd, RHO, U_max=186.0)
    narrow = eigen_flutter(s, fd, RHO, U_max=150.0)
    assert wide.found and wide.branch == "torsion"
    assert wide.U == pytest.approx(narrow.U, rel=1e-6)
    assert np.isnan(wide.sweep.frequency[0]).any()  # the blank heave points
    assert not np.isnan(wide.sweep.frequency[1]).any()
    ss = flutter_onset(s, thin_airfoil(), RHO, U_max=186.0)
    assert ss.U == pytest.approx(wide.U, rel=0.015)


def _divergence_model(CM=2.0):
    none = IndicialFunction(())
    return IndicialModel(0.0, CM, none, none, IndicialFunction((), a0=0.0), none)


def test_pk_reports_divergence_from_an_exact_source():
    """The same closed form as above, through the p-k analysis of the model itself:
    divergence is the K -> 0 limit, which only a formula (not a table) reaches."""
    s = presets.STREAMLINED_SECTION
    CM = 3.0
    r = eigen_flutter(s, _divergence_model(CM), RHO)
    U_D = np.sqrt(2 * s.k_torsion / (RHO * s.B**2 * CM))
    assert r.found and r.kind == "divergence" and r.branch is None  # no flutter branch
    assert r.participation[1] > 0.999  # all torsion
    assert r.U == pytest.approx(U_D, rel=1e-6)
    assert r.f == 0.0


def test_undamped_section_is_neutral_not_unstable():
    """Zero structural damping and (almost) no aerodynamics: round-off in the real
    parts must not be reported as flutter; with the divergence model the undamped
    heave mode must not be taken for the critical one."""
    import dataclasses

    s0 = dataclasses.replace(presets.STREAMLINED_SECTION, zeta_heave=0.0, zeta_torsion=0.0)
    q = IndicialFunction(())
    tiny = IndicialModel(1e-12, 1e-12, q, q, q, q)
    assert not flutter_onset(s0, tiny, RHO).found
    r = flutter_onset(s0, _divergence_model(), RHO)
    assert r.kind == "divergence" and r.branch is None and r.participation[1] > 0.999
    assert r.U == pytest.approx(np.sqrt(2 * s0.k_torsion / (RHO * s0.B**2 * 2.0)), rel=1e-6)


def test_pk_branches_do_not_jump_where_frequencies_approach():
    """With the divergence model the torsion frequency falls towards the heave one;
    each p-k branch must stay on its own mode (the torsion branch's frequency keeps
    falling, the heave branch's stays at the still-air value: no lift)."""
    s = presets.STREAMLINED_SECTION
    r = eigen_flutter(s, _divergence_model(3.0), RHO, U_max=19.0)
    f_heave, f_torsion = r.sweep.frequency
    ok = np.isfinite(f_torsion)
    assert np.all(np.diff(f_torsion[ok]) < 0)
    assert np.allclose(f_heave, 5.87 * np.sqrt(1 - 0.0018**2), rtol=1e-9)


@pytest.mark.parametrize("n_grid", [3.9, "ten", None])
def test_n_grid_must_be_an_integer(n_grid):
    c = presets.CASES["streamlined"]
    with pytest.raises(ValueError, match="n_grid must be an integer"):
        flutter_onset(c.section, c.model, RHO, n_grid=n_grid)


def test_pk_U_max_below_the_data_says_where_the_limit_comes_from():
    fd = flat_plate_derivatives(np.linspace(2.0, 20.0, 30))
    with pytest.raises(ValueError, match=r"lowest wind speed the derivatives reach, 6.22\d* m/s"):
        eigen_flutter(presets.STREAMLINED_SECTION, fd, RHO, U_max=3.0)


# ----------------------------------------- issue 13 items 2-4: onsets that were wrong


@pytest.mark.parametrize("b", [1e5, 1e7, 1e9, 1e11])
def test_very_fast_lag_states_do_not_hide_growth(b):
    """Decay rates of 1e5-1e11 (quasi-steady terms written as lags): the onset is the
    p-k onset of the same model (15.588 m/s), not 39.5 m/s or 'not found' as when growth
    was judged against the largest |eigenvalue|."""
    model = IndicialModel(6.48, 1.04, [(0.9711, b)], [(1.0218, 0.6636)], [(0.2022, b)],
                          [(0.9541, 2.0731)])
    s = presets.STREAMLINED_SECTION
    pk = eigen_flutter(s, model, RHO)
    r = flutter_onset(s, model, RHO)
    assert r.found and r.branch == "torsion"
    assert r.U == pytest.approx(pk.U, rel=1e-6)


@pytest.mark.parametrize("U_max", [1e8, 1e12, 2e12])
def test_onset_tolerance_is_relative_to_the_onset(U_max):
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    ref = flutter_onset(s, m, RHO)
    r = flutter_onset(s, m, RHO, U_max=U_max)
    assert r.U == pytest.approx(ref.U, rel=1e-6) and r.branch == "torsion"


def test_absurd_density_says_where_the_onset_is():
    import warnings

    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = flutter_onset(s, m, 1e30)
    assert not r.found and "stable in still air" in r.message and "below" in r.message


def test_double_root_both_methods_agree_and_labels_are_stable():
    """Equal heave and torsion frequencies, no damping (issue 13 item 4): state space and
    p-k (which now starts near still air) find the same low onset; the branch label does
    not flip when f_heave moves by 1e-9 Hz."""
    import dataclasses

    m = presets.STREAMLINED_MODEL
    s = Section(3.81, 0.037, 8.30, 8.30, 0.0, 0.0, 0.375)
    ss = flutter_onset(s, m, RHO)
    pk = eigen_flutter(s, m, RHO)
    assert ss.found and pk.found
    assert pk.U == pytest.approx(ss.U, rel=1e-4)
    labels = {flutter_onset(dataclasses.replace(s, f_heave=8.30 + d), m, RHO).branch
              for d in (-1e-9, 0.0, 1e-9)}
    assert len(labels) == 1


def test_pk_takes_the_branch_that_crosses_first_within_a_grid_step():
    """Two branches that cross inside one grid step: the lower onset wins, whichever
    branch is listed first (issue 11: heave reported at 87.18 m/s where torsion crossed
    at 87.08 m/s). Uncoupled negative damping: heave alone at 17.18 m/s, torsion alone
    at 26.09 * 0.002 / 0.0031 = 16.83 m/s (its aerodynamic damping is linear in A2*)."""
    from indicial.aero.derivatives import ExactDerivatives

    def derivatives(ch, ct):
        def f(U_red):
            U_red = np.asarray(U_red, dtype=float)
            z = np.zeros_like(U_red)
            return np.stack([ch * U_red, z, z, z, z, ct * U_red, z, z])
        return ExactDerivatives(f)

    s = presets.STREAMLINED_SECTION
    coarse = eigen_flutter(s, derivatives(0.02, 0.0031), RHO, U_max=60.0, n_grid=4)
    fine = eigen_flutter(s, derivatives(0.02, 0.0031), RHO, U_max=60.0, n_grid=200)
    alone = eigen_flutter(s, derivatives(0.0, 0.0031), RHO, U_max=60.0, n_grid=200)
    assert coarse.branch == fine.branch == "torsion"
    assert coarse.U == pytest.approx(fine.U, rel=1e-6)
    assert fine.U == pytest.approx(alone.U, rel=1e-6)
