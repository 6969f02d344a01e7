"""Buffeting answers that say when they cannot be trusted (issue 21, items 2 and 5).

* The time method's step: the simulated gusts stop at ``1 / (2 dt)`` and the forces are
  linear between steps, so a step coarse for the highest in-wind mode loses resonant
  response (IABSE 1.1a at 15 m/s, ``dt = 2`` s: torsion RMS 0.00123 against 0.00222 by
  the spectral method, while the record's standard error said 5 %). A step that does not
  resolve the modes is refused; the bias of an accepted one is reported and enters the
  reported error.
* The spectral grid near the flutter onset (a resonance narrower than the grid) and the
  gusts of a length scale far beyond the band (``Lw = 1e9`` m: spectral 17.6, covariance
  0.0065 against a quasi-static 0.15, with ``filter_error`` 1.4 %): the answer is
  checked and flagged (:class:`indicial.AccuracyWarning`, ``info``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from indicial import AccuracyWarning, Section, flutter_onset, thin_airfoil
from indicial.aero.static import StaticCoefficients
from indicial.cases.buffeting import read_buffeting_case
from indicial.wind.buffeting import Buffeting
from indicial.wind.turbulence import Turbulence

#: IABSE TG3.1 step 1.1a (section-models.json), as in tests/test_buffeting.py
SECTION_11A = Section(22740, 2.47e6, 0.1, 0.278, 0.003, 0.003, 31.0)
FLAT = StaticCoefficients(dCl=2 * np.pi, dCm=np.pi / 2)


def _buffeting(Lw=20.0):
    return Buffeting(SECTION_11A, thin_airfoil(), 1.22, FLAT,
                     Turbulence(Iu=0.0, Iw=0.05, Lu=200.0, Lw=Lw))


def _case():
    """The issue's case: ``indicial buffeting iabse-1.1a`` (its model and admittance)."""
    return read_buffeting_case("iabse-1.1a").buffeting


def test_time_method_refuses_a_step_that_does_not_resolve_the_modes():
    buf = _case()
    # f_max = 0.276 Hz at 15 m/s: dt = 2 s has its Nyquist frequency (0.25 Hz) below it
    with pytest.raises(ValueError, match=r"dt = 2 s does not resolve the modes.*"
                                         r"f_max = 0\.276 Hz.*1/\(10 f_max\) = 0\.3624 s"):
        buf.time(15.0, dt=2.0, duration=600.0)


def test_time_method_step_bias_is_reported_and_in_the_error():
    buf = _case()
    # the bias predicted for the step of the issue: torsion -44.5 %, vertical -10.5 %
    # (measured with 4 seeds of one hour: -45.9 % and -8.7 %)
    bias = buf.step_bias(15.0, 2.0)
    assert bias["torsion"] == pytest.approx(-0.445, abs=0.01)
    assert bias["vertical"] == pytest.approx(-0.105, abs=0.01)
    res = buf.time(15.0, dt=0.36, duration=900.0, seed=1)  # 10 steps a period: accepted
    b, se, err = (res.info[k]["torsion"] for k in ("rms_step_bias", "rms_standard_error",
                                                   "rms_error"))
    assert -0.04 < b < -0.015  # about -(pi f dt)^2 / 3
    assert err == pytest.approx(np.hypot(b, se)) and err > se
    # the default step keeps the bias within 1 %
    assert abs(buf.step_bias(15.0, 1 / (20 * 0.27595557))["torsion"]) < 0.01


def test_time_method_warns_when_the_step_outweighs_the_record():
    buf = _case()
    # one 10-hour record: standard error 1.7 %, the step's bias 2.7 %
    with pytest.warns(AccuracyWarning, match=r"dt = 0\.36 s biases the RMS of torsion by "
                                             r"-2\.7 %.*f_max = 0\.276 Hz"):
        buf.time(15.0, dt=0.36, duration=36000.0, seed=1)


def test_spectral_grid_check_flags_the_rms_just_below_the_onset():
    buf = _buffeting()
    Uf = flutter_onset(SECTION_11A, thin_airfoil(), 1.22).U
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        far = buf.spectral(0.9 * Uf)  # no warning where the grid has converged
    assert max(far.info["grid_error"].values()) < 1e-3
    # 1e-6 below the onset the default grid gives 50.6 (a fine grid 31.2): the check
    # moves it by 38 % and says so
    with pytest.warns(AccuracyWarning, match=r"RMS of (vertical|torsion) changes by .* on a "
                                             r"grid twice as fine"):
        near = buf.spectral(Uf * (1 - 1e-6))
    assert near.info["grid_error"]["torsion"] > 0.2
    assert near.info["rms_fine_grid"]["torsion"] < near.rms["torsion"]


def test_gusts_below_the_band_are_flagged_by_both_methods():
    quick = dict(tol=0.05, max_order=6)  # filters of 5 % (a quicker fit) show it as well
    normal = _buffeting()
    assert normal.spectral(15.0).info["gust_below_band"]["w"] < 1e-4
    assert normal.covariance(15.0, **quick).info["gust_below_band"]["w"] < 1e-4
    buf = _buffeting(Lw=1e9)  # the gusts lie at f ~ V / L = 1.5e-8 Hz, the band from 1e-4
    with pytest.warns(AccuracyWarning, match="w gusts' variance below the band"):
        spec = buf.spectral(15.0)
    with pytest.warns(AccuracyWarning, match="w gusts' variance below the band"):
        cov = buf.covariance(15.0, **quick)
    assert spec.info["gust_below_band"]["w"] > 1.0  # one trapezoid from f = 0: 1e4 sigma^2
    assert cov.info["gust_below_band"]["w"] > 0.9  # the filters leave out nearly all of it


def test_cli_buffeting_says_when_the_answer_cannot_be_trusted(tmp_path, capsys):
    import json

    from indicial.cli.entry import main

    out = tmp_path / "buf"
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # shown as the command shows them, not raised
        assert main(["buffeting", "iabse-1.1a", "--U", "15", "--method", "spectral", "--Lw",
                     "1e9", "--out", str(out), "--no-plot"]) == 0
    err = capsys.readouterr().err
    assert "warning: spectral at U = 15 m/s: the w gusts' variance below the band" in err
    info = json.loads((out / "buffeting.json").read_text())["results"][0]["info"]
    assert info["gust_below_band"]["w"] > 1.0
    assert set(info["grid_error"]) == {"vertical", "torsion"}
    # a step that does not resolve the modes is a usage error naming dt and f_max
    assert main(["buffeting", "iabse-1.1a", "--U", "15", "--method", "time", "--dt", "2",
                 "--out", str(tmp_path / "t"), "--no-plot"]) == 2
    assert "dt = 2 s does not resolve the modes" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()
