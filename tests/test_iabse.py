"""Flutter of the IABSE TG3.1 benchmark and the FlutterBridge_FD bridges, against
their published numbers.

Sources of the numbers:
- IABSE TG3.1 (G. Diana et al., "IABSE Task Group 3.1 benchmark results", Structural
  Engineering International 30(3), 2020): step 1.1a (2-DoF section, flat plate)
  77.45 m/s; step 1.1c (3-DoF section, Storebaelt derivatives, rho = 1.22) 72.3 m/s;
  step 2a (full bridge, 12 modes, BB3 derivatives) 69.8 m/s and the in-wind frequency
  and damping ratio of mode 9 at 15, 30, 45, 60 and 68 m/s, all as quoted as reference
  values in the tests of knutankv/wawi (tests/test_IABSE_step11c.py, step2a.py).
- FlutterBridge_FD (E. Cheynet): the flutter speeds its README publishes for its two
  example bridges (quasi-steady aerodynamics), 62.391 and 140.45 m/s. Its determinant
  test fires 0.15-0.6 m/s before the eigenvalue crossing, so an exact eigenvalue
  analysis of the same model lands slightly above.
"""

import numpy as np
import pytest

from indicial import eigen_flutter, flutter_onset
from indicial.cases.bridges import read_bridge_case
from indicial.identify.rational import fit_rational
from indicial.identify.separable import FitWarning


@pytest.fixture(scope="module")
def case_2a():
    return read_bridge_case("iabse-2a")


@pytest.fixture(scope="module")
def pk_2a(case_2a):
    return eigen_flutter(case_2a.structure, case_2a.aerodynamics, case_2a.rho,
                         extrapolate=True, n_grid=50)


def test_iabse_11a_flat_plate_both_forms():
    """Published 77.45 m/s uses the flat plate without the pitch apparent inertia (the
    K^2/32 of A3*): reproduced to the printed digits' order; complete Theodorsen gives
    about 0.3 % less."""
    bench = read_bridge_case("iabse-1.1a")
    full = read_bridge_case("iabse-1.1a", pitch_inertia=True)
    r = eigen_flutter(bench.structure, bench.aerodynamics, bench.rho)
    r_full = eigen_flutter(full.structure, full.aerodynamics, full.rho)
    assert r.kind == "flutter" and r.branch == "torsion"
    assert r.U == pytest.approx(77.45, rel=1e-3)
    assert r_full.U / r.U == pytest.approx(0.997, abs=5e-4)


def test_iabse_11a_state_space_of_the_thin_airfoil():
    """The same section with the thin-airfoil indicial model (Jones' Wagner function,
    complete Theodorsen with its apparent mass) in the state space: the p-k of the
    exact complete Theodorsen to Jones' approximation error (< 1 %)."""
    full = read_bridge_case("iabse-1.1a", pitch_inertia=True)
    assert full.load_model is not None
    ss = flutter_onset(full.structure, full.load_model, full.rho)
    pk = eigen_flutter(full.structure, full.aerodynamics, full.rho)
    assert ss.U == pytest.approx(pk.U, rel=1e-2)


def test_iabse_11c_three_dof_section():
    c = read_bridge_case("iabse-1.1c")
    r = eigen_flutter(c.structure, c.aerodynamics, c.rho, extrapolate=True)
    assert r.kind == "flutter" and r.branch == "torsion"
    assert r.U == pytest.approx(72.3, rel=0.01)


def test_iabse_2a_flutter_speed(pk_2a):
    """The benchmark's 69.8 m/s: torsional mode 9 flutters, with the first symmetric
    vertical mode (3) taking part."""
    assert pk_2a.kind == "flutter" and pk_2a.branch == "mode 9"
    assert pk_2a.U == pytest.approx(69.8, rel=0.01)
    part = dict(zip(pk_2a.sweep.branches, pk_2a.participation))
    assert part["mode 9"] > 0.4 and part["mode 3"] > 0.3


@pytest.mark.parametrize("U, f_ref, zeta_ref", [
    (15.0, 0.274, 0.008), (30.0, 0.267, 0.014), (45.0, 0.254, 0.019),
    (60.0, 0.234, 0.015), (68.0, 0.220, 0.004),
])
def test_iabse_2a_in_wind_mode_9(case_2a, U, f_ref, zeta_ref):
    """Mode 9's in-wind frequency and damping ratio: frequency to the printed digits
    (0.5 %), damping ratio to 10 % (0.0005 absolute at 68 m/s, near the onset)."""
    c = case_2a
    r = eigen_flutter(c.structure, c.aerodynamics, c.rho, U_min=U, U_max=U * 1.0001,
                      n_grid=3, extrapolate=True)
    j = r.sweep.branches.index("mode 9")
    assert r.sweep.frequency[j, 0] == pytest.approx(f_ref, rel=5e-3)
    assert r.sweep.damping[j, 0] == pytest.approx(zeta_ref, rel=0.1, abs=5e-4)


def test_iabse_2a_other_torsion_sign_is_lower(case_2a, pk_2a):
    """Without the benchmark's theta flip (the physical right-hand reading of rx) the
    lateral terms act with the other sign: a few per cent lower onset."""
    other = read_bridge_case("iabse-2a", mode_convention="z-up/wind+y/rx-right-hand")
    r = eigen_flutter(other.structure, other.aerodynamics, other.rho, extrapolate=True,
                      n_grid=50)
    assert 0.94 < r.U / pk_2a.U < 0.99


def test_iabse_2a_state_space_of_a_fitted_model(case_2a, pk_2a):
    """A deck known only by measured derivatives: a rational (Roger) load model with
    two shared lag rates, fitted on the measured range V* 1.3-17, put in the state
    space of the 12-mode bridge: its onset is within 1 % of the p-k on the data, and
    exactly the p-k of its own implied derivatives."""
    c = case_2a
    with pytest.warns(FitWarning, match=r"fit_rational: b1 on a bound"):
        fit = fit_rational(c.aerodynamics, 2, U_red_range=(1.3, 17.0))  # the lower rate
    assert fit.flags == {"b1": "on a bound"}
    ss = flutter_onset(c.structure, fit.model, c.rho)
    assert ss.kind == "flutter" and ss.branch == "mode 9"
    assert ss.U == pytest.approx(pk_2a.U, rel=0.01)
    own = eigen_flutter(c.structure, fit.model, c.rho, n_grid=40)
    assert own.U == pytest.approx(ss.U, rel=1e-6)


@pytest.mark.parametrize("name, published", [("flutterbridge-1", 62.391),
                                             ("flutterbridge-2", 140.45)])
def test_flutterbridge_fd(name, published):
    c = read_bridge_case(name)
    r = eigen_flutter(c.structure, c.aerodynamics, c.rho, n_grid=60)
    assert r.kind == "flutter"
    # exact crossing slightly above the source's determinant test (0.15-0.6 m/s early)
    assert 0.0 <= r.U - published <= 1.0


def test_iabse_2a_branches_start_by_shape_not_by_nearest_frequency(case_2a):
    """BB3's H4* and A4* are not multiplied by v in the Polimi map, so held constant as
    V -> 0 they leave a mass-like term: at 0.5 m/s the vertical roots sit about 2 %
    below the dry frequencies. Modes 5 and 6 are 2 % apart, so the root nearest mode
    5's dry frequency is mode 6's: nearest-frequency tracking would put both branches on
    it. Followed by their shapes, each branch keeps its own root, 2 % below its own dry
    frequency."""
    c = case_2a
    st = c.structure
    f_dry = np.abs(st.still_air()[0].imag) / (2 * np.pi)
    r = eigen_flutter(st, c.aerodynamics, c.rho, U_min=0.5, U_max=0.6, n_grid=3,
                      extrapolate=True)
    f5, f6 = r.sweep.frequency[4, 0], r.sweep.frequency[5, 0]
    assert f5 / f_dry[4] == pytest.approx(0.979, abs=0.005)
    assert f6 / f_dry[5] == pytest.approx(0.979, abs=0.005)
    # the trap: mode 6's root is the one nearest mode 5's dry frequency
    assert abs(f6 - f_dry[4]) < abs(f5 - f_dry[4])


def test_quasi_steady_derivatives_are_the_flat_plates_limit():
    """With the flat plate's static coefficients (dCl = 2 pi, dCm = pi/2 about mid-chord,
    no drag) the quasi-steady H1*, H3*, A1*, A3* are Theodorsen's as U_red -> inf
    (C(k) -> 1): their ratio tends to 1 (to O(1/U_red))."""
    from indicial import quasi_steady_derivatives, theodorsen_derivatives

    qs = quasi_steady_derivatives(31.0, 4.0, 0.0, 0.0, 0.0, 2 * np.pi, 0.0, np.pi / 2)
    th = theodorsen_derivatives()
    U_red = np.array([2000.0])
    q, t = qs.values(U_red)[:, 0], th.values(U_red)[:, 0]
    for i in (0, 2, 4, 6):  # H1, H3, A1, A3
        assert q[i] / t[i] == pytest.approx(1.0, abs=0.02)
    assert not qs.values_all(U_red)[8:].any()  # no drag, no lateral terms
