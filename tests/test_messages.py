"""Issue 21 item 15: each misleading message now names the file, key or option and what was
expected (each test failed before with the message quoted in its docstring)."""

from __future__ import annotations

import argparse
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from indicial import PlausibilityWarning
from indicial.cases.bridges import BridgeCaseError, read_bridge_case, shipped_bridge_cases
from indicial.cases.polimi import read_polimi_derivatives
from indicial.cli.entry import main

SHIPPED = Path(shipped_bridge_cases()["iabse-2a"]).parent


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def _bb3(tmp_path, keep=lambda row: True, edit=lambda row: row) -> Path:
    """A copy of the 2a case whose BB3 table keeps the data rows ``keep`` (edited)."""
    for f in SHIPPED.iterdir():
        shutil.copy(f, tmp_path / f.name)
    path = tmp_path / "derivatives-BB3-polimi.csv"
    lines = path.read_text(encoding="utf-8").splitlines()
    out = [ln if ln.startswith(("#", "deck")) else edit(ln) for ln in lines
           if ln.startswith(("#", "deck")) or keep(ln.split(","))]
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path


def test_text_in_the_v_column_of_a_polimi_csv_names_the_row_and_column(tmp_path):
    """Was: "could not convert string to float: 'abc'" (no file, no row)."""
    path = _bb3(tmp_path, edit=lambda ln: ln.replace(",0.2705634,", ",abc,"))
    with pytest.raises(BridgeCaseError, match=re.escape(
            f"{path}: row 3: column v=V/(omega B) must be a number")):
        read_polimi_derivatives(path, "BB3")


def test_a_header_only_polimi_csv_says_it_has_no_data(tmp_path):
    """Was: "unknown deck 'BB3'; valid:" and an empty list."""
    path = _bb3(tmp_path, keep=lambda row: False)
    with pytest.raises(BridgeCaseError, match="has a header but no data rows"):
        read_polimi_derivatives(path, "BB3")


def test_a_table_too_narrow_for_the_modes_names_the_table_not_u_max(tmp_path, capsys):
    """BB3 cut to V* <= 3 without ``pad``: was "U_max = 3.5532 m/s must exceed ..." with
    no U_max given."""
    _bb3(tmp_path, keep=lambda row: float(row[2]) <= 3)
    toml = tmp_path / "iabse-2a.toml"
    toml.write_text(re.sub(r"\npad = .*\n", "\n", toml.read_text(encoding="utf-8")),
                    encoding="utf-8")
    code, err = _run(capsys, "flutter", toml, "--method", "p-k", "--out", tmp_path / "o")
    assert code == 2
    assert f"{toml}: the flutter derivatives cover U_red 1.3-2.2 only" in err
    assert "pad = [lo, hi] in [bridge.aerodynamics]" in err and "U_max" not in err


@pytest.mark.parametrize("text, value", [("0", 0.0), ("0.00", 0.0), ("0e0", 0.0),
                                         ("0.005", 0.005), ("-0.1", None), ("1", None),
                                         ("nan", None), ("x", None)])
def test_damping_option_takes_every_spelling_of_zero_and_states_the_range(text, value):
    """``--damping 0.00`` was refused while ``0`` was accepted, and ``-0.1`` told
    "must be > 0"."""
    from indicial.cli._options import damping

    if value is not None:
        assert damping(text) == value
    else:
        with pytest.raises(argparse.ArgumentTypeError, match=re.escape("in [0, 1)")):
            damping(text)


def test_damping_of_0_3_warns_in_the_library_and_on_the_command_line(tmp_path, capsys):
    """The README says ``--damping 0.3`` gives a plausibility warning; it gave none."""
    from indicial.structure.modal import as_structure
    from indicial.cases.sections import read_case

    st = as_structure(read_case("streamlined").section)
    with pytest.warns(PlausibilityWarning, match="damping = 0.3"):
        st.with_damping(0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st.with_damping(0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # shown, not pytest's errors
        code, err = _run(capsys, "flutter", "streamlined", "--damping", "0.3", "--n-grid", "5",
                         "--out", tmp_path / "o")
    assert code == 0
    lines = [ln for ln in err.splitlines() if "warning" in ln]
    assert len(lines) == 1 and lines[0].startswith(
        "indicial flutter: warning: --damping = 0.3 is outside the plausible range 0-0.2; "
        "a damping ratio is a fraction"), lines


@pytest.mark.parametrize("spec, expected", [
    ("uniform:0.006:0.002", "uniform:LO:HI needs LO <= HI"),
    ("normal:0.003:-0.001", "normal:MEAN:SD needs SD >= 0"),
    ("lognormal:0:0.5", "needs MEDIAN > 0"),
])
def test_a_reversed_or_negative_sample_distribution_is_named(spec, expected, capsys):
    """``--sample damping=uniform:0.006:0.002`` was "high - low < 0" (NumPy's)."""
    from indicial.workflows.studies import monte_carlo

    kind, *p = spec.split(":")
    with pytest.raises(ValueError, match=re.escape(f"damping={kind}:")) as err:
        monte_carlo(2, damping=(kind, *map(float, p)))
    assert expected in str(err.value)
    with pytest.raises(SystemExit) as stop:
        main(["study", "iabse-1.1a", "--sample", f"damping={spec}", "--samples", "2"])
    assert stop.value.code == 2
    assert f"argument --sample: damping={kind}" in capsys.readouterr().err


def test_fit_on_a_binary_file_names_it(tmp_path, capsys):
    """Was: "'utf-8' codec can't decode byte 0x95 in position 0" (no file)."""
    data = tmp_path / "deck.csv"
    data.write_bytes(b"\x95\x00\xff\xfe" * 50)
    code, err = _run(capsys, "fit", data, "--out", tmp_path / "o")
    assert code == 2 and f"{data}: not a text file" in err


def test_fit_rational_on_an_all_zero_table_says_there_is_nothing_to_fit():
    """Was: "need at least one array to concatenate"."""
    from indicial.aero.derivatives import FlutterDerivatives
    from indicial.identify.rational import fit_rational

    zero = FlutterDerivatives.from_array(np.linspace(1.0, 10.0, 10), np.zeros((18, 10)),
                                         given=["H1", "A2"], interpolation="linear")
    with pytest.raises(ValueError, match="every flutter derivative is zero on U_red 1-10"):
        fit_rational(zero, 2)


@pytest.mark.parametrize("command", [("flutter",), ("simulate",), ("buffeting", "--U", "15")])
def test_a_folder_given_as_the_case_is_called_a_folder(command, tmp_path, capsys):
    """Was: "case file 'folder' not found" for a folder that exists."""
    folder = tmp_path / "deck"
    folder.mkdir()
    (folder / "deck.toml").write_text("", encoding="utf-8")
    code, err = _run(capsys, command[0], folder, *command[1:], "--out", tmp_path / "o")
    assert code == 2
    assert f"{str(folder)!r} is a folder, not a case file" in err and "deck.toml" in err


def test_a_byte_order_mark_is_accepted_in_every_case_file_and_table(tmp_path):
    """A UTF-8 BOM (as spreadsheet programs and Windows editors write) was "not valid
    TOML: Invalid statement (at line 1, column 1)"."""
    from indicial.cases.buffeting import read_buffeting_case
    from indicial.cases.sections import read_case

    _bb3(tmp_path)
    for f in tmp_path.iterdir():
        f.write_text(f.read_text(encoding="utf-8"), encoding="utf-8-sig")
    plain, bom = read_bridge_case("iabse-2a"), read_bridge_case(tmp_path / "iabse-2a.toml")
    assert np.array_equal(plain.structure.shapes, bom.structure.shapes)
    assert np.array_equal(plain.aerodynamics.as_array(), bom.aerodynamics.as_array())
    section = tmp_path / "streamlined.toml"
    section.write_text(read_case("streamlined").path.read_text(encoding="utf-8"),
                       encoding="utf-8-sig")
    assert read_case(section).section == read_case("streamlined").section
    one = tmp_path / "one.toml"
    one.write_text(read_bridge_case("iabse-1.1a").path.read_text(encoding="utf-8"),
                   encoding="utf-8-sig")
    assert read_buffeting_case(one).buffeting.coefficients is not None


@pytest.mark.parametrize("nodes", ['"abc"', "[0.0]"])
def test_nodes_on_a_section_case_name_the_key(nodes, tmp_path):
    """``nodes = "abc"`` on the 1.1a section was an AttributeError ('Section' object has
    no attribute 'n_nodes'); the 2a bridge's was already clear."""
    from indicial.cases.buffeting import read_buffeting_case

    text = read_bridge_case("iabse-1.1a").path.read_text(encoding="utf-8")
    path = tmp_path / "one.toml"
    path.write_text(text.replace("[bridge.wind]\n", f"[bridge.wind]\nnodes = {nodes}\n"),
                    encoding="utf-8")
    with pytest.raises(ValueError, match=re.escape(f"{path}: [bridge.wind] nodes = ")) as err:
        read_buffeting_case(path)
    assert "a section has one strip" in str(err.value)
