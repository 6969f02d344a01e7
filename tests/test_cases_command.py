"""``indicial cases``: list the shipped cases, show one, copy one (issue 21 item 16).

Before, a newcomer could not list the shipped cases: ``flutter --help`` named 5 of 10,
and only the error for an unknown name listed them all.
"""

from __future__ import annotations

import json
import sys

import pytest

from indicial.cases import presets
from indicial.cases.sections import parse_case, read_case, shipped_cases
from indicial.cli.entry import main

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def _published_keys(path) -> dict:
    """The case file's own published table, read as plain TOML."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return data.get("published") or data.get("bridge", {}).get("published", {})


def test_cases_lists_every_shipped_case_with_description_and_published_values(capsys):
    assert main(["cases"]) == 0
    out = capsys.readouterr().out
    for name, path in shipped_cases().items():
        line = next(x for x in out.splitlines() if x.split()[:1] == [name])
        published = _published_keys(path)
        assert published, f"{name} has no published values"
        assert f"flutter {published['flutter_speed']:g} m/s" in line, name
        if "flutter_frequency" in published:
            assert f"{published['flutter_frequency']:g} Hz" in line, name
        assert read_case(name).description in out
    assert "indicial cases show NAME" in out and "indicial cases copy NAME DIR" in out


def test_cases_json_lists_the_same(capsys):
    assert main(["cases", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["cases"]
    assert sorted(r["name"] for r in rows) == sorted(shipped_cases())
    by_name = {r["name"]: r for r in rows}
    assert by_name["iabse-2a"]["published"]["flutter_speed"] == 69.8
    assert by_name["iabse-2a"]["kind"] == "bridge modal"
    assert by_name["bluff-2"]["published"]["flutter_speed"] == 7.20


@pytest.mark.parametrize("name, table", [
    ("streamlined", presets.TABLE_4[2]), ("streamlined-flat-plate", presets.TABLE_4[0]),
    ("bluff-1", presets.TABLE_10[2]), ("bluff-2", presets.TABLE_10[3]),
    ("bluff-flat-plate", presets.TABLE_10[0])])
def test_section_cases_publish_the_papers_rows(name, table):
    """The [published] keys of the paper's case files are its Tables 4 and 10."""
    published = read_case(name).published
    assert (published["flutter_speed"], published["flutter_frequency"]) == (table.U, table.f)
    assert f"Table {table.table} ({table.row})" in published["reference"]


def test_a_bad_published_value_names_the_key():
    text = 'rho = 1.25\n[published]\nflutter_speed = "fast"\n'
    with pytest.raises(ValueError, match=r"key 'published.flutter_speed' must be a number"):
        parse_case(text)
    assert parse_case("rho = 1.25\n").published == {}


def test_cases_show_prints_the_file_and_its_path(capsys):
    assert main(["cases", "show", "iabse-1.1c"]) == 0
    out = capsys.readouterr().out
    path = shipped_cases()["iabse-1.1c"]
    assert out.startswith(f"# {path}\n")
    assert path.read_text(encoding="utf-8").rstrip("\n") in out
    assert "derivatives-SB-polimi.csv" in out.splitlines()[-2]  # the file it references


def test_cases_copy_copies_the_case_and_its_files_and_keeps_an_earlier_copy(tmp_path, capsys):
    mine = tmp_path / "mine"
    assert main(["cases", "copy", "iabse-2a", str(mine)]) == 0
    source = shipped_cases()["iabse-2a"].parent
    names = ["iabse-2a.toml", "iabse-2a-modeshapes.csv", "derivatives-BB3-polimi.csv"]
    for n in names:
        assert (mine / n).read_bytes() == (source / n).read_bytes()
    assert sorted(p.name for p in mine.iterdir()) == sorted([*names, "manifest.json"])
    copied = read_case(mine / "iabse-2a.toml")  # it reads where it is
    assert copied.path == mine / "iabse-2a.toml" and copied.section.n_nodes == 71
    capsys.readouterr()

    toml = mine / "iabse-2a.toml"
    toml.write_text(toml.read_text() + "# my edit\n")
    assert main(["cases", "--copy", "iabse-2a", str(mine)]) == 2
    err = capsys.readouterr().err
    assert "DIR" in err and str(mine) in err and "--force" in err
    assert toml.read_text().endswith("# my edit\n")  # kept
    assert main(["cases", "--copy", "iabse-2a", str(mine), "--force"]) == 0
    assert toml.read_bytes() == (source / "iabse-2a.toml").read_bytes()


def test_cases_copy_of_a_section_case_copies_one_file(tmp_path, capsys):
    assert main(["cases", "copy", "streamlined", str(tmp_path / "s")]) == 0
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["manifest.json",
                                                                  "streamlined.toml"]


@pytest.mark.parametrize("argv, said", [
    (["cases", "show"], "needs the NAME"),
    (["cases", "copy", "streamlined"], "needs the DIR"),
    (["cases", "show", "nope"], "case file 'nope' not found"),
    (["cases", "streamlined"], "invalid choice"),
])
def test_cases_usage_errors(argv, said, capsys):
    try:
        status = main(argv)
    except SystemExit as stop:
        status = stop.code
    assert status == 2
    assert said in capsys.readouterr().err


def test_flutter_help_points_to_indicial_cases(capsys):
    with pytest.raises(SystemExit):
        main(["flutter", "--help"])
    out = capsys.readouterr().out
    assert "indicial cases" in out and "bluff-flat-plate" not in out
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "cases" in capsys.readouterr().out
