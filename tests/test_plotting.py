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


# ------------------------------------------------- issue 21 item 24: what the figures say


def _result(method, U, f, branches, n=30, real_from=None):
    """A FlutterResult on a synthetic sweep: branch k at frequency 0.1 (k + 1) Hz, the
    last one non-oscillatory (0 Hz, damping +1 then -1) from index ``real_from``."""
    from indicial.analysis.flutter_results import FlutterResult, FlutterSweep

    Us = np.linspace(1.0, 100.0, n)
    freq = np.array([np.full(n, 0.1 * (k + 1)) for k in range(len(branches))])
    damp = np.array([0.01 + 0.001 * Us for _ in branches])
    damp[0] = 0.02 - 0.02 * Us / U  # crosses zero at U
    if real_from is not None:
        freq[-1, real_from:] = 0.0
        damp[-1, real_from:] = 1.0
        damp[-1, real_from + 3:] = -1.0
    sweep = FlutterSweep(U=Us, frequency=freq, damping=damp, branches=tuple(branches))
    return FlutterResult(True, U, f, U / f, "flutter", branches[0], None, None, None, method,
                         (1.0, 100.0), sweep, "")


@pytest.mark.parametrize("n_branches", [2, 12])
def test_both_onsets_are_in_the_legend_and_the_p_k_marker_is_not_hidden(n_branches):
    """The p-k onset of a bridge was missing from the legend (legend=False for the second
    method), and drawn as the same filled circle under the state-space one."""
    names = [f"mode {k + 1}" for k in range(n_branches)]
    ss, pk = _result("state-space", 70.1, 0.22, names), _result("p-k", 69.9, 0.22, names)
    fig, axes = plt.subplots(2, 1)
    for r, style in zip((ss, pk), ("-", "--")):
        plotting.plot_flutter(r, axes, linestyle=style, legend=False)
    plotting.flutter_legend(axes[0], [ss, pk])
    texts = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert "state-space: onset 70.10 m/s, 0.22 Hz" in texts
    assert "p-k: onset 69.90 m/s, 0.22 Hz" in texts
    if n_branches > 10:  # a bridge: each branch once, the line styles tell the methods
        assert [t for t in texts if "onset" not in t] == names
    marks = {ln.get_label().split(":")[0]: ln for ln in axes[0].get_lines()
             if ": onset " in ln.get_label()}
    s, p = marks["state-space"], marks["p-k"]
    assert s.get_marker() != p.get_marker()
    assert p.get_markerfacecolor() == "none" and p.get_markersize() > s.get_markersize()
    assert p.get_zorder() >= s.get_zorder()


def test_non_oscillatory_roots_are_a_mark_of_their_own():
    """A real root (0 Hz, damping +-100 %) was drawn as part of its branch's line: a line
    along 0 Hz and vertical strokes to +-100 % on the damping axes."""
    r = _result("state-space", 70.0, 0.2, ["heave", "torsion", "vertical 2"], real_from=10)
    axes = plotting.plot_flutter(r, legend=False)
    plotting.flutter_legend(axes[0], [r])
    line_f = next(ln for ln in axes[0].get_lines() if ln.get_label() == "state-space: vertical 2")
    line_d = next(ln for ln in axes[1].get_lines() if ln.get_label() == "state-space: vertical 2")
    assert np.isnan(line_f.get_ydata()[10:]).all() and np.isnan(line_d.get_ydata()[10:]).all()
    np.testing.assert_array_equal(line_f.get_ydata()[:10], r.sweep.frequency[2, :10])
    marks = [ln for ln in axes[0].get_lines() if ln.get_marker() == "x"]
    assert len(marks) == 1 and marks[0].get_label() == plotting.NON_OSCILLATORY
    np.testing.assert_array_equal(marks[0].get_xdata(), r.sweep.U[10:])
    assert (marks[0].get_ydata() == 0).all()
    texts = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert texts[-1] == plotting.NON_OSCILLATORY and "0 Hz" in texts[-1]


def test_bridge_title_under_modes_names_the_modes_drawn():
    """--modes 3,9 on iabse-2a kept the description's '12 dry modes' as the title."""
    from indicial.cases.sections import read_case
    from indicial.cli.flutter import _title
    from indicial.workflows.flutter import flutter_structure

    case = read_case("iabse-2a")
    title = _title(case, flutter_structure(case, None, (3, 9)))
    assert title == "iabse-2a: mode 3, mode 9 only (--modes 3,9 of the case's 12)"
    assert case.description not in title
    assert _title(case, flutter_structure(case, 0.01, None)) == f"iabse-2a: {case.description}"


def test_buffeting_psd_figure_units_speeds_colours_and_decades():
    """buffeting-psd.png: units only in the title, 'U = 15' without a unit, 14 decades on
    the y axis, a different colour for the spectral and the time PSD at one speed."""
    from indicial.cli.buffeting import PSD_DECADES, _plot
    from indicial.wind.buffeting import BuffetingResult

    f, f_welch = np.logspace(-4, 1, 200), np.logspace(-2, 1, 50)

    def psd(scale, f):
        return {"vertical": scale / (1 + (f / 0.1) ** 8), "torsion": 1e-4 * scale / (1 + f ** 8)}

    results = [BuffetingResult("spectral", 15.0, {}, f=f, psd=psd(1.0, f)),
               BuffetingResult("covariance", 15.0, {}),
               BuffetingResult("time", 15.0, {}, f=f_welch, psd=psd(1.1, f_welch)),
               BuffetingResult("spectral", 30.0, {}, f=f, psd=psd(10.0, f)),
               BuffetingResult("time", 30.0, {}, f=f_welch, psd=psd(9.0, f_welch))]
    assert np.log10(psd(1.0, f)["vertical"].max() / psd(1.0, f)["vertical"].min()) > 14
    fig = _plot(results, "deck")
    ax_v, ax_t = fig.axes
    assert ax_v.get_ylabel() == "vertical PSD [m\u00b2/Hz]"
    assert ax_t.get_ylabel() == "torsion PSD [rad\u00b2/Hz]"
    assert ax_t.get_xlabel() == "frequency f [Hz]"
    assert "[m" not in ax_v.get_title()
    labels = [t.get_text() for t in ax_v.get_legend().get_texts()]
    assert labels == ["U = 15 m/s, spectral", "U = 15 m/s, time (Welch)",
                      "U = 30 m/s, spectral", "U = 30 m/s, time (Welch)"]
    for ax in (ax_v, ax_t):
        lo, hi = ax.get_ylim()
        assert np.log10(hi / lo) <= PSD_DECADES + 1
        colours = {ln.get_label(): ln.get_color() for ln in ax.get_lines()}
        if ax is ax_v:
            assert colours["U = 15 m/s, spectral"] == colours["U = 15 m/s, time (Welch)"]
            assert colours["U = 30 m/s, spectral"] == colours["U = 30 m/s, time (Welch)"]
            assert colours["U = 15 m/s, spectral"] != colours["U = 30 m/s, spectral"]
