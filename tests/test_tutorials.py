"""Every tutorial in docs/tutorials runs, quickly (INDICIAL_TUTORIAL_QUICK=1).

The tutorials check their own numbers with ``assert`` (state space = p-k at the onset,
the history solver first order in dt, two groups fit the bluff deck better and give
back Table 10 (d), the thin airfoil = Theodorsen within 2 %), so a stale tutorial fails
here, and each must leave its figures behind.
"""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: ``../shared`` beside the repository, as in conftest.py (optional: Part 2 of tutorial (c)).
SHARED = Path(__file__).resolve().parents[1].parent / "shared"
TUTORIALS = sorted((Path(__file__).resolve().parents[1] / "docs" / "tutorials").glob("*.py"))


def test_every_tutorial_is_in_the_docs():
    listed = (Path(__file__).resolve().parents[1] / "docs" / "tutorials.rst").read_text()
    assert {"flutter_two_decks", "identification", "own_deck", "time_domain",
            "full_bridge"} <= {p.stem for p in TUTORIALS}
    for p in TUTORIALS:
        assert f"tutorials/{p.name}" in listed, f"{p.name} is not in docs/tutorials.rst"


@pytest.mark.parametrize("path", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs(path, tmp_path, monkeypatch):
    monkeypatch.setenv("INDICIAL_TUTORIAL_QUICK", "1")
    monkeypatch.setenv("INDICIAL_TUTORIAL_OUT", str(tmp_path))
    data = SHARED / "data"
    monkeypatch.setenv("INDICIAL_SHARED_DATA", str(data if data.is_dir() else tmp_path / "none"))
    monkeypatch.chdir(tmp_path)
    try:
        runpy.run_path(str(path), run_name="__main__")
    finally:
        plt.close("all")
    pngs = list(tmp_path.rglob("*.png"))
    assert pngs and all(p.stat().st_size > 0 for p in pngs)
