"""Buffeting response three ways (spectral, Lyapunov covariance, time domain), one model.

Independent references:
* a single-DoF oscillator under white noise of one-sided PSD G0 per Hz has
  sigma^2 = G0 / (8 zeta omega^3 m^2), i.e. pi S0 / (2 zeta omega^3 m^2) with S0 = G0 / (4 pi)
  two-sided per rad/s (Crandall & Mark, Random Vibration in Mechanical Systems, 1963;
  Newland, An Introduction to Random Vibrations, 3rd ed., Eq. 7.17);
* the double span integral of a uniform mode with exponential coherence,
  int_0^l int_0^l exp(-a |x - x'|) dx dx' = 2 (a l - 1 + exp(-a l)) / a^2 (closed form);
* the quasi-steady load matrix of the IABSE TG3.1 benchmark (``conventions.json``);
* the covariance method against the spectral method (a second method on the same model),
  and the time domain within its sampling error: the relative standard error of an RMS
  from a record of length T is sqrt(int S^2 df / T) / (2 sigma^2) (Bendat & Piersol,
  Random Data, 4th ed., Sec. 8.2), S the one-sided response PSD.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from indicial import Section, kuessner, simulate, thin_airfoil
from indicial.aero.static import StaticCoefficients
from indicial.wind.admittance import davenport_admittance, sears
from indicial.wind.buffeting import Buffeting
from indicial.wind.random_response import frequency_response, white_noise_response
from indicial.structure.modal import ModalStructure
from indicial.wind.turbulence import Turbulence, synthesize

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "iabse-tg31"

#: IABSE TG3.1 step 1.1a (section-models.json): m, I, f, damping 0.3 %, B = 31 m, rho 1.22
SECTION_11A = Section(22740, 2.47e6, 0.1, 0.278, 0.003, 0.003, 31.0)
FLAT = StaticCoefficients(dCl=2 * np.pi, dCm=np.pi / 2)
TURB_11A = Turbulence(Iu=0.0, Iw=0.05, Lu=200.0, Lw=20.0)


# --------------------------------------------------------------------------- SDOF


M1, F1, Z1, G0 = 2.0e3, 0.5, 0.02, 4.0e4  # kg, Hz, -, N^2/Hz


def _sdof():
    return ModalStructure.from_modes([0.0, 1.0], np.array([[[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]),
                                     [F1], Z1, [M1], B=1.0)


def _closed_form():
    return G0 / (8 * Z1 * (2 * np.pi * F1) ** 3 * M1**2)


def test_sdof_white_noise_spectral_and_covariance_equal_the_closed_form():
    st = _sdof()
    var = _closed_form()
    # spectral: |H|^2 G0 on a grid clustered at the resonance (tan map), tail beyond 200 f1
    # (G0 / (3 m^2 (2 pi)^4 f^3)) added
    theta = np.linspace(-np.pi / 2, np.pi / 2, 4003)[1:-1] * 0.9999
    f = np.unique(np.r_[0.0, np.geomspace(1e-4, 200 * F1, 2000), F1 + Z1 * F1 * np.tan(theta)])
    f = f[(f >= 0) & (f <= 200 * F1)]
    H = frequency_response(st, None, 10.0, 1.2, f)[:, 0, 0]
    spec = np.trapezoid(np.abs(H) ** 2 * G0, f) + G0 / (3 * M1**2 * (2 * np.pi) ** 4 * f[-1] ** 3)
    assert spec == pytest.approx(var, rel=1e-4)
    cov = white_noise_response(st, None, 10.0, 1.2, [[G0]])[0, 0]
    assert cov == pytest.approx(var, rel=1e-10)


def test_sdof_white_noise_time_domain_within_its_sampling_error():
    st = _sdof()
    var = _closed_form()
    dt, T = 0.02, 4000.0
    n = int(T / dt)
    rng = np.random.default_rng(3)
    nf = n // 2 + 1
    coef = np.sqrt(G0 / T) * (rng.standard_normal(nf) + 1j * rng.standard_normal(nf))
    coef[0] = 0.0
    force = synthesize(coef[None], n)  # one-sided PSD G0 up to the Nyquist frequency
    assert np.var(force) == pytest.approx(G0 / (2 * dt), rel=0.02)
    reps = 2  # the forcing is periodic: the second period is the steady state
    res = simulate(st, _null(), 10.0, 1.2, reps * T - dt, dt,
                   forces=np.tile(force, (1, reps))[:, : reps * n])
    q = res.q[0, -n:]
    rms = np.sqrt(np.mean(q**2))
    # sampling error of the RMS: sqrt(int S^2 df / T) / (2 sigma^2), S = G0 |H|^2
    f = np.geomspace(1e-3, 20.0, 20000)
    S = G0 * np.abs(frequency_response(st, None, 10.0, 1.2, f)[:, 0, 0]) ** 2
    se = math.sqrt(np.trapezoid(S**2, f) / T) / (2 * var)
    assert se < 0.05
    assert abs(rms / math.sqrt(var) - 1) < 3 * se


def _null():
    from indicial import LoadModel

    return LoadModel()


# --------------------------------------------------------------------------- forces


def test_load_matrix_is_the_benchmarks_with_the_moment_nose_up():
    # conventions.json: [[2 D/B Cd, D/B dCd - Cl], [2 Cl, dCl + D/B Cd], [-2 B Cm, -B dCm]]
    # with its moment rx nose-down; the library's moment is nose-up
    B, D = 31.0, 4.0
    c = StaticCoefficients(Cd=0.59675, dCd=2.0925, Cl=0.067, dCl=4.37, Cm=0.028, dCm=1.17, D=D)
    bench = np.array([[2 * D / B * c.Cd, D / B * c.dCd - c.Cl],
                      [2 * c.Cl, c.dCl + D / B * c.Cd],
                      [-2 * B * c.Cm, -B * c.dCm]])
    np.testing.assert_allclose(c.matrix(B), bench * np.array([[1], [1], [-1]]), rtol=1e-14)


def test_admittances_limits():
    # Davenport: chi(0) = 1, its series 1 - 7x/3 at small x, 2/(7x) at large x
    assert float(davenport_admittance(0.0)) == 1.0
    y = 7e-3  # 1 - y/3 + y^2/12 - y^3/60
    assert float(davenport_admittance(1e-3)) == pytest.approx(1 - y / 3 + y**2 / 12 - y**3 / 60,
                                                              rel=1e-10)
    assert float(davenport_admittance(100.0)) == pytest.approx(2 / 700 * (1 - 1 / 700), rel=1e-9)
    # Sears: S(0) = 1; |S| sqrt(2 pi k) -> 1 at large k (Sears 1941); Kuessner's function's
    # transfer (Sears & Sparks' two-exponential approximation) within 0.05 of |S| for k <= 1
    assert abs(complex(sears(0.0)) - 1) < 1e-12
    assert abs(complex(sears(50.0))) * math.sqrt(2 * np.pi * 50) == pytest.approx(1, abs=2e-3)
    k = np.linspace(0.01, 1.0, 30)
    assert np.max(np.abs(np.abs(kuessner().transfer(k)) - np.abs(sears(k)))) < 0.05


def test_span_double_integral_of_a_uniform_mode_has_the_closed_form():
    # one uniform heave mode over l = 400 m, 41 nodes; w gusts only, quasi-steady lift slope
    l, n = 400.0, 41
    x = np.linspace(0.0, l, n)
    shapes = np.zeros((1, 3, n))
    shapes[0, 1] = 1.0
    st = ModalStructure.from_modes(x, shapes, [0.2], 0.005, [1e7], B=31.0)
    turb = Turbulence(Iu=0.0, Iw=0.05, Lu=200.0, Lw=20.0, Cw=6.5)
    U, f = 30.0, np.array([0.05, 0.2, 1.0])
    a = 6.5 * f / U
    dbl = 2 * (a * l - 1 + np.exp(-a * l)) / a**2
    expected = (0.5 * 1.22 * U * 31.0 * 5.0) ** 2 * turb.psd("w", f, U) * dbl
    err = {}
    for parts in (2, 4, 8):
        buf = Buffeting(st, None, 1.22, StaticCoefficients(dCl=5.0), turb, gauss=2,
                        subdivide=parts)
        err[parts] = buf.load_psd(f, U)[:, 0, 0] / expected - 1
    # the kink of the coherence at zero separation: second order in the part length
    np.testing.assert_allclose(err[4] / err[8], 4.0, rtol=0.02)
    assert np.all(np.abs(err[8]) < 2e-3)  # 1.25 m parts, coherence length 4.6 m at 1 Hz
    full = Buffeting(st, None, 1.22, StaticCoefficients(dCl=5.0), turb).load_psd([0.0], U)
    assert full[0, 0, 0] == pytest.approx(
        (0.5 * 1.22 * U * 31.0 * 5.0) ** 2 * turb.psd("w", 0.0, U) * l * l, rel=1e-12)


# --------------------------------------------------------------------------- section


ADMITTANCES = ["none", "davenport", "sears", kuessner()]


@pytest.mark.parametrize("admittance", ADMITTANCES, ids=["none", "davenport", "sears", "kuessner"])
def test_section_covariance_equals_spectral_within_1_percent(admittance):
    buf = Buffeting(SECTION_11A, thin_airfoil(), 1.22, FLAT, TURB_11A, admittance=admittance)
    U = 45.0
    spec = buf.spectral(U)
    cov = buf.covariance(U)
    assert cov.info["filter_error"] <= 0.02
    assert cov.info["coherence_error"] == 0.0
    for name in ("vertical", "torsion"):
        assert cov.rms[name] == pytest.approx(spec.rms[name], rel=0.01), name
    # the Lyapunov solution itself: the spectral integral of the covariance model's own
    # load spectrum (its filters) gives the same RMS to the quadrature's accuracy
    f = spec.f
    own = buf._spectral_from(U, f, buf.covariance_load_psd(f, U), None)
    for name in ("vertical", "torsion"):
        assert cov.rms[name] == pytest.approx(own.rms[name], rel=2e-3), name


def test_frequency_response_from_derivatives_equals_the_models_own():
    from indicial.wind.random_response import derivative_frequency_response

    # a load model's own derivatives, tabulated densely: the p-k impedance built from them
    # is the state-space model's frequency response (interpolation error only)
    model = thin_airfoil()
    fd = model.derivatives(np.geomspace(0.05, 2000.0, 4000))
    U = 40.0
    f = np.array([0.0, 0.02, 0.09, 0.1, 0.11, 0.25, 0.278, 0.3, 0.6])
    H_model = frequency_response(SECTION_11A, model, U, 1.22, f)
    H_fd = derivative_frequency_response(SECTION_11A, fd, 1.22, f, U)
    scale = np.abs(H_model).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(H_fd / scale, H_model / scale, atol=2e-4)
    buf = Buffeting(SECTION_11A, model, 1.22, FLAT, TURB_11A, admittance="davenport",
                    derivatives=fd)
    a, b = buf.spectral(U), buf.spectral(U, aerodynamics="derivatives")
    assert b.info["aerodynamics"] == "derivatives"
    for name in ("vertical", "torsion"):
        assert b.rms[name] == pytest.approx(a.rms[name], rel=1e-3), name
    with pytest.raises(ValueError, match="aerodynamics"):
        Buffeting(SECTION_11A, model, 1.22, FLAT, TURB_11A).spectral(U, aerodynamics="derivatives")
    with pytest.raises(ValueError, match="aerodynamics"):
        buf.spectral(U, aerodynamics="measured")


def test_section_3dof_with_u_and_w_covariance_equals_spectral():
    from indicial.structure.modal import Section3

    # IABSE TG3.1 step 1.1c structure and static coefficients (section-models.json), with
    # a quasi-steady self-excited model (no memory) and Davenport's admittance
    st = Section3(22740, 2.47e6, 0.052, 0.1, 0.278, 0.003, 0.003, 0.003, 31.0)
    c = StaticCoefficients(Cd=0.59675, dCd=2.0925, Cl=0.067, dCl=4.37, Cm=0.028, dCm=1.17, D=4.0)
    turb = Turbulence(Iu=0.1, Iw=0.05, Lu=200.0, Lw=20.0)
    buf = Buffeting(st, thin_airfoil(), 1.22, c, turb, admittance="davenport")
    spec, cov = buf.spectral(30.0), buf.covariance(30.0)
    assert set(spec.rms) >= {"lateral", "vertical", "torsion"}
    for name in ("lateral", "vertical", "torsion"):
        assert cov.rms[name] == pytest.approx(spec.rms[name], rel=0.01), name


def test_section_time_domain_within_its_sampling_error():
    buf = Buffeting(SECTION_11A, thin_airfoil(), 1.22, FLAT, TURB_11A, admittance="davenport")
    U = 45.0
    cov = buf.covariance(U)
    res = buf.time(U, duration=3600.0, seed=11)
    for name in ("vertical", "torsion"):
        se = res.info["rms_standard_error"][name]
        assert 0 < se < 0.05
        assert abs(res.rms[name] / cov.rms[name] - 1) < 3 * se + 0.01, name
    # reproducible
    again = buf.time(U, duration=3600.0, seed=11)
    assert again.rms == res.rms


# --------------------------------------------------------------------------- bridge


def _two_mode_bridge():
    l, n = 600.0, 31
    x = np.linspace(0.0, l, n)
    shapes = np.zeros((2, 3, n))
    shapes[0, 1] = np.sin(np.pi * x / l)  # first vertical mode
    shapes[1, 2] = np.sin(np.pi * x / l)  # first torsion mode [rad]
    return ModalStructure.from_modes(x, shapes, [0.15, 0.35], 0.005, [8e6, 6e8], B=31.0)


def test_bridge_covariance_and_spectral_agree_within_the_reported_errors():
    st = _two_mode_bridge()
    buf = Buffeting(st, thin_airfoil(), 1.22, FLAT, Turbulence(0.1, 0.05, 200.0, 20.0),
                    admittance="none")
    U = 30.0
    spec = buf.spectral(U, nodes=[300.0, 160.0])
    cov = buf.covariance(U, nodes=[300.0, 160.0])
    assert set(spec.rms) == {"vertical@300", "torsion@300", "vertical@160", "torsion@160",
                             "q:q1", "q:q2"}
    err = cov.info["coherence_error"]
    assert 0 < err <= 0.005
    for name in ("vertical@300", "torsion@300", "vertical@160", "torsion@160"):
        # the RMS error is at most about half the load-spectrum error, plus the filter's
        assert cov.rms[name] == pytest.approx(spec.rms[name], rel=0.01), name
    # a node of a half-sine mode: sin(pi 160 / 600) of midspan
    assert spec.rms["vertical@160"] == pytest.approx(
        spec.rms["vertical@300"] * math.sin(np.pi * 160 / 600), rel=1e-9)


def test_coherence_model_matches_the_exponential_coherence_and_says_when_it_cannot():
    from indicial.wind.turbulence import coherent_products

    st = _two_mode_bridge()
    buf = Buffeting(st, None, 1.22, FLAT, Turbulence(0.1, 0.05, 200.0, 20.0))
    n_band = (1e-3, 3.0)
    model = buf.coherence_model("w", n_band, coherence_tol=1e-3)
    assert model.error <= 1e-3 and model.poles.size >= 5
    # an independent reference: the closed-form double integral of a uniform load with
    # exponential coherence, 2 (a l - 1 + exp(-a l)) / a^2, on a one-mode uniform deck
    x = np.linspace(0.0, 600.0, 61)
    uni = ModalStructure.from_modes(x, np.ones((1, 3, x.size)) * [[[0.0], [1.0], [0.0]]],
                                    [0.2], 0.005, [1e7], B=31.0)
    one = Buffeting(uni, None, 1.22, FLAT, Turbulence(0.1, 0.05, 200.0, 20.0), subdivide=16)
    m1 = one.coherence_model("w", n_band, coherence_tol=1e-3)
    n = np.geomspace(1e-3, 0.3, 37)  # coherence lengths down to 10 m, parts 0.6 m
    al = one.turbulence.decay("w") * n / one.turbulence.length("w") * 600.0  # a l
    coherent = one._E[1].sum() ** 2  # the fully coherent load: (int e dx)^2
    exact = coherent * 2 * (al - 1 + np.exp(-al)) / al**2
    # within the model's stated error plus the span integral's (Gauss points, small)
    np.testing.assert_allclose(m1(n)[:, 0, 0], exact, rtol=2e-3)
    # the fitted model against the exact load matrix at points the fit did not use
    off = np.geomspace(1.3e-3, 2.7, 11)
    K = coherent_products(buf._E[1], buf._points, buf.turbulence.decay("w") * off / 20.0)
    rel = np.linalg.norm(model(off) - K, axis=(1, 2)) / np.linalg.norm(K, axis=(1, 2))
    assert rel.max() <= 1e-3
    with pytest.raises(ValueError, match="coherence_tol.*largest relative error"):
        buf.coherence_model("w", (1e-4, 30.0), coherence_tol=1e-9)
    with pytest.raises(ValueError, match="coherence_tol"):
        buf.covariance(30.0, coherence_tol=-1.0)


def test_iabse_2a_covariance_equals_spectral_within_1_percent():
    from indicial.cases.buffeting import read_buffeting_case

    buf = read_buffeting_case("iabse-2a").buffeting
    U, nodes = 45.0, [0.0, -406.0]
    spec = buf.spectral(U, nodes)
    cov = buf.covariance(U, nodes)
    assert cov.info["filter_error"] <= 0.02 and cov.info["coherence_error"] <= 0.005
    names = [k for k in spec.rms if not k.startswith("q:")]
    assert len(names) == 6
    for name in names:
        assert cov.rms[name] == pytest.approx(spec.rms[name], rel=0.01), name


def test_bridge_span_integral_converges_and_lumping_overestimates():
    st = _two_mode_bridge()
    turb = Turbulence(0.1, 0.05, 200.0, 20.0)
    f, U = np.array([0.15, 0.35]), 30.0
    q = {p: Buffeting(st, None, 1.22, FLAT, turb, gauss=2, subdivide=p).load_psd(f, U)
         for p in (2, 4, 8, 16)}
    lumped = Buffeting(st, None, 1.22, FLAT, turb, gauss=0).load_psd(f, U)
    diag = (slice(None), [0, 1], [0, 1])
    e4, e8 = q[4][diag] / q[16][diag] - 1, q[8][diag] / q[16][diag] - 1
    assert np.all(np.abs(e8) < np.abs(e4)) and np.all(np.abs(e8) < 2e-3)
    assert np.all(lumped[diag] > 1.03 * q[16][diag])  # nodes 20 m apart taken coherent


def test_bridge_time_domain_within_its_sampling_error():
    st = _two_mode_bridge()
    buf = Buffeting(st, None, 1.22, FLAT, Turbulence(0.1, 0.05, 200.0, 20.0), gauss=2)
    U = 20.0
    spec = buf.spectral(U, nodes=[300.0])
    res = buf.time(U, nodes=[300.0], duration=2400.0, dt=0.2, seed=5)
    for name in ("vertical@300", "torsion@300"):
        se = res.info["rms_standard_error"][name]
        assert abs(res.rms[name] / spec.rms[name] - 1) < 3 * se + 0.01, name


# --------------------------------------------------------------------------- bad input


def test_bad_input_names_the_parameter():
    buf = Buffeting(SECTION_11A, thin_airfoil(), 1.22, FLAT, TURB_11A)
    with pytest.raises(ValueError, match="band.*does not cover the modes"):
        buf.spectral(30.0, band=(0.2, 1.0))
    with pytest.raises(ValueError, match="band.*does not cover the modes"):
        buf.covariance(30.0, band=(0.001, 0.2))
    with pytest.raises(ValueError, match="unstable"):
        buf.spectral(120.0)  # above the 1.1a flutter speed (77 m/s)
    with pytest.raises(ValueError, match="static coefficients missing.*dCm"):
        Buffeting(SECTION_11A, None, 1.22, {"Cd": 0, "dCd": 0, "Cl": 0, "dCl": 6.28, "Cm": 0},
                  TURB_11A)
    with pytest.raises(ValueError, match="coefficients"):
        Buffeting(SECTION_11A, None, 1.22, None, TURB_11A)
    with pytest.raises(ValueError, match="admittance"):
        Buffeting(SECTION_11A, None, 1.22, FLAT, TURB_11A, admittance="liepmann")
    with pytest.raises(ValueError, match="order too low"):
        Buffeting(SECTION_11A, None, 1.22, FLAT, TURB_11A, admittance="davenport").covariance(
            30.0, max_order=2)
    with pytest.raises(ValueError, match="nodes"):
        Buffeting(_two_mode_bridge(), None, 1.22, FLAT, TURB_11A).spectral(30.0, nodes=[700.0])
    with pytest.raises(ValueError, match="U"):
        buf.spectral(-5.0)
    with pytest.raises(ValueError, match="method"):
        buf.run(30.0, "montecarlo")


@pytest.mark.parametrize("nodes, match", [
    ([], r"nodes must be one or more positions along the span \[m\], x in \[0, 600\] m, "
         r"got (\[\]|\(\))"),
    ([True], r"nodes must be positions along the span \[m\], got True"),
    ([0.0, 600.0], r"nodes: 0.0 is where no mode moves the deck .* x in \[0, 600\] m"),
])
def test_response_positions_that_would_drop_every_response_are_refused(nodes, match):
    """nodes = [] and positions where every mode shape is 0 (the supports) gave an empty
    RMS line; True was taken as x = 1 m."""
    buf = Buffeting(_two_mode_bridge(), thin_airfoil(), 1.22, FLAT, TURB_11A, admittance="none")
    with pytest.raises(ValueError, match=match):
        buf.spectral(30.0, nodes=nodes)
    with pytest.raises(ValueError, match=match):
        Buffeting(_two_mode_bridge(), thin_airfoil(), 1.22, FLAT, TURB_11A, nodes=nodes)


@pytest.mark.parametrize("n_base, n_peak, named", [(1, 1, "n_base"), (400, 50, "n_peak"),
                                                   (0, 201, "n_base")])
def test_a_spectral_grid_too_coarse_to_converge_is_refused(n_base, n_peak, named):
    """spectral(15, n_base=1, n_peak=1) on 1.1a gave 0.823 m for 0.253: below (100, 51)
    the resonant peaks are not resolved; the minimum is within 1 % of a converged grid."""
    from indicial.wind.buffeting import GRID_MINIMUM

    buf = Buffeting(SECTION_11A, thin_airfoil(), 1.22, FLAT, TURB_11A)
    least = dict(zip(("n_base", "n_peak"), GRID_MINIMUM))[named]
    with pytest.raises(ValueError, match=rf"{named} must be an integer >= {least}, got"):
        buf.spectral(15.0, n_base=n_base, n_peak=n_peak)
    coarse = buf.spectral(15.0, n_base=GRID_MINIMUM[0], n_peak=GRID_MINIMUM[1]).rms
    fine = buf.spectral(15.0, n_base=1600, n_peak=801).rms
    for name in ("vertical", "torsion"):
        assert coarse[name] == pytest.approx(fine[name], rel=0.01)


def _case_with(tmp_path, name, old, new):
    import shutil

    from indicial.cases.bridges import shipped_bridge_cases

    src = shipped_bridge_cases()[name]
    shutil.copytree(src.parent, tmp_path / name)
    toml = tmp_path / name / src.name
    text = toml.read_text(encoding="utf-8")
    assert old in text
    toml.write_text(text.replace(old, new), encoding="utf-8")
    return toml


def test_case_file_static_and_nodes_are_checked(tmp_path):
    """An unknown key in [bridge.aerodynamics] static was ignored (a misspelt dCl would
    silently be missing), and nodes = [true] was x = 1: errors naming the file, the key
    and what is valid."""
    from indicial.cases.bridges import BridgeCaseError
    from indicial.cases.buffeting import read_buffeting_case

    toml = _case_with(tmp_path, "iabse-1.1c", "Cm = 0.028,", "Cm = 0.028, dCL = 4.0,")
    with pytest.raises(BridgeCaseError) as err:
        read_buffeting_case(toml)
    msg = str(err.value)
    assert str(toml) in msg and "unknown key 'bridge.aerodynamics.static.dCL'" in msg
    assert "valid: Cd, dCd, Cl, dCl, Cm, dCm, D" in msg
    toml = _case_with(tmp_path / "s", "iabse-1.1c", "static = {", "static = 3  # {")
    with pytest.raises(ValueError, match=r"static must be a table of Cd, dCd, Cl, dCl, Cm"):
        read_buffeting_case(toml)
    toml = _case_with(tmp_path / "b", "iabse-2a", "nodes = [0.0, -400.0]", "nodes = [true]")
    with pytest.raises(ValueError) as err:
        read_buffeting_case(toml)
    msg = str(err.value)
    assert str(toml) in msg and "[bridge.wind] nodes = [True]" in msg
    assert "must be positions along the span [m], got True" in msg


def test_cli_nodes_where_nothing_moves_is_an_error_before_the_output_folder(tmp_path, capsys):
    from indicial.cli.entry import main

    out = tmp_path / "buf"
    assert main(["buffeting", "iabse-2a", "--U", "15", "--method", "spectral", "--nodes",
                 "1348", "-1348", "--out", str(out), "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert "--nodes 1348 -1348" in err and "'1348' is where no mode moves the deck" in err
    assert not out.exists()


@pytest.mark.skipif(not SHARED.is_dir(), reason="needs ../shared/data/iabse-tg31")
def test_iabse_section_inputs_match_the_benchmark_file():
    import json

    data = json.loads((SHARED / "section-models.json").read_text())["11a"]
    assert data["masses"] == [SECTION_11A.m, SECTION_11A.I]
    assert data["f_Hz"] == [SECTION_11A.f_heave, SECTION_11A.f_torsion]
    sc = data["static_coefficients"]
    assert (sc["dCl"], sc["dCm"]) == (FLAT.dCl, FLAT.dCm)
    assert (data["wind"]["Iw"], data["wind"]["Lwx"]) == (TURB_11A.Iw, TURB_11A.Lw)


# --------------------------------------------------------------------------- CLI


def test_cli_buffeting_writes_rms_per_method_and_speed(tmp_path, capsys):
    import json

    from indicial.cli.entry import main

    out = tmp_path / "buf"
    status = main(["buffeting", "iabse-1.1a", "--U", "15", "30", "--method",
                   "spectral,covariance", "--out", str(out), "--no-plot"])
    assert status == 0
    data = json.loads((out / "buffeting.json").read_text())
    assert [(r["method"], r["U"]) for r in data["results"]] == [
        ("spectral", 15.0), ("covariance", 15.0), ("spectral", 30.0), ("covariance", 30.0)]
    assert set(data["results"][0]["rms"]) == {"vertical", "torsion"}
    assert data["units"]["rms"] == {"lateral": "m", "vertical": "m", "torsion": "rad"}
    s, c = data["results"][2]["rms"], data["results"][3]["rms"]
    assert c["vertical"] == pytest.approx(s["vertical"], rel=0.01)
    capsys.readouterr()
    for bad, named in ((["--method", "montecarlo"], "--method"), (["--Iw", "-0.1"], "--Iw")):
        with pytest.raises(SystemExit) as stop:
            main(["buffeting", "iabse-1.1a", "--U", "15", *bad])
        assert stop.value.code == 2
        assert named in capsys.readouterr().err


def test_cli_buffeting_json_is_buffeting_json_on_stdout(tmp_path, capsys):
    """Issue 21 item 18: --json prints buffeting.json (and nothing else) on stdout."""
    import json

    from indicial.cli.entry import main

    out = tmp_path / "buf"
    assert main(["buffeting", "iabse-1.1a", "--U", "15", "--method", "spectral", "--json",
                 "--out", str(out), "--no-plot"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out) == json.loads((out / "buffeting.json").read_text())
    assert "U = 15 m/s  spectral" in captured.err  # the rows go to standard error
    assert "the case's own load model" in captured.err
    assert json.loads(captured.out)["self_excited"] == {"model": None, "worst_misfit": None}


def test_cli_buffeting_rows_have_units_standard_error_and_the_fit_misfit(tmp_path, capsys):
    """Issue 21 item 18: every number with its unit, the time method's RMS with its relative
    standard error, and the fitted self-excited model's worst misfit as flutter says it."""
    import json
    import re

    from indicial.cli.entry import main

    out = tmp_path / "buf"
    assert main(["buffeting", "iabse-1.1c", "--U", "15", "--method", "spectral,time",
                 "--duration", "60", "--out", str(out), "--no-plot"]) == 0
    captured = capsys.readouterr()
    rows = [line for line in captured.out.splitlines() if line.startswith("U = ")]
    assert len(rows) == 2
    data = json.loads((out / "buffeting.json").read_text())
    spectral, timed = data["results"]
    for row, result in zip(rows, data["results"]):
        for name, value in result["rms"].items():
            unit = "rad" if name == "torsion" else "m"
            assert f"{name} {value:.4g} {unit}" in row
    se = timed["info"]["rms_standard_error"]
    for name in timed["rms"]:
        assert f"{timed['rms'][name]:.4g} {'rad' if name == 'torsion' else 'm'} +- " \
               f"{100 * se[name]:.2g} %" in rows[1]
    assert "+-" not in rows[0]
    worst = data["self_excited"]["worst_misfit"]
    assert worst is not None and 0 < worst
    said = re.search(r"worst misfit ([0-9.]+) %", captured.err)
    assert said and float(said.group(1)) == pytest.approx(100 * worst, abs=0.06)


def test_cli_buffeting_spectral_with_the_derivatives_themselves(tmp_path):
    import json

    from indicial.cases.buffeting import read_buffeting_case
    from indicial.cli.entry import main

    out = tmp_path / "buf"
    assert main(["buffeting", "iabse-1.1c", "--U", "45", "--method", "spectral",
                 "--aerodynamics", "derivatives", "--out", str(out), "--no-plot"]) == 0
    data = json.loads((out / "buffeting.json").read_text())
    assert data["spectral_aerodynamics"] == "derivatives"
    api = read_buffeting_case("iabse-1.1c").buffeting.spectral(45.0, aerodynamics="derivatives")
    for name, value in data["results"][0]["rms"].items():
        assert value == pytest.approx(api.rms[name], rel=1e-12), name


# --------------------------------------------------------------------------- IABSE 1.1a

#: IABSE TG3.1 step 1.1a published response spectra (the benchmark report, as encoded
#: in knutankv/wawi tests/test_IABSE_step11a.py::test_response_spectra): one-sided PSD
#: per Hz of the vertical motion [m^2/Hz] and of the torsion times B/2 [m^2/Hz] at
#: these frequencies [Hz], Davenport's admittance, flat plate without pitch inertia.
IABSE_11A_F = [0.001, 0.01, 0.052, 0.1, 0.2, 0.234, 0.278, 0.3, 0.35]
IABSE_11A_PSD = {
    15: ([1.24e-01, 1.19e-01, 1.37e-01, 4.09e+00, 5.66e-04, 1.75e-04, 2.15e-04, 2.18e-05, 7.02e-06],
         [2.53e-03, 2.39e-03, 1.56e-03, 1.85e-04, 4.94e-04, 9.05e-04, 7.07e-02, 1.02e-03, 5.71e-05]),
    45: ([5.60e+00, 5.40e+00, 7.45e+00, 3.43e+01, 3.41e-01, 2.50e-01, 1.67e-02, 5.85e-03, 2.78e-03],
         [1.15e-01, 1.08e-01, 8.46e-02, 1.55e-03, 2.85e-01, 1.11e+00, 7.06e-01, 1.52e-01, 2.07e-02]),
}


@pytest.mark.parametrize("U", sorted(IABSE_11A_PSD))
def test_iabse_11a_response_spectra_match_the_published_ones(U):
    from indicial.cases.buffeting import read_buffeting_case

    buf = read_buffeting_case("iabse-1.1a").buffeting  # shipped case, benchmark turbulence
    f = np.array(IABSE_11A_F)
    H = buf.frequency_response(f, float(U))
    S = np.einsum("fij,fjk,flk->fil", H, buf.load_psd(f, float(U)), H.conj()).real
    vert, tors = IABSE_11A_PSD[U]
    # within 5 %: the largest differences (3-4 %) sit on the heave resonance at 0.1 Hz,
    # where Jones' two-exponential Wagner function stands in for Theodorsen's C(k)
    np.testing.assert_allclose(S[:, 0, 0], vert, rtol=0.05)
    np.testing.assert_allclose(S[:, 1, 1] * (31.0 / 2) ** 2, tors, rtol=0.05)


def test_time_domain_refuses_a_wind_field_too_large_for_memory():
    buf = Buffeting(_two_mode_bridge(), None, 1.22, FLAT, Turbulence(0.1, 0.05, 200.0, 20.0),
                    gauss=4, subdivide=16)
    with pytest.raises(ValueError, match="duration.*GiB.*fewer points"):
        buf.time(20.0, duration=36000.0, dt=0.05)


def test_the_moved_names_are_still_reachable_where_they_were():
    # indicial.wind serves what it served (StaticCoefficients from aero, a lower layer);
    # indicial.wind.buffeting keeps the names it held; the case reader is in cases
    import indicial
    import indicial.wind as wind
    import indicial.wind.buffeting as buffeting
    from indicial.aero.static import StaticCoefficients as Static
    from indicial.cases import read_buffeting_case

    assert wind.StaticCoefficients is Static is indicial.StaticCoefficients
    assert indicial.read_buffeting_case is read_buffeting_case
    for n in wind._NAMES:
        assert getattr(wind, n) is not None
    for n in ("StaticCoefficients", "davenport_admittance", "sears", "span_points",
              "node_shapes", "CoherenceModel", "white_noise_covariance", "frequency_response",
              "derivative_frequency_response", "white_noise_response"):
        assert getattr(buffeting, n) is getattr(wind, n)
    assert callable(wind.coherence) and callable(wind.frequency_response)  # not modules
