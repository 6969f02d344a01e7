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
