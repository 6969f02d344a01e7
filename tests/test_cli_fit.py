"""``indicial fit --section``: the candidates fitted for the structure's onset and one
recommended (issue 11 item 4). The data are the paper's Tables 8-9 model's own
derivatives, whose p-k onset is that model's (7.18 m/s, Table 10 (d): 7.20 m/s): two
groups fit them exactly, one cannot (Table 10 (c), 5.35 m/s)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from indicial import presets, write_flutter_derivatives
from indicial.cli.entry import main


def test_fit_for_a_section_recommends_two_groups(tmp_path, capsys):
    data = tmp_path / "bluff.csv"
    write_flutter_derivatives(data, presets.BLUFF_MODEL_2.derivatives(np.linspace(1.0, 16.0, 16)))
    code = main(["fit", str(data), "--groups", "1", "2", "--section", "bluff-2", "--json",
                 "--out", str(tmp_path / "o")])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    one, two = out["fits"]
    assert out["reference"]["U"] == pytest.approx(7.18, abs=0.01)
    assert abs(two["onset_error"]) < 0.005 and two["recommended"] and not one["recommended"]
    assert abs(one["onset_error"]) > 0.1
    assert "recommended: groups 2 2 2 2" in out["recommendation"]
