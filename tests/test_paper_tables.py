"""The paper's Tables 4 and 10, recomputed (Costa & Borri 2006, doi:10.1016/j.jweia.2006.06.004).

The air density is not printed in the paper; rho = 1.25 kg/m^3 reproduces it
(shared/design/model.md). The issue asks for 1.5 % in U_crit and 1 % in f_crit.
"""

import numpy as np
import pytest

from indicial import eigen_flutter, flat_plate_derivatives, flutter_onset, presets
from indicial.workflows.reproduce import compute_tables

from .conftest import RHO

T4 = {r.row: r for r in presets.TABLE_4}
T10 = {r.row: r for r in presets.TABLE_10}


@pytest.mark.parametrize(
    "case, published",
    [
        ("streamlined", T4["c"]),  # Table 4 (c): 15.35 m/s, 7.32 Hz
        ("bluff-1", T10["c"]),  # Table 10 (c): 5.35 m/s, 7.59 Hz
        ("bluff-2", T10["d"]),  # Table 10 (d): 7.20 m/s, 7.36 Hz
    ],
)
def test_indicial_rows(case, published):
    c = presets.CASES[case]
    r = flutter_onset(c.section, c.model, RHO)
    assert r.found and r.kind == "flutter"
    assert r.U == pytest.approx(published.U, rel=0.015)
    assert r.f == pytest.approx(published.f, rel=0.01)
    # Torsion-driven in all three cases (the paper: coupled flutter from the torsion
    # branch for B/D = 12.5, single-mode torsional flutter for B/D = 5).
    assert r.branch == "torsion"


@pytest.mark.parametrize(
    "section, published",
    [
        (presets.STREAMLINED_SECTION, T4["a"]),  # Table 4 (a): 19.90 m/s, 6.84 Hz
        (presets.BLUFF_SECTION, T10["a"]),  # Table 10 (a): 20.32 m/s, 5.19 Hz
    ],
)
def test_theodorsen_rows(section, published):
    fd = flat_plate_derivatives(np.linspace(0.5, 60.0, 600))
    r = eigen_flutter(section, fd, RHO)
    assert r.found and r.method == "p-k"
    assert r.U == pytest.approx(published.U, rel=0.015)
    assert r.f == pytest.approx(published.f, rel=0.01)


def test_model_md_numbers():
    # shared/design/model.md, "Numbers already checked": 15.25/7.34, 5.37/7.60, 7.18/7.37
    # to the printed digits.
    expected = {"streamlined": (15.25, 7.34), "bluff-1": (5.37, 7.60), "bluff-2": (7.18, 7.37)}
    for key, (U, f) in expected.items():
        c = presets.CASES[key]
        r = flutter_onset(c.section, c.model, RHO)
        assert round(r.U, 2) == U and round(r.f, 2) == f, key


def test_fig4_eigenfrequencies():
    # model.md: at U = 11.69 m/s (paper Fig. 4) the B/D = 12.5 model's eigen-frequencies
    # are 6.02 Hz and 7.77 Hz (the paper's simulation gave 5.98 and 7.81 Hz).
    c = presets.CASES["streamlined"]
    r = flutter_onset(c.section, c.model, RHO, U_max=11.69, n_grid=3)
    assert not r.found
    f = r.sweep.frequency[:, -1]
    assert f[0] == pytest.approx(6.02, abs=0.005)
    assert f[1] == pytest.approx(7.77, abs=0.005)


def test_reproduce_rows_say_what_they_cannot_compute():
    rows = compute_tables(RHO)
    by = {(r.table, r.row): r for r in rows}
    assert len(rows) == 9
    for key in [(4, "b"), (10, "b")]:
        assert by[key].U is None and "Matsumoto" in by[key].how
    for key in [(4, "d"), (10, "e")]:
        assert by[key].U is None and "measurement" in by[key].how
    for key in [(4, "a"), (4, "c"), (10, "a"), (10, "c"), (10, "d")]:
        assert abs(by[key].dU) < 0.015 and abs(by[key].df) < 0.01
