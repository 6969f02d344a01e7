"""Karpel's minimum-state form of the three-component load model (issue 18)."""

from __future__ import annotations

import numpy as np
import pytest

from indicial.aero.derivatives import ALL_NAMES, FlutterDerivatives
from indicial.aero.functions import IndicialFunction
from indicial.aero.loads import LoadModel, LoadTerm
from indicial.identify.minimum_state import fit_minimum_state
from indicial.identify.separable import FitWarning


def test_thin_airfoils_derivatives_are_fitted_back_with_its_rates():
    # Jones' two groups, shared by both entries: a minimum-state model of two lags
    from indicial import thin_airfoil

    fit = fit_minimum_state(thin_airfoil().derivatives(np.linspace(1.0, 40.0, 40)), 2)
    assert max(fit.residual.values()) < 1e-10
    np.testing.assert_allclose(np.sort(fit.decay), [0.0455, 0.3], rtol=1e-6)
    assert fit.converged and not fit.flags


def test_a_rank_one_three_component_model_is_fitted_back():
    # residues d_hc = D_h E_c of two rates on all nine entries, lateral ones included
    b = (0.08, 0.6)
    D = np.array([[0.3, -0.2], [-1.0, 0.5], [0.4, 0.7]])  # drag, lift, moment
    E = np.array([[0.5, 1.0, 2.0], [-0.3, 0.8, 1.5]])  # lateral, heave, torsion
    inputs = ("lateral_velocity", "heave_velocity", "torsion")
    terms = [LoadTerm(force, inputs[c], 1.0, IndicialFunction(
        tuple((-D[h, j] * E[j, c], b[j]) for j in range(2)), a0=0.0))
        for h, force in enumerate(("drag", "lift", "moment")) for c in range(3)]
    model = LoadModel(tuple(terms), direct=np.full((3, 4), 0.1), name="rank one")
    grid = np.geomspace(2.0, 30.0, 30)
    own = FlutterDerivatives.from_array(grid, model.derivative_values_all(grid),
                                        given=ALL_NAMES)
    fit = fit_minimum_state(own, 2, decay_range=(0.02, 3.0))
    assert max(fit.residual.values()) < 1e-6
    np.testing.assert_allclose(np.sort(fit.decay), b, rtol=1e-5)


def test_a_rate_on_a_bound_warns_and_bad_input_is_named():
    from indicial import thin_airfoil

    data = thin_airfoil().derivatives(np.linspace(1.0, 40.0, 40))
    with pytest.warns(FitWarning, match=r"fit_minimum_state: b1 on a bound") as record:
        fit = fit_minimum_state(data, 1, decay_range=(0.5, 3.0))  # the data want ~0.1
    assert fit.decay[0] == pytest.approx(0.5) and record[0].message.flags == fit.flags
    with pytest.raises(ValueError, match="n_lags"):
        fit_minimum_state(data, -1)
