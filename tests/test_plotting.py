"""Plots draw what they are given, return their axes, and keep matplotlib out of ``import``.

Each test reads the data back from the lines drawn and compares it with the result
object it came from, so a plot that shows the wrong branch or the wrong sign fails.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from indicial import flutter_onset, plotting, presets  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def onset():
    return flutter_onset(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, presets.RHO,
                         U_max=25.0, n_grid=60)


def test_import_does_not_import_matplotlib():
    code = ("import sys, indicial; indicial.Section; indicial.flutter_onset; "
            "import indicial.cases.sections, indicial.cli.flutter, indicial.cli.simulate, indicial.cli.fit, indicial.workflows.figures; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_plot_sweep_draws_both_branches(onset):
    ax_f, ax_d = plotting.plot_sweep(onset.sweep, label="ss")
    lines = {ln.get_label(): ln for ln in ax_f.get_lines()}
    np.testing.assert_array_equal(lines["ss: heave"].get_ydata(), onset.sweep.frequency[0])
    np.testing.assert_array_equal(lines["ss: torsion"].get_xdata(), onset.sweep.U)
    damping = {ln.get_label(): ln for ln in ax_d.get_lines()}
    np.testing.assert_allclose(damping["ss: torsion"].get_ydata(), 100 * onset.sweep.damping[1])


def test_plot_flutter_marks_the_onset_and_overlays(onset):
    axes = onset.plot()  # FlutterResult.plot delegates here
    ax_f, ax_d = axes
    marker = [ln for ln in ax_f.get_lines() if ln.get_label().startswith("state-space: onset")]
    assert len(marker) == 1
    assert marker[0].get_xdata()[0] == pytest.approx(onset.U)
    assert marker[0].get_ydata()[0] == pytest.approx(onset.f)
    n = len(ax_f.get_lines())
    plotting.plot_flutter(onset, axes, label="again", linestyle="--")
    assert len(ax_f.get_lines()) > n  # drawn on the same axes


def test_focus_damping_shows_the_zero_crossing(onset):
    """Streamlined model (Tables 2-3): torsion crosses zero at 15.25 m/s while heave
    damping climbs past 30 %; the panel is scaled to the torsion branch and 0, heave
    clipped (and said so), instead of squashing the crossing."""
    axes = plotting.plot_flutter(onset)
    d = 100 * onset.sweep.damping
    assert onset.branch == "torsion" and np.nanmax(d[0]) > 30
    assert plotting.focus_damping(axes[1], [onset]) is True
    lo, hi = axes[1].get_ylim()
    assert lo < np.nanmin(d[1]) and np.nanmax(d[1]) < hi < np.nanmax(d[0])
    assert lo < 0 < hi and (hi - lo) < 2 * (np.nanmax(d[1]) - np.nanmin(d[1]))
    assert "others clipped" in axes[1].texts[-1].get_text()


def test_plot_derivatives_model_and_measured():
    U_red = np.linspace(1.0, 10.0, 7)
    measured = presets.BLUFF_MODEL_1.derivatives(U_red)
    axes = plotting.plot_derivatives(presets.BLUFF_MODEL_1, measured, names=("A1", "A2"))
    assert len(axes) == 2
    model_line, points = [ln for ln in axes[1].get_lines() if ln.get_label() in
                          ("model", "measured")]
    np.testing.assert_array_equal(points.get_ydata(), measured.A2)
    # the curve passes through the points it was evaluated from
    np.testing.assert_allclose(np.interp(U_red, model_line.get_xdata(), model_line.get_ydata()),
                               measured.A2, atol=2e-3 * abs(measured.A2).max())


def test_plot_indicial_functions_with_wagner():
    ax = plotting.plot_indicial_functions({"Phi_Ma": presets.BLUFF_MODEL_2.moment_torsion},
                                          s_max=10.0)
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    # Phi(0) = a0 - sum a_i (Table 8: 1 - 6.6924 + 5.6613) and Wagner's Phi(0) = 1/2
    assert lines["Phi_Ma"].get_ydata()[0] == pytest.approx(1 - 6.6924 + 5.6613)
    assert lines["Wagner (Jones)"].get_ydata()[0] == pytest.approx(0.5)


def test_plot_response_and_psd():
    from indicial.analysis.response import simulate

    r = simulate(presets.BLUFF_SECTION, presets.BLUFF_MODEL_2, 5.0, presets.RHO, 1.0, 2e-3,
                 x0=(0.0, 0.01, 0.0, 0.0))
    axes = r.plot(signals=("alpha", "moment"))
    assert len(axes) == 2
    np.testing.assert_array_equal(axes[1].get_lines()[0].get_ydata(), r.moment)
    f = np.linspace(0.0, 10.0, 11)
    ax = plotting.plot_psd(f, {"a": f**2, "b": f}, marks=[3.0], logy=True)
    a = [ln for ln in ax.get_lines() if ln.get_label() == "a"][0]
    assert a.get_ydata().max() == pytest.approx(1.0)  # normalised to a peak of 1


@pytest.mark.parametrize("call, match", [
    (lambda: plotting.plot_derivatives(presets.BLUFF_MODEL_1, names=("H5",)), "names must be"),
    (lambda: plotting.plot_psd([1.0, 2.0], [1.0]), "one value per frequency"),
    (lambda: plotting.plot_indicial_functions([1, 2]), "mapping label"),
    (lambda: plotting.plot_sweep(None, axes=[None]), "axes must hold 2"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_plot_benchmark_reads_the_bench_result():
    result = {
        "lengths": [{"steps": 100, "recursive_time": 0.01, "history_time": 0.02},
                    {"steps": 1000, "recursive_time": 0.05, "history_time": None}],
        "convergence": [{"integrator": "rk4", "beta": None, "dt": d, "max_difference": d}
                        for d in (1e-3, 5e-4)],
    }
    ax_t, ax_c = plotting.plot_benchmark(result)
    lines = {ln.get_label(): ln for ln in ax_t.get_lines()}
    np.testing.assert_array_equal(lines["recursive (state space)"].get_ydata(), [0.01, 0.05])
    assert np.isnan(lines["history (full convolution)"].get_ydata()[1])  # skipped length
    rk4 = [ln for ln in ax_c.get_lines() if ln.get_label() == "rk4"][0]
    np.testing.assert_array_equal(rk4.get_xdata(), [5e-4, 1e-3])
