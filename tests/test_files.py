"""Output files are written whole or not at all."""

import json

import numpy as np
import pytest

from indicial._support import files as _files


def test_write_text_replaces_whole(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("old")
    _files.write_text(p, "new,content\n")
    assert p.read_text() == "new,content\n"
    assert [f.name for f in tmp_path.iterdir()] == ["t.csv"]


def test_failed_write_leaves_nothing_behind(tmp_path):
    p = tmp_path / "t.json"
    p.write_text("{}")
    with pytest.raises(TypeError):
        _files.write_json(p, {"x": object()})  # not serialisable: fails before writing
    with pytest.raises(RuntimeError):
        with _files._replacing(p) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("interrupted")
    assert p.read_text() == "{}"  # the old file is intact
    assert [f.name for f in tmp_path.iterdir()] == ["t.json"]  # no temporary left


def test_output_dir_must_be_a_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(ValueError, match="exists and is not a folder"):
        _files.output_dir(f)
    assert _files.output_dir(tmp_path / "a" / "b").is_dir()


def _strict_loads(text):
    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_json_is_strict_nan_and_inf_become_null(tmp_path, capsys):
    """RFC 8259 JSON has no NaN/Infinity; undefined values (a fit's standard error) are null."""
    import argparse

    from indicial.cli._output import emit as _emit

    data = {"se": float("nan"), "U": np.float64(np.inf), "a": np.array([1.0, -np.inf]),
            "ok": 2.5, "n": np.int64(3)}
    expected = {"se": None, "U": None, "a": [1.0, None], "ok": 2.5, "n": 3}
    _files.write_json(tmp_path / "d.json", data)
    assert _strict_loads((tmp_path / "d.json").read_text()) == expected
    _emit(argparse.Namespace(json=True), data, [])  # what --json prints on stdout
    assert _strict_loads(capsys.readouterr().out) == expected


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_files_honour_the_umask(tmp_path, umask):
    """New files get 0666 & ~umask like any other program's, not mkstemp's 0600."""
    import os

    old = os.umask(umask)
    try:
        paths = [_files.write_text(tmp_path / "a.csv", "x\n"),
                 _files.write_json(tmp_path / "b.json", {})]
    finally:
        os.umask(old)
    for p in paths:
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask


def test_output_dir_that_cannot_be_made_is_a_value_error(tmp_path):
    """A parent that is a file (or any OSError of mkdir) is one ValueError naming --out."""
    (tmp_path / "afile").write_text("")
    with pytest.raises(ValueError, match=r"--out '.*afile/sub' cannot be created: Not a dir"):
        _files.output_dir(tmp_path / "afile" / "sub")
