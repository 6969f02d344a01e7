"""Flutter answers that do not depend on an absurd search range and say when they lie
outside the data (issue 21, items 3, 7 and 22)."""

from __future__ import annotations

import pytest

from indicial.cases.sections import read_case
from indicial.workflows.flutter import flutter_case


@pytest.mark.parametrize("U_max", [3e3, 1e6])
def test_pk_onset_does_not_depend_on_an_absurd_U_max(U_max):
    # iabse-1.1a by p-k: 77.48 m/s, torsion branch, on the default range (258.5 m/s). With
    # U_max = 1e6 the 50 sweep points were 2e4 m/s apart and a divergence at 90.47 m/s
    # was reported; from 3e3 on the branch was labelled heave
    (r,) = flutter_case(read_case("iabse-1.1a"), "p-k", U_max)
    assert (r.kind, r.branch) == ("flutter", "torsion")
    assert r.U == pytest.approx(77.4799, rel=1e-5)
    assert r.U_range[1] == U_max  # searched as far as asked


# --------------------------------------------------------------------------- item 7


def _bb3_cut_case(tmp_path, V_max=3.0):
    """iabse-2a with its BB3 table cut to V* <= V_max, the padding [0.05, 500] kept."""
    import shutil

    from indicial.cases.bridges import shipped_bridge_cases

    folder = tmp_path / "iabse-2a"
    shutil.copytree(shipped_bridge_cases()["iabse-2a"].parent, folder)
    csv = folder / "derivatives-BB3-polimi.csv"
    lines = csv.read_text(encoding="utf-8").splitlines(keepends=True)
    kept = [ln for ln in lines if ln.startswith(("#", "deck"))
            or float(ln.split(",")[2]) <= V_max]
    csv.write_text("".join(kept), encoding="utf-8")
    return folder / "iabse-2a.toml"


def test_onset_outside_the_measured_derivatives_is_flagged(tmp_path):
    from indicial import AccuracyWarning
    from indicial.workflows.flutter import result_dict

    case = read_case(_bb3_cut_case(tmp_path))
    assert case.bridge.measured_range == (1.3, 2.2)
    # p-k on two modes (3 and 9): flutter at U_red 9.65, far above the measured 2.2, on
    # the held end values
    with pytest.warns(AccuracyWarning, match=r"p-k: the flutter onset at U = 63\.11 m/s lies "
                                             r"at U_red = U/\(f B\) = 9\.6.*measured at "
                                             r"\(U_red 1\.3-2\.2\)"):
        (r,) = flutter_case(case, "p-k", modes=[3, 9])
    assert "outside the reduced velocities the derivatives were measured at" in r.message
    assert r.U_range[1] == pytest.approx(30 * 0.2783 * 31, rel=2e-3)  # 30 f_t B, not 2 x 2.2
    d = result_dict(r, case)
    assert d["outside_measured"] is True and d["measured_U_red"] == [1.3, 2.2]
    # the whole table: the onset lies inside, no warning (pytest turns one into an error)
    (full,) = flutter_case(read_case("iabse-2a"), "p-k", modes=[3, 9])
    assert 1.3 <= full.U_red <= 17.0
    assert result_dict(full, read_case("iabse-2a"))["outside_measured"] is False


def test_cli_flutter_prints_that_the_onset_is_outside_the_data(tmp_path, capsys):
    import warnings

    from indicial.cli.entry import main

    toml = _bb3_cut_case(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        assert main(["flutter", str(toml), "--method", "p-k", "--modes", "3,9",
                     "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert "warning: p-k: the flutter onset" in captured.err
    assert "outside the measured U/(fB) 1.3-2.2 of the derivatives" in captured.out


def _mode_csv(tmp_path, edit):
    """The iabse-2a mode shapes with ``edit(mode, x, rows)`` applied to each mode's rows
    (columns node,x,y,z,mode,f_Hz,ux,uy,uz,rx,ry,rz)."""
    import numpy as np

    from indicial.cases.bridges import shipped_bridge_cases

    src = shipped_bridge_cases()["iabse-2a"].parent / "iabse-2a-modeshapes.csv"
    lines = src.read_text(encoding="utf-8").splitlines()
    head = [ln for ln in lines if ln.startswith(("#", "node"))]
    A = np.array([[float(c) for c in ln.split(",")] for ln in lines
                  if ln and not ln.startswith(("#", "node"))])
    for m in np.unique(A[:, 4]):
        sel = A[:, 4] == m
        rows = A[sel]
        edit(int(m), rows)
        A[sel] = rows
    out = tmp_path / "modes.csv"
    body = [",".join(repr(float(v)) if j not in (0, 4) else str(int(v))
                     for j, v in enumerate(r)) for r in A]
    out.write_text("\n".join(head + body) + "\n", encoding="utf-8")
    return out


def test_degrees_in_the_rotations_of_any_mode_are_refused(tmp_path):
    import numpy as np

    from indicial.cases.errors import BridgeCaseError
    from indicial.cases.mode_shapes import read_mode_shapes

    def degrees(m, rows):
        rows[:, 9] *= 180 / np.pi

    # the whole rx column in degrees, only the lateral and vertical modes 1-8 kept: their
    # rx (at most 0.004 rad) stayed below pi/2 and passed; the torsional modes of the
    # file give the unit away
    with pytest.raises(BridgeCaseError, match=r"mode 9 has \|rx\| up to 57\.3.*not degrees"):
        read_mode_shapes(_mode_csv(tmp_path, degrees), "library", modes=range(1, 9))

    def slopes(scale):
        def edit(m, rows):  # bending rotations as a beam's: ry = -duz/dx, rz = duy/dx
            rows[:, 10] = -scale * np.gradient(rows[:, 8], rows[:, 1])
            rows[:, 11] = scale * np.gradient(rows[:, 7], rows[:, 1])
        return edit

    read_mode_shapes(_mode_csv(tmp_path, slopes(1.0)), "library")  # radians: accepted
    # in degrees, a lateral mode's small rotations are caught by the slope criterion
    with pytest.raises(BridgeCaseError, match=r"mode 1 has \|rz\| up to .*57\.3 times the "
                                              r"largest slope \|duy/dx\|"):
        read_mode_shapes(_mode_csv(tmp_path, slopes(180 / np.pi)), "library")


# --------------------------------------------------------------------------- item 22


def test_bridge_default_search_range_comes_from_the_torsion_mode_and_the_data():
    from indicial.cases.bridges import shipped_bridge_cases
    from indicial.workflows.flutter import default_U_max

    # flutterbridge-2: 30 f_max B was 2,455 m/s (f_max = 6.65 Hz, the sixth torsional
    # mode); 30 f_t B with its first torsional mode (1.22 Hz) is 450 m/s, onset 140.6
    case = read_case("flutterbridge-2")
    U_max = default_U_max(case, case.section)
    assert U_max == pytest.approx(30 * 1.2200 * 12.3, rel=1e-3)
    (r,) = flutter_case(case)
    assert r.found and r.U == pytest.approx(140.6, abs=0.1) and r.U_range[1] == U_max
    assert U_max < 4 * r.U
    # every shipped bridge's published onset lies well inside its default range (the
    # searches themselves: tests/test_cli_bridge.py, test_bridges.py, test_iabse.py)
    for name in shipped_bridge_cases():
        case = read_case(name)
        published = case.bridge.published["flutter_speed"]
        assert 1.5 * published < default_U_max(case, case.section) < 6 * published, name
    # measured derivatives: twice their highest U_red (17) on the torsional mode 9; a
    # table cut short keeps 30 (its onset beyond the data is found, and flagged)
    case = read_case("iabse-2a")
    assert default_U_max(case, case.section) == pytest.approx(2 * 17 * 0.2783 * 31, rel=2e-3)
