"""Spectra, decay rates and the time-domain flutter onset, on the paper's behaviours.

Reference numbers: the eigenvalues of the state-space model (computed here, and
listed in ``docs/conventions.rst``: 6.02 and 7.77 Hz at 11.69 m/s) and the
paper's Sec. 6-7 (Figs. 4, 5, 10; Tables 4 and 10). The simulations use the exact
recursive engine, so a long record (fine PSD resolution) costs milliseconds.
"""

from __future__ import annotations

import numpy as np
import pytest

from indicial import flutter_onset, presets, simulate
from indicial.analysis.postprocess import (
    Spectrum,
    decay_rate,
    dominant_frequencies,
    psd,
    time_domain_onset,
)
from indicial.analysis.statespace import assemble

RHO = presets.RHO


def eigen_modes(section, model, U):
    """Oscillatory eigenvalues (Im > 0) of A(U), least damped first."""
    lam = np.linalg.eigvals(assemble(section, model, RHO).A(U))
    lam = lam[lam.imag > 1e-6 * np.abs(lam)]
    return lam[np.argsort(-lam.real)]


@pytest.mark.parametrize("zeta, f", [(0.0, 6.0), (0.02, 7.0), (0.1, 5.0), (-0.005, 7.3)])
def test_decay_rate_of_a_damped_oscillation(zeta, f):
    """x = exp(-zeta w t) cos(w_d t + phi): extrema ratios are exp(sigma pi / w_d)."""
    t = np.arange(20000) * 1e-3
    w = 2 * np.pi * f
    wd = w * np.sqrt(1 - zeta**2)
    x = np.exp(-zeta * w * t) * np.cos(wd * t + 0.3)
    d = decay_rate(t, x, start=0.0)
    assert d.rate == pytest.approx(-zeta * w, abs=1e-4 * w)
    assert d.damping_ratio == pytest.approx(zeta, abs=1e-4)
    assert d.frequency == pytest.approx(wd / (2 * np.pi), rel=1e-3)


def test_dominant_frequencies_between_bins():
    rng = np.random.default_rng(5)
    dt = 2e-3
    t = np.arange(30000) * dt
    x = np.sin(2 * np.pi * 6.016 * t) + 0.4 * np.sin(2 * np.pi * 7.773 * t + 1.0)
    x += 0.01 * rng.standard_normal(t.size)
    spec = psd(x, dt)
    assert isinstance(spec, Spectrum) and spec.frequency[-1] == pytest.approx(250.0)
    f = dominant_frequencies(spec, 2, f_min=1.0, f_max=20.0)
    np.testing.assert_allclose(f, [6.016, 7.773], rtol=1e-3)


def test_fig4_psd_peaks_at_the_eigen_frequencies():
    """Paper Fig. 4, U = 11.69 m/s, B/D = 12.5: the PSD peaks of heave and torsion
    within 1 % of the eigen-frequencies (6.02 and 7.77 Hz, model.md; the paper's own
    simulation gave 5.98 and 7.81 Hz)."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    lam = eigen_modes(s, m, 11.69)
    f_eig = np.sort(lam.imag / (2 * np.pi))
    np.testing.assert_allclose(f_eig, [6.02, 7.77], atol=0.005)
    r = simulate(s, m, 11.69, RHO, 60.0, 1e-3, (0.01, 0.01, 0.0, 0.0))
    # Both modes show in both motions (the paper's "energy exchange"): the two highest
    # peaks of each PSD are the two eigen-frequencies.
    for signal in (r.y, r.alpha):
        f = np.sort(dominant_frequencies(psd(signal, r.dt), 2, f_min=1.0))
        np.testing.assert_allclose(f, f_eig, rtol=0.01)
    assert decay_rate(r.t, r.alpha).rate < 0  # pre-critical: damped


def test_fig5_coupled_flutter_locks_to_one_frequency_and_grows():
    """Paper Fig. 5, U = 15.54 m/s (above this model's onset 15.25 m/s): heave and
    torsion lock to one frequency near 7.3 Hz (paper: 7.32 Hz, Table 4 c) and grow
    at the rate of the unstable eigenvalue."""
    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    r = simulate(s, m, 15.54, RHO, 60.0, 1e-3, (0.01 * s.b, 0.01, 0.0, 0.0))
    f_y = dominant_frequencies(psd(r.y, r.dt), 1, f_min=1.0)[0]
    f_a = dominant_frequencies(psd(r.alpha, r.dt), 1, f_min=1.0)[0]
    assert f_y == pytest.approx(f_a, rel=1e-3)
    assert f_a == pytest.approx(7.32, rel=0.01)
    lam = eigen_modes(s, m, 15.54)[0]
    assert lam.real > 0
    dy, da = decay_rate(r.t, r.y), decay_rate(r.t, r.alpha)
    assert dy.rate == pytest.approx(lam.real, rel=0.01)
    assert da.rate == pytest.approx(lam.real, rel=0.01)
    assert da.frequency == pytest.approx(lam.imag / (2 * np.pi), rel=1e-3)


def test_fig10_one_group_diverges_two_groups_near_neutral():
    """Paper Fig. 10, B/D = 5 at 7.20 m/s: the one-group model (Tables 6-7, onset
    5.35 m/s) diverges strongly; the two-group model (Tables 8-9, onset 7.20 m/s) is
    close to neutral torsional flutter. Damping ratios match the eigenvalues."""
    s = presets.BLUFF_SECTION
    x0 = (0.01 * s.b, 0.01, 0.0, 0.0)
    out = {}
    for key, model in (("one", presets.BLUFF_MODEL_1), ("two", presets.BLUFF_MODEL_2)):
        r = simulate(s, model, 7.20, RHO, 60.0, 1e-3, x0)
        d = decay_rate(r.t, r.alpha)
        lam = eigen_modes(s, model, 7.20)[0]
        assert d.damping_ratio == pytest.approx(-lam.real / abs(lam), abs=2e-5)
        assert d.frequency == pytest.approx(lam.imag / (2 * np.pi), rel=1e-3)
        out[key] = d
    assert out["one"].damping_ratio < -0.005 and out["one"].rate > 0.3
    assert abs(out["two"].damping_ratio) < 0.001
    # torsional flutter: the torsion frequency is untouched by the heave one (Fig. 12)
    assert out["two"].frequency == pytest.approx(7.36, rel=0.01)


@pytest.mark.parametrize("key", list(presets.CASES))
def test_time_domain_onset_agrees_with_eigenvalue_onset(key):
    """Tables 4 (c) and 10 (c, d): the paper's time-domain search and the state-space
    eigenvalue onset agree within 1 % (they are two methods on one model)."""
    case = presets.CASES[key]
    eig = flutter_onset(case.section, case.model, RHO)
    td = time_domain_onset(case.section, case.model, RHO)
    assert td.found
    assert td.U == pytest.approx(eig.U, rel=0.01)
    assert td.f == pytest.approx(eig.f, rel=0.01)
    assert td.sweep_rate[-1] > 0 and np.all(td.sweep_rate[:-1] <= 0)


def test_time_domain_onset_not_found_below_range():
    case = presets.CASES["streamlined"]
    r = time_domain_onset(case.section, case.model, RHO, U_max=12.0, n_grid=4)
    assert not r.found and r.U is None and "decays" in r.message


@pytest.mark.parametrize("call, match", [
    (lambda: psd(np.zeros(4), 1e-3), "at least 8 samples"),
    (lambda: psd(np.zeros(100), 0.0), "dt must be > 0"),
    (lambda: psd(np.zeros(100), 1e-3, nperseg=200), r"nperseg must be an integer in \[8, 100\]"),
    (lambda: psd(np.zeros(100), 1e-3, nperseg=32, nfft=16), "nfft must be an integer >= nperseg"),
    (lambda: psd([0.0] * 50 + [np.nan] * 50, 1e-3), "signal must be finite"),
    (lambda: dominant_frequencies(np.zeros(10)), "spectrum must be a Spectrum"),
    (lambda: dominant_frequencies(psd(np.ones(100), 1e-3), 0), "n must be an integer >= 1"),
    (lambda: dominant_frequencies(psd(np.ones(100), 1e-3), 1, f_min=5.0, f_max=2.0),
     "f_max must exceed f_min"),
    (lambda: decay_rate(np.arange(10.0), np.ones(11)), "same length"),
    (lambda: decay_rate(np.arange(100.0), np.arange(100.0)), "needs at least 4"),
    (lambda: decay_rate(np.arange(100.0), np.sin(np.arange(100.0)), start=1.0),
     r"start must lie in \[0, 1\)"),
    (lambda: time_domain_onset(None, presets.STREAMLINED_MODEL, RHO), "section must be a Section"),
    (lambda: time_domain_onset(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, RHO,
                               n_grid=2), "n_grid must be an integer >= 3"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ----------------------------------------------------------------- issue 13 items 13-15


def test_time_domain_onset_refuses_U_with_what_to_do():
    """Issue 13 item 14: U=... failed with "simulate() got multiple values for argument"."""
    from indicial import presets
    from indicial.analysis.postprocess import time_domain_onset

    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    with pytest.raises(ValueError, match=r"sweeps the wind speed, so U = 12.0 cannot be given: "
                                         r"set the sweep with U_max and n_grid"):
        time_domain_onset(s, m, 1.25, U=12.0)
    with pytest.raises(ValueError, match=r"unknown option\(s\) windw; the options passed"):
        time_domain_onset(s, m, 1.25, windw=1.0)


def test_time_domain_onset_points_flutter_derivatives_to_eigen_flutter():
    """Issue 13 item 15: flutter derivatives where a load model is needed."""
    from indicial import flat_plate_derivatives, presets
    from indicial.analysis.postprocess import time_domain_onset

    fd = flat_plate_derivatives(np.linspace(1.0, 20.0, 20))
    with pytest.raises(ValueError, match=r"got FlutterDerivatives: use eigen_flutter\(.*"
                                         r"fit_indicial"):
        time_domain_onset(presets.STREAMLINED_SECTION, fd, 1.25)


def test_results_print_in_one_line():
    """Issue 13 item 13: print(FlutterResult) dumped over 100 lines of arrays."""
    from indicial import flutter_onset, presets, simulate
    from indicial._support import reprs as _repr
    from indicial.analysis.postprocess import OnsetResult

    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    text = _repr.flutter_result(flutter_onset(s, m, 1.25))
    assert text.startswith("FlutterResult(state-space: flutter of the torsion branch at U = ")
    text = _repr.response(simulate(s, m, 11.69, 1.25, 1.0, 1e-3, x0=(0.0, 0.01, 0.0, 0.0)))
    assert text.startswith("Response(recursive, U = 11.69 m/s, 1001 samples, t = 0-1 s")
    onset = OnsetResult(True, 15.2, 7.3, np.linspace(1, 15, 5), np.zeros(5), "recursive", "")
    assert repr(onset) == ("OnsetResult(recursive: free responses stop decaying at U = 15.2 "
                           "m/s, f = 7.3 Hz; 5 runs, 1-15 m/s)")
    for line in (text, repr(onset)):
        assert "\n" not in line and len(line) < 200
