"""Turbulence spectra, coherence, shaping filters and simulated wind fields.

References for the numbers:
* the spectra's normalisation: each integrates to sigma^2 and has S(0) = 4 sigma^2 L / V
  (the definition of the integral length scale); von Karman's forms are the IABSE TG3.1
  benchmark's (``../shared/data/iabse-tg31/conventions.json``), Kaimal's u spectrum is
  EN 1991-1-4 Annex B (6.8 n / (1 + 10.2 n)^(5/3)) with the length scale L / 1.7;
* "a rational filter for the von Karman w spectrum within 2 % over fL/V in [1e-4, 1]
  needs order 3; with Davenport's chi^2 folded in, order 5" (``shared/design/
  full-bridge.md``, found by an independent re-implementation);
* the simulated field against its target PSD and coherence within the sampling error
  of Welch estimates (chi-square with 2 x segments degrees of freedom).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import csd, welch

from indicial.wind.admittance import davenport_admittance
from indicial.wind.turbulence import (
    SPECTRA,
    Turbulence,
    coherence,
    fit_filter,
    reduced_spectrum,
    shaping_filter,
    simulate_wind,
    spectrum,
)

TURB = Turbulence(Iu=0.1, Iw=0.05, Lu=200.0, Lw=20.0)  # IABSE TG3.1 step 2a


@pytest.mark.parametrize("kind", SPECTRA)
@pytest.mark.parametrize("component", ["u", "w"])
def test_spectra_integrate_to_the_variance_with_the_integral_scale(kind, component):
    V, I, L = 30.0, 0.08, 50.0
    var, _ = quad(lambda f: float(spectrum(f, V, I, L, component, kind)), 0, np.inf,
                  limit=400)
    # the benchmark's rounded constants (70.8, 283.2, 755.2) make von Karman's integral
    # 1 - 1.4e-4 of sigma^2; Kaimal's are exact
    assert var == pytest.approx((I * V) ** 2, rel=2e-4 if kind == "von_karman" else 1e-6)
    assert float(spectrum(0.0, V, I, L, component, kind)) == pytest.approx(
        4 * (I * V) ** 2 * L / V, rel=1e-12)


def test_von_karman_is_the_benchmark_formula_and_kaimal_the_eurocode_one():
    f = np.geomspace(1e-3, 2.0, 9)
    V, s, L = 45.0, 2.25, 20.0
    fh = f * L / V
    bench_w = s**2 * 4 * fh * (1 + 755.2 * fh**2) / (1 + 283.2 * fh**2) ** (11 / 6) / f
    np.testing.assert_allclose(spectrum(f, V, s / V, L, "w"), bench_w, rtol=1e-12)
    bench_u = s**2 * 4 * fh / (1 + 70.8 * fh**2) ** (5 / 6) / f
    np.testing.assert_allclose(spectrum(f, V, s / V, L, "u"), bench_u, rtol=1e-12)
    nE = f * (L / 1.7) / V  # EN 1991-1-4 B.1 with its length scale L_E = L / 1.7
    en = s**2 * 6.8 * nE / (1 + 10.2 * nE) ** (5 / 3) / f
    np.testing.assert_allclose(spectrum(f, V, s / V, L, "u", "kaimal"), en, rtol=1e-12)


def test_davenport_coherence():
    assert float(coherence(0.2, 0.0, 30.0, 10.0)) == 1.0
    assert float(coherence(0.2, -15.0, 30.0, 10.0)) == pytest.approx(np.exp(-1.0))
    assert TURB.coherence("w", 0.1, 20.0, 30.0) == pytest.approx(np.exp(-6.5 * 0.1 * 20 / 30))


def test_w_filter_needs_order_3_and_5_with_davenport():
    fit = fit_filter(lambda n: reduced_spectrum(n, "w"), (1e-4, 1.0))
    assert fit.order == 3 and fit.max_error < 0.02
    B_over_L = 31.0 / 20.0
    fit5 = fit_filter(lambda n: reduced_spectrum(n, "w") * davenport_admittance(n * B_over_L) ** 2,
                      (1e-4, 1.0))
    assert fit5.order == 5 and fit5.max_error < 0.02


def test_shaping_filter_statespace_has_the_target_spectrum_and_variance():
    V = 30.0
    sys, fit = shaping_filter(TURB, "w", V, (1e-4, 5.0))
    f = np.geomspace(1e-4, 5.0, 50)
    eye = np.eye(sys.nstates)  # the realisation's own transfer function C (sI - A)^-1 B
    H = np.array([(sys.C @ np.linalg.solve(2j * np.pi * fk * eye - sys.A, sys.B))[0, 0]
                  for fk in f])
    np.testing.assert_allclose(np.abs(H) ** 2, TURB.psd("w", f, V), rtol=fit.max_error + 1e-9)
    # variance from the Lyapunov equation of the filter driven by unit one-sided white noise
    from scipy.linalg import solve_continuous_lyapunov

    P = solve_continuous_lyapunov(sys.A, -0.5 * sys.B @ sys.B.T)
    var = float((sys.C @ P @ sys.C.T)[0, 0])
    assert var == pytest.approx(TURB.sigma("w", V) ** 2, rel=0.03)


def test_filter_order_too_low_is_refused():
    with pytest.raises(ValueError, match="order too low.*order 1"):
        fit_filter(lambda n: reduced_spectrum(n, "w"), (1e-4, 1.0), order=1)
    with pytest.raises(ValueError, match="band"):
        fit_filter(lambda n: reduced_spectrum(n, "w"), (1.0, 1e-4))
    with pytest.raises(ValueError, match="tol"):
        fit_filter(lambda n: reduced_spectrum(n, "w"), (1e-4, 1.0), tol=-0.1)


@pytest.mark.parametrize("kw, name", [
    ({"Iu": -0.1}, "Iu"), ({"Lw": 0.0}, "Lw"), ({"Lu": -5.0}, "Lu"), ({"Cw": -1.0}, "Cw"),
    ({"kind": "davenport"}, "kind"),
])
def test_bad_turbulence_names_the_parameter(kw, name):
    args = dict(Iu=0.1, Iw=0.05, Lu=200.0, Lw=20.0) | kw
    with pytest.raises(ValueError, match=name):
        Turbulence(**args)


def test_bad_spectrum_inputs():
    with pytest.raises(ValueError, match="intensity"):
        spectrum(0.1, 30.0, -0.1, 20.0, "w")
    with pytest.raises(ValueError, match="length"):
        spectrum(0.1, 30.0, 0.1, -20.0, "w")
    with pytest.raises(ValueError, match="component"):
        spectrum(0.1, 30.0, 0.1, 20.0, "v")


def test_wind_field_is_seeded_and_has_the_target_spectrum_and_coherence():
    V, dx = 30.0, 20.0
    a = simulate_wind(TURB, V, [0.0, dx], 7200.0, 0.5, seed=7)
    b = simulate_wind(TURB, V, [0.0, dx], 7200.0, 0.5, seed=7)
    np.testing.assert_array_equal(a.w, b.w)
    # variance of the record: sum_j S(f_j) df exactly in expectation; sample within 10 %
    nper = 1024
    for comp, series in (("u", a.u), ("w", a.w)):
        f, p = welch(series, fs=2.0, nperseg=nper, axis=-1)
        band = (f > 0.01) & (f < 0.5)
        target = TURB.psd(comp, f[band], V)
        ratio = p[:, band].mean(axis=0) / target
        # Welch: 2 points x ~27 segments (50 % overlap) -> relative s.e. about 0.14 per
        # frequency; averaged over the band's ~250 frequencies (correlated by the window),
        # the mean ratio is within a few per cent
        assert abs(ratio.mean() - 1) < 0.05, comp
        assert abs(np.median(ratio) - 1) < 0.1, comp
    f, p00 = welch(a.w[0], fs=2.0, nperseg=nper)
    _, p11 = welch(a.w[1], fs=2.0, nperseg=nper)
    _, p01 = csd(a.w[0], a.w[1], fs=2.0, nperseg=nper)
    sel = (f > 0.01) & (f < 0.15)
    root_coh = (p01.real / np.sqrt(p00 * p11))[sel]
    expected = np.exp(-TURB.Cw * f[sel] * dx / V)
    assert np.abs(root_coh - expected).mean() < 0.08
    # its decay: averaged over three sub-bands, within 0.06 of the target's averages
    for part_est, part_exp in zip(np.array_split(root_coh, 3), np.array_split(expected, 3)):
        assert abs(part_est.mean() - part_exp.mean()) < 0.06


def test_wind_field_bad_input():
    with pytest.raises(ValueError, match="f_max"):
        simulate_wind(TURB, 30.0, [0.0], 100.0, 0.5, f_max=2.0)
    with pytest.raises(ValueError, match="duration"):
        simulate_wind(TURB, 30.0, [0.0], -1.0, 0.5)
    with pytest.raises(ValueError, match="V"):
        simulate_wind(TURB, -30.0, [0.0], 100.0, 0.5)
