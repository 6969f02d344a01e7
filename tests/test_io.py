"""The flutter-derivative CSV format: round trips, conversion on reading, parse errors."""

from __future__ import annotations

import os

import numpy as np
import pytest

from indicial import FlutterDerivatives, presets
from indicial.cases.derivative_csv import read_flutter_derivatives, write_flutter_derivatives

GOOD_HEADER = (
    "# indicial flutter derivatives, format 1\n"
    "# source: made up for a test\n"
    "# convention: scanlan\n"
    "# reduced_velocity: U/(fB)\n"
    "U_red,H1,H2,H3,H4,A1,A2,A3,A4\n"
)


@pytest.fixture
def model_derivatives():
    m = presets.BLUFF_MODEL_2
    fd = m.derivatives(np.linspace(1.0, 20.0, 14))
    return FlutterDerivatives.from_array(fd.U_red, fd.as_array(), source=m.name)


@pytest.mark.parametrize("convention", ["scanlan", "airfoil", "ntnu"])
def test_round_trip_is_exact(tmp_path, model_derivatives, convention):
    path = write_flutter_derivatives(
        tmp_path / "fd.csv", model_derivatives, convention=convention
    )
    back = read_flutter_derivatives(path)
    np.testing.assert_allclose(back.U_red, model_derivatives.U_red, rtol=1e-15)
    np.testing.assert_allclose(back.as_array(), model_derivatives.as_array(), rtol=1e-15)
    assert back.source.startswith(model_derivatives.source)


def test_file_states_its_convention(tmp_path, model_derivatives):
    path = write_flutter_derivatives(tmp_path / "fd.csv", model_derivatives, convention="airfoil")
    text = path.read_text()
    assert "# convention: airfoil\n" in text and "# reduced_velocity: U/(fB)\n" in text
    assert "# source: B/D = 5, Tables 8-9" in text
    # the first data row holds the paper's (lift-up) H1*, minus Scanlan's
    first = text.splitlines()[6].split(",")
    assert float(first[1]) == -model_derivatives.H1[0]


def test_columns_in_any_order_and_ntnu_reduced_velocity(tmp_path):
    """An NTNU file with U/(omega B) = 1: U/(fB) = 2 pi, H3 and A1 flip sign."""
    text = (
        "# source: test\n# convention: ntnu\n# reduced_velocity: U/(omega B)\n"
        "# units: none\n"
        "A4,A3,A2,A1,H4,H3,H2,H1,U_red\n"
        "8,7,6,5,4,3,2,1,1.0\n"
        "\n"
        "8,7,6,5,4,3,2,1,2.0\n"
    )
    path = tmp_path / "ntnu.csv"
    path.write_text(text)
    fd = read_flutter_derivatives(path)
    np.testing.assert_allclose(fd.U_red, [2 * np.pi, 4 * np.pi])
    np.testing.assert_array_equal(fd.as_array()[:, 0], [1, -2, -3, 4, -5, 6, 7, -8])


def test_failed_write_leaves_nothing(tmp_path, model_derivatives):
    with pytest.raises(ValueError, match="source"):
        write_flutter_derivatives(tmp_path / "x.csv", model_derivatives, source="")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize(
    "body, match",
    [
        ("1.0,1,2,3,4,5,6,7,8\n2.0,1,2,x,4,5,6,7,8\n", r"line 7, column 4: H3 = 'x' is not a number"),
        ("1.0,1,2,3,4,5,6,7,8\n2.0,1,2,nan,4,5,6,7,8\n", r"line 7, column 4: H3 = 'nan' is not finite"),
        ("1.0,1,2,3,4,5,6,7,8\n2.0,1,2,3,4,5,6,7\n", r"line 7: expected 9 values, got 8"),
        ("2.0,1,2,3,4,5,6,7,8\n1.0,1,2,3,4,5,6,7,8\n", r"line 7, column 1: U_red = '1.0' must be larger"),
        ("1.0,1,2,3,4,5,6,7,8\n", r"need at least 2 data rows"),
    ],
)
def test_parse_errors_name_file_line_and_column(tmp_path, body, match):
    path = tmp_path / "bad.csv"
    path.write_text(GOOD_HEADER + body)
    with pytest.raises(ValueError, match=match) as err:
        read_flutter_derivatives(path)
    assert str(path) in str(err.value)


@pytest.mark.parametrize(
    "text, match",
    [
        (GOOD_HEADER.replace("# convention: scanlan\n", ""), r"line 4: .*'convention' is missing"),
        # a bad value is reported on its own line, not on the column line (line 5)
        (GOOD_HEADER.replace("scanlan", "stroemmen"), r"line 3: convention 'stroemmen' is unknown"),
        (GOOD_HEADER.replace("U/(fB)", "U/f"), r"line 4: reduced_velocity 'U/f' is unknown"),
        (GOOD_HEADER.replace(",A4", ",A7"), r"line 5: the column line must name"),
        (GOOD_HEADER.replace("# source: made up", "# source: x\n# source: made up"),
         r"line 3: header 'source' given twice"),
    ],
)
def test_header_errors(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text + "1.0,1,2,3,4,5,6,7,8\n2.0,1,2,3,4,5,6,7,8\n")
    with pytest.raises(ValueError, match=match):
        read_flutter_derivatives(path)


def test_missing_file_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read flutter derivatives"):
        read_flutter_derivatives(tmp_path / "absent.csv")


def test_byte_order_mark_is_ignored(tmp_path):
    """Spreadsheet programs save CSV as UTF-8 with a BOM; the file must still read."""
    path = tmp_path / "bom.csv"
    path.write_bytes(
        b"\xef\xbb\xbf" + (GOOD_HEADER + "1.0,1,2,3,4,5,6,7,8\n2.0,1,2,3,4,5,6,7,8\n").encode()
    )
    fd = read_flutter_derivatives(path)
    assert fd.source == "made up for a test"
    np.testing.assert_array_equal(fd.U_red, [1.0, 2.0])


def test_too_few_digits_to_keep_U_red_increasing_is_refused(tmp_path):
    """digits=3 would write 1.001, 1.002, 1.003 all as '1': an unreadable file."""
    fd = FlutterDerivatives.from_array([1.001, 1.002, 1.003], np.ones((8, 3)), source="test")
    path = tmp_path / "fd.csv"
    with pytest.raises(ValueError, match=r"digits = 3 writes U_red\[0\] = 1.001 .* use digits >= 4"):
        write_flutter_derivatives(path, fd, digits=3)
    assert not path.exists()
    # the suggested digits do give a file that reads back
    back = read_flutter_derivatives(write_flutter_derivatives(path, fd, digits=4))
    np.testing.assert_array_equal(back.U_red, fd.U_red)


def test_any_subset_of_the_18_with_cells_not_measured(tmp_path):
    # issue 18: columns U_red and any of H1-H6, A1-A6, P1-P6; an empty cell is not
    # measured there, filled by straight lines between the column's measured points
    path = tmp_path / "lateral.csv"
    path.write_text(
        "# source: made up\n# convention: ntnu\n# reduced_velocity: U/(fB)\n"
        "U_red,H1,A2,H5,P1,P6\n"
        "2.0,-1,-0.5,0.1,-0.2,1\n"
        "4.0,,-1.0,,-0.4,2\n"
        "6.0,-3,-1.5,0.3,,3\n")
    fd = read_flutter_derivatives(path, interpolation="linear")
    np.testing.assert_allclose(fd.H1, [-1, -2, -3])  # the empty cell between -1 and -3
    np.testing.assert_allclose(fd.H5, [-0.1, -0.2, -0.3])  # ntnu: H5 and P6 negated
    np.testing.assert_allclose(fd.P6, [-1, -2, -3])
    np.testing.assert_allclose(fd.P1, [-0.2, -0.4, -0.4])  # its end value held
    np.testing.assert_array_equal(fd.H2, 0.0)  # no column: zero
    assert set(fd.given) >= {"H5", "P1", "P6"} and "A5" not in fd.given
    assert "not measured" in fd.source and "H1 at 1 of 3" in fd.source


def test_a_column_needs_two_measured_values(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text("# source: x\n# convention: scanlan\n# reduced_velocity: U/(fB)\n"
                    "U_red,H1,A2\n1.0,1,\n2.0,2,3\n")
    with pytest.raises(ValueError, match="column A2 has 1 value"):
        read_flutter_derivatives(path)
