"""The ``indicial`` command driven as a user drives it: a subprocess per command.

Numbers checked: the paper's Table 4 (c) and Table 10 (d) onsets (Costa & Borri 2006,
doi:10.1016/j.jweia.2006.06.004: 15.35 m/s, 7.32 Hz and 7.20 m/s, 7.36 Hz) within the 1 %
that ``docs/conventions.rst`` records for this model with rho = 1.25; state-space and
p-k agree with each other; a fit of the Tables 8-9 model's own derivatives gives back its
onset. Bad case files give one line on stderr, exit status 2 and no traceback.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from indicial import presets

_SCRIPT = Path(sys.executable).with_name("indicial")
COMMAND = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "indicial.cli"]


def indicial(*args, cwd=None):
    return subprocess.run(COMMAND + [str(a) for a in args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def _files_ok(data):
    for f in data["files"]:
        assert Path(f).is_file() and Path(f).stat().st_size > 0, f


def test_help_lists_the_subcommands():
    out = indicial("--help")
    assert out.returncode == 0
    for name in ("reproduce", "flutter", "simulate", "fit"):
        assert name in out.stdout


def test_flutter_both_methods_json(tmp_path):
    out = indicial("flutter", "streamlined", "--method", "both", "--n-grid", "80", "--json",
                   "--out", tmp_path / "o", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    ss, pk = data["results"]
    assert (ss["method"], pk["method"]) == ("state-space", "p-k")
    assert ss["U"] == pytest.approx(15.35, rel=0.01) and ss["f"] == pytest.approx(7.32, rel=0.01)
    assert pk["U"] == pytest.approx(ss["U"], rel=1e-4) and pk["f"] == pytest.approx(ss["f"],
                                                                                   rel=1e-4)
    _files_ok(data)
    assert data["units"]["heave_torsion_ratio"] == "m/rad" and data["units"]["phase"][:3] == "deg"
    with open(tmp_path / "o" / "sweep.csv") as fh:
        assert next(csv.reader(fh))[:3] == ["method", "U [m/s]", "f_heave [Hz]"]
    assert [p.name for p in tmp_path.iterdir()] == ["o"]  # wrote only into --out
    assert "indicial flutter:" in out.stderr  # progress on stderr, not in the JSON


def test_simulate_recursive_and_history(tmp_path):
    from indicial.analysis.response import simulate

    runs = {}
    for method in ("recursive", "history"):
        out = indicial("simulate", "bluff-2", "--t-end", "1", "--method", method, "--json",
                       "--out", tmp_path / method)
        assert out.returncode == 0, out.stderr
        data = json.loads(out.stdout)
        _files_ok(data)
        assert data["n_samples"] == 1001 and data["U"] == 7.2
        with open(tmp_path / method / "response.csv") as fh:
            rows = list(csv.reader(fh))
        assert rows[0] == ["t [s]", "y [m]", "alpha [rad]", "ydot [m/s]", "alphadot [rad/s]",
                           "lift [N/m]", "moment [N m/m]"]
        assert data["units"]["eigen_frequencies"] == "Hz"
        runs[method] = np.array(rows[1:], dtype=float)
    # the CSV holds the library's recursive response (case x0 = 2 mm, 0.01 rad)
    ref = simulate(presets.BLUFF_SECTION, presets.BLUFF_MODEL_2, 7.2, presets.RHO, 1.0, 1e-3,
                   x0=(0.002, 0.01, 0.0, 0.0))
    np.testing.assert_allclose(runs["recursive"][:, 2], ref.alpha, rtol=0, atol=1e-14)
    # the paper's rectangular-rule convolution is first order in dt: within 15 % at 1 ms
    scale = abs(ref.alpha).max()
    assert abs(runs["history"][:, 2] - ref.alpha).max() < 0.15 * scale


def test_fit_writes_a_case_file_that_flutter_reads(tmp_path):
    from indicial.cases.derivative_csv import write_flutter_derivatives

    fd = presets.BLUFF_MODEL_2.derivatives(np.linspace(2.0, 12.0, 12))
    fd = type(fd).from_array(fd.U_red, fd.as_array(), source="Tables 8-9 model derivatives")
    data_file = write_flutter_derivatives(tmp_path / "bluff.csv", fd, convention="airfoil")
    out = indicial("fit", data_file, "--groups", "1,1,2,2", "--section", "bluff-2",
                   "--n-starts", "2", "--json", "--out", tmp_path / "fit")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    _files_ok(data)
    (fit,) = data["fits"]
    assert fit["max_residual"] < 1e-6
    assert fit["onset"]["U"] == pytest.approx(7.20, rel=0.01)  # Table 10 (d)
    from indicial.cases.sections import read_case

    case = read_case(fit["case_file"])
    assert case.section == presets.BLUFF_SECTION
    assert case.model.CM_slope == pytest.approx(-0.74, rel=1e-6)  # Table 9


BAD_CASES = {
    "missing key": ("B = 0.375\n", "", "missing key 'section.B'"),
    "wrong type": ("m = 3.81", 'm = "3.81 kg"', "key 'section.m' must be a number"),
    "negative mass": ("m = 3.81", "m = -3.81", "key 'section.m' = -3.81 is not valid"),
    "unknown convention": ('convention = "scanlan"', 'convention = "upside-down"',
                           "key 'derivatives.convention' = 'upside-down' is not valid"),
}


@pytest.mark.parametrize("kind", list(BAD_CASES))
def test_bad_case_file_one_line_no_traceback(kind, tmp_path):
    old, new, expected = BAD_CASES[kind]
    text = (
        "rho = 1.25\n[section]\nm = 3.81\nI = 0.037\nf_heave = 5.87\nf_torsion = 8.3\n"
        "zeta_heave = 0.0018\nzeta_torsion = 0.0028\nB = 0.375\n"
        '[derivatives]\nflat_plate = true\n'
    )
    if kind == "unknown convention":
        text = text.replace("flat_plate = true", 'file = "x.csv"\nconvention = "scanlan"')
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new))
    out = indicial("flutter", path, "--out", tmp_path / "o")
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert str(path) in lines[0] and expected in lines[0]
    assert not (tmp_path / "o").exists()  # nothing written for a bad input


def test_reproduce_redraws_the_papers_figures(tmp_path):
    out = indicial("reproduce", "--json", "--out", tmp_path / "r")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    figures = [Path(f) for f in data["figures"]]
    # Figs. 2-12 of the paper (Fig. 1 is its sketch of the section)
    assert sorted({int(f.name[3:5]) for f in figures}) == list(range(2, 13))
    assert all(f.is_file() and f.stat().st_size > 10_000 for f in figures)
    assert "Fig. 9" in out.stderr  # progress


def test_usage_errors_are_one_line_with_status_2(tmp_path):
    """A bad option, a bad value or an unusable --out: one line on stderr, exit 2, no usage
    block and no traceback; ``indicial`` alone is a usage error too (help, exit 2)."""
    (tmp_path / "afile").write_text("")
    cases = {
        ("simulate", "streamlined", "--U", "0"):
            "indicial simulate: error: argument --U: must be a finite number > 0, got '0'",
        ("flutter", "streamlined", "--out", tmp_path / "afile" / "sub"):
            f"indicial flutter: error: --out '{tmp_path / 'afile' / 'sub'}' cannot be created",
    }
    for argv, expected in cases.items():
        out = indicial(*argv, cwd=tmp_path)
        assert (out.returncode, out.stdout) == (2, ""), argv
        assert len(out.stderr.strip().splitlines()) == 1, out.stderr
        assert out.stderr.startswith(expected), out.stderr
    out = indicial(cwd=tmp_path)
    assert out.returncode == 2 and "usage: indicial" in out.stderr
    for name in ("reproduce", "flutter", "simulate", "fit", "bench"):
        assert name in out.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["afile"]


def test_parser_errors_in_process(capsys):
    """The same for a missing CASE and a bad choice, without a subprocess."""
    from indicial.cli.entry import main

    for argv, expected in ((["simulate"], "the following arguments are required: CASE"),
                           (["simulate", "x", "--method", "rk4"], "invalid choice: 'rk4'")):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and len(err.strip().splitlines()) == 1
        assert err.startswith("indicial simulate: error: ") and expected in err


def test_simulate_too_short_fails_before_running_and_names_the_source(tmp_path, capsys):
    """t_end below 7 dt (8 samples, a PSD's minimum) is refused before any work or any
    --out folder, naming the option, or the case file's key, and the limit."""
    from indicial.cases.sections import shipped_cases
    from indicial.cli.entry import main

    text = shipped_cases()["streamlined"].read_text()
    assert "t_end = 4.0 " in text
    path = tmp_path / "short.toml"
    path.write_text(text.replace("t_end = 4.0 ", "t_end = 0.0005 "))
    runs = {
        ("streamlined", "--t-end", "0.001", "--dt", "0.001"):
            "--t-end = 0.001 s is too short for --dt = 0.001 s",
        (str(path),): f"{path}: simulate.t_end = 0.0005 s is too short for {path}: "
                      f"simulate.dt = 0.001 s",
    }
    for argv, expected in runs.items():
        assert main(["simulate", *argv, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err
        assert expected in err and "t_end >= 0.007 s" in err, err
        assert len(err.strip().splitlines()) == 1, err  # no "done in ... s; writing" first
    assert not (tmp_path / "o").exists()


def test_overdamped_poles_are_not_listed_as_modes():
    """Two-group bluff model (Tables 8-9) at U = 7.2 m/s: A(U) has a complex pair at
    0.120 Hz with damping ratio 0.9998 (an aerodynamic lag, not a vibration); simulate
    lists (and marks on its PSD) only the heave and torsion modes near 3.96 and 7.37 Hz."""
    from indicial.workflows.simulate import eigen_frequencies, eigen_modes
    from indicial.analysis.statespace import assemble

    s, m = presets.BLUFF_SECTION, presets.BLUFF_MODEL_2
    lam = np.linalg.eigvals(assemble(s, m, presets.RHO).A(7.2))
    lam = lam[lam.imag > 0]
    slow = lam[np.argmin(lam.imag)]
    assert slow.imag / (2 * np.pi) == pytest.approx(0.120, abs=1e-3)
    assert -slow.real / abs(slow) > 0.999
    assert eigen_frequencies(s, m, 7.2, presets.RHO) == pytest.approx([3.957, 7.372], abs=1e-3)
    (_, z_heave), _ = eigen_modes(s, m, 7.2, presets.RHO)
    assert z_heave == pytest.approx(0.0432, abs=1e-4)


def test_simulate_psd_peaks_state_their_resolution(tmp_path, capsys):
    """Streamlined model at U = 11.69 m/s (paper Fig. 4; modes 6.02 and 7.77 Hz, model.md).
    4 s at 1 ms: Welch segments of 1024 samples, resolution 1/1.024 s = 0.977 Hz, and
    the peaks are printed to 0.1 Hz. 7 ms cannot resolve a 6 Hz mode: no peak is claimed."""
    from indicial.cli.entry import main
    from indicial.cli.simulate import _rounded

    assert main(["simulate", "streamlined", "--json", "--out", str(tmp_path / "a")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["psd_resolution"] == pytest.approx(1 / 1.024)
    for peak, mode in zip(data["psd_peak_frequency"].values(), data["eigen_frequencies"]):
        assert abs(peak - mode) < data["psd_resolution"]
    argv = ["simulate", "streamlined", "--t-end", "0.007", "--out", str(tmp_path / "b")]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "PSD peaks omitted" in out and "use --t-end >= 1.02 s" in out, out
    data = json.loads((tmp_path / "b" / "response.json").read_text())
    assert data["psd_peak_frequency"] == {"y": None, "alpha": None}
    assert (_rounded(6.112, 1.95), _rounded(6.112, 0.977), _rounded(6.112, 0.061)) == \
        ("6", "6.1", "6.11")


def test_flutter_summary_names_the_search_range_and_no_empty_description(tmp_path, capsys):
    """A case without a description is named alone (not "name: "), and each method's line
    gives the wind speeds it searched (p-k on data is limited to the data's U_red)."""
    from indicial.cli.entry import main

    path = tmp_path / "plain.toml"
    path.write_text(
        "rho = 1.25\n[section]\nm = 3.81\nI = 0.037\nf_heave = 5.87\nf_torsion = 8.3\n"
        "zeta_heave = 0.0018\nzeta_torsion = 0.0028\nB = 0.375\n"
        "[derivatives]\nflat_plate = true\n")
    assert main(["flutter", str(path), "--n-grid", "40", "--out", str(tmp_path / "o")]) == 0
    lines = capsys.readouterr().out.splitlines()
    data = json.loads((tmp_path / "o" / "flutter.json").read_text())
    lo, hi = data["results"][0]["U_range"]
    assert lines[0] == "plain"
    assert lines[1].startswith("  p-k") and f"(searched U = {lo:.4g} to {hi:.4g} m/s)" in lines[1]


def test_fit_png_is_titled_with_the_data_file_and_convention(tmp_path, monkeypatch, capsys):
    """fit.png names the data file, its source (with the convention it was converted
    from) and the convention it is drawn in."""
    from indicial._support import files as _files
    from indicial.cli.entry import main
    from indicial.cases.derivative_csv import write_flutter_derivatives

    fd = presets.BLUFF_MODEL_1.derivatives(np.linspace(2.0, 12.0, 8))
    fd = type(fd).from_array(fd.U_red, fd.as_array(), source="Tables 6-7 model")
    data_file = write_flutter_derivatives(tmp_path / "bluff.csv", fd, convention="ntnu")
    saved, save = {}, _files.Batch.figure

    def keep(self, fig, path, **kwargs):
        saved[path.name] = fig
        return save(self, fig, path, **kwargs)

    monkeypatch.setattr(_files.Batch, "figure", keep)
    assert main(["fit", str(data_file), "--n-starts", "1", "--out", str(tmp_path / "o")]) == 0
    title = saved["fit.png"]._suptitle.get_text()
    assert title.startswith("bluff.csv: Tables 6-7 model (converted from the ntnu convention")
    assert "Scanlan & Tomko" in title


def test_reproduce_table_shows_a_missing_difference_as_a_dash():
    """Rows the paper measured (Table 4 d, 15.54 m/s) have no difference: "-", not "-%"."""
    from indicial.workflows.reproduce import ReproducedRow, format_table

    rows = [ReproducedRow(4, "d", "Wind tunnel tests", 15.54, 7.37, 5.62, None, None, None,
                          None, None, "measurement"),
            ReproducedRow(4, "c", "Indicial function model", 15.35, 7.32, 5.59, 15.25, 7.34,
                          5.54, -0.0065, 0.0027, "computed")]
    missing, computed = (line for line in format_table(rows).splitlines()
                         if line.startswith("("))
    assert "%" not in missing and missing.split()[-5:] == ["-", "-", "7.37", "-", "-"]
    assert computed.split()[-5:] == ["15.25", "-0.7%", "7.32", "7.34", "+0.3%"]
    assert len(missing) == len(computed)  # the columns line up


def test_fit_summary_flags_a_model_the_data_do_not_identify(tmp_path, capsys):
    """Three groups per function fitted to the one-group model's derivatives: the
    extra groups are not determined by the data, and the summary and JSON say so."""
    from indicial.cli.entry import main
    from indicial.cases.derivative_csv import write_flutter_derivatives

    fd = presets.BLUFF_MODEL_1.derivatives(np.linspace(2.0, 12.0, 10))
    fd = type(fd).from_array(fd.U_red, fd.as_array(), source="Tables 6-7 model")
    data_file = write_flutter_derivatives(tmp_path / "bluff.csv", fd, convention="scanlan")
    assert main(["fit", str(data_file), "--groups", "1", "3", "--n-starts", "1",
                 "--out", str(tmp_path / "o")]) == 0
    text = capsys.readouterr().out
    one, three = json.loads((tmp_path / "o" / "fit.json").read_text())["fits"]
    assert one["identified"] and not one["flags"]
    assert not three["identified"] and three["flags"]
    assert text.count("not identified:") == 1


# ----------------------------------------------------------------- issue 13 items 9-11


@pytest.mark.parametrize("argv, expected", [
    (["simulate", "streamlined", "--t-end", "1e5"],
     "indicial simulate: error: --t-end = 100000 s at "),
    (["simulate", "streamlined", "--t-end", "1e5", "--method", "history"],
     "indicial simulate: error: --t-end = 100000 s at "),
    (["simulate", "streamlined", "--t-end", "3000", "--keep-every", "2", "--method", "history"],
     "indicial simulate: error: --keep-every = 2 applies to the recursive solver only"),
    (["simulate", "streamlined", "--t-end", "1500", "--method", "history"],
     "indicial simulate: error: t_end / dt = 1.5e+06 steps of the full-history solver"),
    (["flutter", "streamlined", "--n-grid", "3e8"],
     "indicial flutter: error: --n-grid = 3e+08 wind speeds is more than a sweep may have"),
    (["flutter", "streamlined", "--n-grid", "2.5"],
     "indicial flutter: error: argument --n-grid: must be an integer, got '2.5'"),
    (["simulate", "streamlined", "--x0", "0.01", "0.02", "0.0"],
     "indicial simulate: error: --x0 takes 2 numbers"),
])
def test_oversized_runs_end_in_one_line(argv, expected, tmp_path, capsys):
    """Issue 13: `simulate --t-end 1e5` and `flutter --n-grid 3e8` ended in tracebacks."""
    from indicial.cli.entry import main

    t0 = __import__("time").perf_counter()
    try:
        status = main([*argv, "--out", str(tmp_path / "o")])
    except SystemExit as stop:  # argparse's own errors
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.startswith(expected) and len(err.strip().splitlines()) == 1, err
    assert __import__("time").perf_counter() - t0 < 10.0  # refused, not attempted
    assert not (tmp_path / "o").exists()


def test_keep_every_fits_a_long_run(tmp_path, capsys):
    from indicial.cli.entry import main

    assert main(["simulate", "streamlined", "--t-end", "40", "--keep-every", "10", "--json",
                 "--out", str(tmp_path / "o")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["keep_every"] == 10 and data["n_samples"] == 4001


def _main_showing_warnings(argv, capsys):
    """main() in this process with warnings shown (pytest's filter makes them errors)."""
    import warnings

    from indicial.cli.entry import main

    with warnings.catch_warnings():
        warnings.simplefilter("default")
        status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_x0_option_and_a_warning_for_a_run_at_rest(tmp_path, capsys):
    """--x0 sets the initial state; a zero one gives a one-line warning (issue 13 item 11)."""
    status, out, err = _main_showing_warnings(
        ["simulate", "streamlined", "--t-end", "1", "--x0", "0", "-0.02", "--json", "--out",
         tmp_path / "a"], capsys)
    assert status == 0, err
    data = json.loads(out)
    assert data["x0"] == [0.0, -0.02, 0.0, 0.0] and data["max_abs"]["alpha"] == 0.02
    assert "warning" not in err
    status, out, err = _main_showing_warnings(
        ["simulate", "streamlined", "--t-end", "1", "--x0", "0", "0", "--json", "--out",
         tmp_path / "b"], capsys)
    assert status == 0, err
    warnings = [line for line in err.splitlines() if "warning" in line]
    assert warnings == ["indicial simulate: warning: the initial state x0 is zero and there "
                        "are no external forces: the section stays at rest and every output "
                        "is zero (give an initial displacement)"]


@pytest.mark.parametrize("name", ["streamlined-flat-plate", "bluff-flat-plate"])
def test_flat_plate_cases_simulate(name, tmp_path, capsys):
    """Issue 13 item 10: `indicial simulate streamlined-flat-plate` failed."""
    from indicial.cli.entry import main

    assert main(["simulate", name, "--json", "--out", str(tmp_path / "o")]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["max_abs"]["alpha"] > 0 and data["final_abs"]["alpha"] < 0.01  # decays


def test_implausible_rho_warns_once_in_one_line(tmp_path, capsys):
    status, _, err = _main_showing_warnings(
        ["flutter", "streamlined", "--rho", "1250", "--n-grid", "20", "--out", tmp_path / "o"],
        capsys)
    warnings = [line for line in err.splitlines() if ": warning:" in line]
    assert len(warnings) == 1 and warnings[0].startswith(
        "indicial flutter: warning: --rho = 1250 kg/m^3 is outside the plausible range"), err
    assert status in (0, 2) and "Traceback" not in err


def test_an_overflow_is_one_line(monkeypatch, capsys):
    """A value like f_torsion = 1e200 overflowed with a traceback (issue 13 item 5)."""
    from indicial.cli import flutter
    from indicial.cli.entry import main

    def overflow(args):
        return 1e200 ** 2

    monkeypatch.setattr(flutter, "run", overflow)
    assert main(["flutter", "streamlined"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("indicial flutter: error: the numbers overflow (OverflowError: ")
    assert len(err.strip().splitlines()) == 1


def test_a_response_that_is_not_finite_is_not_written(tmp_path):
    from types import SimpleNamespace

    from indicial.cli.entry import UserError
    from indicial.cli.simulate import _check_finite

    t = np.arange(5) * 0.1
    r = SimpleNamespace(t=t, y=np.array([0, 1, np.inf, np.nan, 0]), alpha=np.zeros(5))
    case = SimpleNamespace(path=tmp_path / "deck.toml")
    with pytest.raises(UserError, match=r"deck.toml: the response at U = 10 m/s is not finite "
                                        r"from t = 0.2 s on"):
        _check_finite(r, case, {"U": 10.0})
