"""Issue 21 item 17: the reference of the bridge case files (docs/bridge-cases.rst) is
checked against the code's key tables, so that it cannot go stale; ``source`` and
``licence`` are optional in a user's own file and present in every shipped one."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from indicial.cases import bridges, mode_shapes, polimi
from indicial.cases.bridges import _KEYS, parse_bridge_case, read_bridge_case, shipped_bridge_cases

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PAGE = Path(__file__).resolve().parents[1] / "docs" / "bridge-cases.rst"


def _blocks(marker: str) -> dict[str, str]:
    """The text after each ``.. <marker>: NAME`` comment, up to the next heading."""
    text = PAGE.read_text(encoding="utf-8")
    parts = re.split(rf"^\.\. {marker}: (.+)$", text, flags=re.M)
    return {name.strip(): re.split(r"\n\S[^\n]*\n[-~=]{3,}\n|\n\.\. \w+: ", body)[0]
            for name, body in zip(parts[1::2], parts[2::2])}


def _rows(block: str) -> list[str]:
    """The first cell of each row of a list-table, without its backticks (the header too)."""
    return [re.sub(r"``", "", cell).strip() for cell in
            re.findall(r"^   \* - (.+)$", block, flags=re.M)][1:]


def test_the_reference_lists_every_key_of_every_table_and_no_other():
    documented = {name: _rows(block) for name, block in _blocks("keys").items()}
    assert set(documented) == set(_KEYS)
    for table, keys in _KEYS.items():
        assert sorted(documented[table]) == sorted(keys), table


def _row_text(table: str, key: str) -> str:
    block = _blocks("keys")[table]
    row = re.search(rf"^   \* - ``{re.escape(key)}``\n(.*?)(?=^   \* - ``|\Z)", block,
                    flags=re.M | re.S)
    return " ".join(row.group(1).split())


def test_the_reference_names_every_valid_choice():
    from indicial.wind.admittance import ADMITTANCES
    from indicial.wind.turbulence import SPECTRA

    for table, key, options in [("bridge", "kind", bridges._KINDS),
                                ("bridge.aerodynamics", "kind", bridges._AERO),
                                ("bridge.aerodynamics", "theta", polimi.THETA_CONVENTIONS),
                                ("bridge.wind", "kind", SPECTRA),
                                ("bridge.wind", "admittance", ADMITTANCES)]:
        text = _row_text(table, key)
        assert all(f'``"{o}"``' in text for o in options), (table, key, text)


def test_the_mode_shape_columns_and_conventions_are_the_readers():
    assert tuple(_rows(_blocks("columns")["mode shapes"])) == mode_shapes._CSV_COLUMNS
    block = _blocks("conventions")["mode shapes"]
    rows = re.findall(r'^   \* - ``"(.+)"``\n     - ``(.+)``$', block, flags=re.M)
    assert [label for label, _ in rows] == list(mode_shapes.MODE_CONVENTIONS)
    for label, formula in rows:
        signs = tuple(-1.0 if c.strip().startswith("-") else 1.0 for c in formula.split(","))
        assert signs == mode_shapes.MODE_CONVENTIONS[label], label


def _literal_after(text: str, intro: str) -> str:
    """The indented literal block after the paragraph ending in ``intro``."""
    body = text.split(intro, 1)[1]
    return "\n".join(ln[4:] for ln in re.match(r"\n\n((?:    .*\n|\n)+)", body).group(1)
                     .splitlines()) + "\n"


def test_the_pages_csv_examples_read(tmp_path):
    text = PAGE.read_text(encoding="utf-8")
    shapes = tmp_path / "shapes.csv"
    shapes.write_text(_literal_after(text, "``iabse-2a-modeshapes.csv``::"), encoding="utf-8")
    x, _, f = mode_shapes.read_mode_shapes(shapes, "z-up/wind+y/rx-right-hand")
    assert x.tolist() == [-1348.0, -1296.0] and f.tolist() == [0.0521]
    table = tmp_path / "bb3.csv"
    table.write_text(_literal_after(text, "``iabse-2a/derivatives-BB3-polimi.csv``)::"),
                     encoding="utf-8")
    fd = polimi.read_polimi_derivatives(table, "BB3")
    assert fd.U_red_range == (1.3, 1.7)
    header = table.read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header == _rows(_blocks("columns")["polimi"])


def test_a_users_own_file_needs_no_source_or_licence():
    """The page's minimal example has neither; both were required ("missing key
    'bridge.source'")."""
    example = PAGE.read_text(encoding="utf-8").split(".. code-block:: toml\n", 1)[1]
    toml = "\n".join(ln[4:] for ln in re.match(r"\n((?:    .*\n|\n)+)", example).group(1)
                     .splitlines())
    case = parse_bridge_case(toml, "my-section.toml")
    assert (case.name, case.source, case.licence) == ("my-section", "", "")
    assert case.structure.f_torsion == 0.40


@pytest.mark.parametrize("name", sorted(shipped_bridge_cases()))
def test_every_shipped_case_states_its_source_and_licence(name):
    path = shipped_bridge_cases()[name]
    table = tomllib.loads(path.read_text(encoding="utf-8"))["bridge"]
    for key in ("source", "licence"):
        assert isinstance(table.get(key), str) and len(table[key].strip()) > 10, (name, key)
    case = read_bridge_case(name)
    assert case.source == table["source"] and case.licence == table["licence"]
