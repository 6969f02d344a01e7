"""``indicial fit DATA.csv --section BRIDGE``: a three-component table identified for a
bridge case's structure and written as a case file the other commands take (issue 18)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from indicial.aero.derivatives import ALL_NAMES
from indicial.analysis.flutter import flutter_onset
from indicial.cases.bridges import read_bridge_case, shipped_bridge_cases
from indicial.cases.sections import read_case
from indicial.cli.entry import main
from indicial.identify.rational import fit_rational
from indicial.structure.modal import Section3


@pytest.fixture(scope="module")
def known(tmp_path_factory):
    """A known load model (the two-rate Roger fit of 1.1c's derivatives), its own 18
    derivatives as a table, its onset on 1.1c's section, and 1.1c's case file without
    its wind (the onset alone is identified: quick)."""
    tmp = tmp_path_factory.mktemp("table")
    c = read_bridge_case("iabse-1.1c")
    model = fit_rational(c.aerodynamics, 2, U_red_range=c.measured_range).model
    grid = np.geomspace(1.0, 60.0, 40)
    rows = model.derivatives(grid).values_all(grid)
    lines = ["# source: fit_rational(iabse-1.1c, 2), its own derivatives",
             "# convention: scanlan", "# reduced_velocity: U/(fB)", "U_red," + ",".join(ALL_NAMES)]
    lines += [",".join([repr(float(u))] + [repr(float(v)) for v in rows[:, i]])
              for i, u in enumerate(grid)]
    (tmp / "known.csv").write_text("\n".join(lines) + "\n")
    src = shipped_bridge_cases()["iabse-1.1c"]
    (tmp / "sb.toml").write_text(src.read_text(encoding="utf-8").split("[bridge.wind]")[0])
    shutil.copy(src.parent / "derivatives-SB-polimi.csv", tmp)
    onset = flutter_onset(c.structure, model, c.rho, U_max=120.0)
    return tmp, onset


def test_fit_identifies_a_table_for_a_section3_case_and_writes_a_case(known, capsys):
    tmp, onset = known
    out = tmp / "out"
    code = main(["fit", str(tmp / "known.csv"), "--section", str(tmp / "sb.toml"),
                 "--out", str(out), "--json"])
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert result["passed"] and result["candidates"][0]["label"] == result["selected"]
    chosen = result["candidates"][-1]
    # the fit reproduces the known model's own onset (p-k on its table agrees with it)
    assert chosen["onset"]["U"] == pytest.approx(onset.U, rel=0.01)
    assert chosen["onset"]["branch"] == onset.branch == "torsion"
    case = read_case(out / "case.toml")
    assert set(case.bridge.aerodynamics.given) == set(ALL_NAMES)
    assert isinstance(case.bridge.structure, Section3) and case.rho == pytest.approx(1.22)
    assert (case.bridge.structure.m, case.bridge.structure.f_torsion) == (22740, 0.278)
    assert case.bridge.measured_range == pytest.approx((1.0, 60.0))
    assert (out / "derivatives.csv").read_bytes() == (tmp / "known.csv").read_bytes()


def test_flutter_runs_on_the_written_case(known, capsys):
    tmp, onset = known
    out = tmp / "out2"
    assert main(["fit", str(tmp / "known.csv"), "--section", str(tmp / "sb.toml"),
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "shared, 2 rates" in text and "passes" in text
    assert main(["flutter", str(out / "case.toml"), "--method", "both", "--out",
                 str(tmp / "flutter"), "--json"]) == 0
    results = {r["method"]: r for r in json.loads(capsys.readouterr().out)["results"]}
    # the state space of the model identified when flutter read the case, and p-k on
    # the table: both the known model's onset
    for method in ("state-space", "p-k"):
        assert results[method]["branch"] == "torsion"
        assert results[method]["U"] == pytest.approx(onset.U, rel=0.01)


def test_fit_of_a_table_needs_a_bridge_case(known):
    tmp, _ = known
    from indicial._support.errors import UserError
    from indicial.workflows.table_fit import table_case_files

    with pytest.raises(UserError, match="needs a bridge case"):
        table_case_files(read_case("bluff-2"), tmp / "known.csv")
