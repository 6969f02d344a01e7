"""The general section and load model: offset axes, three inputs, added mass, Lin.

Thin-airfoil theory, the exact limit of all this, has its own file
(``test_thin_airfoil.py``).
"""

import dataclasses

import numpy as np
import pytest

from indicial import (
    IndicialFunction,
    LoadModel,
    LoadTerm,
    Section,
    eigen_flutter,
    flat_plate_derivatives,
    flutter_onset,
    lin_model,
    presets,
    state_space,
    theodorsen_derivatives,
)
from indicial.aero.loads import INPUTS
from indicial.analysis.statespace import assemble

from .conftest import RHO

GOOD = dict(m=3.810, I=0.037, f_heave=5.87, f_torsion=8.30, zeta_heave=0.0018,
            zeta_torsion=0.0028, B=0.375)


# ----------------------------------------------------------------------- the section


def test_coupled_still_air_frequencies():
    """With the centre of mass x_alpha b aft of the elastic axis the undamped still-air
    frequencies solve (k_y - w^2 m)(k_a - w^2 I) - w^4 S^2 = 0, S = m x_alpha b
    (Bisplinghoff, Ashley & Halfman 1955, Sec. 9-1); A(U) at U = 0 is the structure."""
    s = Section(**(GOOD | {"zeta_heave": 0.0, "zeta_torsion": 0.0, "a": 0.2, "x_alpha": 0.25}))
    S = s.m * s.x_alpha * s.b
    # quadratic in w^2: (m I - S^2) w^4 - (m k_a + I k_y) w^2 + k_y k_a = 0
    w2 = np.roots([s.m * s.I - S**2, -(s.m * s.k_torsion + s.I * s.k_heave),
                   s.k_heave * s.k_torsion])
    A0 = assemble(s, presets.STREAMLINED_MODEL, RHO).A0[:4, :4]
    lam = np.linalg.eigvals(A0)
    assert np.allclose(np.sort(lam.imag[lam.imag > 0]), np.sort(np.sqrt(w2.real)), rtol=1e-12)
    assert np.allclose(lam.real, 0.0, atol=1e-9)
    assert np.allclose(s.mass_matrix, [[s.m, S], [S, s.I]])


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("a", 1.5, r"a must lie in \[-1, 1\], got 1.5"),
        ("a", -1.01, r"a must lie in \[-1, 1\]"),
        ("x_alpha", -1.2, r"x_alpha must lie in \[-1, 1\], got -1.2"),
        ("x_alpha", np.inf, "x_alpha must be finite"),
    ],
)
def test_bad_axes(key, value, match):
    with pytest.raises(ValueError, match=match):
        Section(**(GOOD | {key: value}))


def test_mass_matrix_not_positive_definite_names_I_and_x_alpha():
    # m (x_alpha b)^2 = 3.81 (0.9 * 0.1875)^2 = 0.1085 > I = 0.037
    with pytest.raises(ValueError, match=r"positive definite: need I > m \(x_alpha b\)\^2 = 0.108"
                       r".*I = 0.037 with x_alpha = 0.9"):
        Section(**(GOOD | {"x_alpha": 0.9}))
    # the boundary itself (a singular mass matrix) is refused too
    b = GOOD["B"] / 2
    I_edge = GOOD["m"] * (0.5 * b) ** 2
    with pytest.raises(ValueError, match="positive definite"):
        Section(**(GOOD | {"x_alpha": 0.5, "I": I_edge}))
    Section(**(GOOD | {"x_alpha": 0.5, "I": I_edge * (1 + 1e-9)}))  # just inside is fine


# ------------------------------------------------------- defaults change nothing


def test_defaults_reproduce_the_core_numbers():
    """shared/design/model.md: 15.25/7.34, 5.37/7.60, 7.18/7.37 (state space, rho = 1.25)
    and the Theodorsen p-k rows 20.11/6.84, 20.34/5.19, to the printed digits, with the
    new defaults spelt out (a = 0, x_alpha = 0, exact C(k), moment about mid-chord)."""
    expected = {"streamlined": (15.25, 7.34), "bluff-1": (5.37, 7.60), "bluff-2": (7.18, 7.37)}
    for key, (U, f) in expected.items():
        c = presets.CASES[key]
        section = dataclasses.replace(c.section, a=0.0, x_alpha=0.0)
        assert section == c.section
        assert c.model.as_load_model().elastic_axis is None
        r = flutter_onset(section, c.model, RHO)
        assert (round(r.U, 2), round(r.f, 2)) == (U, f), key
    grid = np.linspace(0.5, 60.0, 600)
    for section, (U, f) in [(presets.STREAMLINED_SECTION, (20.11, 6.84)),
                            (presets.BLUFF_SECTION, (20.34, 5.19))]:
        table = eigen_flutter(section, flat_plate_derivatives(grid), RHO)
        exact = eigen_flutter(section, theodorsen_derivatives(), RHO)
        assert (round(table.U, 2), round(table.f, 2)) == (U, f)
        assert (round(exact.U, 2), round(exact.f, 2)) == (U, f)
        assert exact.U == pytest.approx(table.U, rel=1e-4)  # interpolation error only


# ------------------------------------------ a general model on all three inputs


def _random_model(rng):
    """Terms on all three inputs for both forces, random direct and rate matrices."""
    terms = []
    for force in ("lift", "moment"):
        for inp in INPUTS[:3]:  # the 2-DoF inputs
            n = int(rng.integers(1, 3))
            fn = IndicialFunction(
                [(rng.uniform(-1, 1), rng.uniform(0.05, 3.0)) for _ in range(n)],
                a0=rng.uniform(0.5, 1.5),
            )
            terms.append(LoadTerm(force, inp, rng.uniform(-3, 3), fn))
    return LoadModel(terms, direct=rng.uniform(-2, 2, (2, 3)), rate=rng.uniform(-0.5, 0.5, (2, 3)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_state_space_of_a_general_model_is_its_harmonic_response(seed):
    """Time domain against frequency domain for an arbitrary model: the frequency
    response of control.StateSpace (A, B, C, D with the added mass moved to the left)
    must be the model's own motion_coefficients, on an asymmetric section."""
    rng = np.random.default_rng(seed)
    model = _random_model(rng)
    s = Section(**(GOOD | {"a": -0.25, "x_alpha": 0.2}))
    U = 6.0
    sys = state_space(s, model, U=U, rho=RHO)
    assert sys.nstates == 4 + model.n_states
    for U_red in (0.7, 3.0, 15.0):
        omega = 2 * np.pi * U / (U_red * s.B)
        H = sys(1j * omega)
        S = np.diag([-1.0, 1.0])
        Z = s.stiffness_matrix - omega**2 * s.mass_matrix + 1j * omega * s.damping_matrix
        X_ss = np.linalg.solve(S, Z) - np.linalg.inv(H[:2])
        K = omega * s.B / U
        q = 0.5 * RHO * U**2
        X = model.motion_coefficients(K)  # F_L/(q B), M/(q B^2) per (y/B, alpha)
        X_model = q * np.array([[X[0, 0], s.B * X[0, 1]], [s.B * X[1, 0], s.B**2 * X[1, 1]]])
        assert np.allclose(X_ss, X_model, rtol=1e-8, atol=1e-10 * np.abs(X_model).max())
        assert np.allclose(H[2:], X_model @ H[:2], rtol=1e-8, atol=1e-10 * np.abs(H[2:]).max())


def test_state_space_onset_equals_pk_for_a_general_model():
    """The same cross-check as for the thin airfoil, for a model with memory on the
    torsional velocity and added-mass terms that is not thin-airfoil theory."""
    none = IndicialFunction(())
    model = LoadModel(
        (
            LoadTerm("lift", "heave_velocity", 6.0, IndicialFunction([(0.6, 0.4)])),
            LoadTerm("lift", "torsion", 6.0, IndicialFunction([(0.5, 0.3)])),
            LoadTerm("lift", "torsion_velocity", 2.0, IndicialFunction([(0.4, 1.2)])),
            LoadTerm("moment", "heave_velocity", 1.2, IndicialFunction([(0.3, 2.0)])),
            LoadTerm("moment", "torsion", 1.2, IndicialFunction([(0.8, 0.2)])),
            LoadTerm("moment", "torsion_velocity", -0.5, none),
        ),
        direct=[[0.0, 0.0, 2.0], [0.0, 0.0, -0.6]],
        rate=[[3.0, 0.0, 0.4], [0.3, 0.0, -0.2]],
    )
    s = Section(**(GOOD | {"a": 0.1, "x_alpha": 0.1}))
    ss = flutter_onset(s, model, RHO)
    pk = eigen_flutter(s, model, RHO)
    assert ss.found and pk.found
    assert ss.U == pytest.approx(pk.U, rel=1e-6)
    assert ss.f == pytest.approx(pk.f, rel=1e-6)


# ------------------------------------------------------------------- Lin's formulation


def _lin_builder(CL, CM, groups):
    """x = (d_Ly, d_La, d_My, d_Ma, then (a_i, log b_i) per group of phi_Ly, phi_La,
    phi_My, phi_Ma); the heave functions have a0 = 0, the torsion ones a0 = 1."""
    def build(x):
        d, rest = x[:4], x[4:]
        funcs, i = [], 0
        for n, a0 in zip(groups, (0.0, 1.0, 0.0, 1.0)):
            pairs = rest[i:i + 2 * n].reshape(n, 2)
            i += 2 * n
            funcs.append(IndicialFunction([(c, np.exp(lb)) for c, lb in pairs], a0=a0))
        return lin_model(CL, CM, *funcs, d_Ly=d[0], d_La=d[1], d_My=d[2], d_Ma=d[3])
    return build


def _paper_as_lin(paper):
    """Lin's formulation contains the Scanlan-like one: Phi_hy = a0 - sum a_i e^{-b_i s}
    on w = y'/U is d_hy = Phi_hy(0) on y'/U plus phi_hy = sum 2 a_i b_i e^{-b_i s} on
    y/B (harmonically, i K (1 - a ik/(b + ik)) = i K (1 - a) + 2 a b ik/(b + ik));
    the torsion functions are the same, d_ha = 0."""
    def heave(f):
        return IndicialFunction([(-2 * a * b, b) for a, b in f.terms], a0=0.0)
    return lin_model(
        paper.CL_slope, paper.CM_slope, heave(paper.lift_heave), paper.lift_torsion,
        heave(paper.moment_heave), paper.moment_torsion,
        d_Ly=paper.lift_heave.initial, d_My=paper.moment_heave.initial,
    )


@pytest.mark.parametrize("case", sorted(presets.CASES))
def test_lin_contains_the_paper_model(case):
    c = presets.CASES[case]
    lin = _paper_as_lin(c.model)
    grid = np.linspace(0.5, 30.0, 80)
    want = c.model.derivatives(grid).as_array()
    assert np.allclose(lin.derivatives(grid).as_array(), want, rtol=1e-12,
                       atol=1e-12 * np.abs(want).max())
    assert flutter_onset(c.section, lin, RHO).U == pytest.approx(
        flutter_onset(c.section, c.model, RHO).U, rel=1e-9
    )


def test_lin_quasi_steady_terms():
    """d_hk alone (no memory): F_L/(q B) = CL' (d_Ly y'/U + d_La B alpha'/U) and the
    same for the moment, so the derivatives are H1* = -CL' d_Ly / K,
    H2* = -CL' d_La / K (Scanlan's lift down), A1* = CM' d_My / K, A2* = CM' d_Ma / K."""
    none0 = IndicialFunction((), a0=0.0)
    lin = lin_model(2.0, -1.5, none0, none0, none0, none0,
                    d_Ly=0.3, d_La=-0.7, d_My=0.4, d_Ma=1.1)
    U_red = np.array([2.0, 5.0, 11.0])
    K = 2 * np.pi / U_red
    H1, H2, H3, H4, A1, A2, A3, A4 = lin.derivatives(U_red).as_array()
    assert np.allclose(H1, -2.0 * 0.3 / K) and np.allclose(H2, -2.0 * -0.7 / K)
    assert np.allclose(A1, -1.5 * 0.4 / K) and np.allclose(A2, -1.5 * 1.1 / K)
    assert np.allclose([H3, H4, A3, A4], 0.0, atol=1e-15)


def test_lin_fitted_to_the_streamlined_model_predicts_its_onset():
    """Issue 6: Lin's formulation fitted (identify.fit_load_model, all eight derivatives)
    to the derivatives of the paper's Tables 2-3 model predicts its flutter onset within
    2 % (measured: the fit recovers the exact equivalent, onset equal to ~1e-14)."""
    from indicial.identify.general import fit_load_model

    c = presets.CASES["streamlined"]
    build = _lin_builder(c.model.CL_slope, c.model.CM_slope, (1, 1, 1, 1))
    data = c.model.derivatives(np.linspace(1.0, 16.0, 30))
    x0 = np.array([0.5, 0.0, 0.5, 0.0] + [-1.0, 0.0, 0.5, 0.0] * 2)
    lo = np.r_[[-5.0] * 4, [-50.0, np.log(0.01)] * 4]
    hi = np.r_[[5.0] * 4, [50.0, np.log(100.0)] * 4]
    fit = fit_load_model(data, build, x0, lo, hi)
    assert fit.converged and fit.max_residual < 1e-6
    lin = flutter_onset(c.section, fit.model, RHO)
    paper = flutter_onset(c.section, c.model, RHO)
    assert lin.U == pytest.approx(paper.U, rel=0.02)
    assert lin.f == pytest.approx(paper.f, rel=0.02)


def test_lin_fitted_to_the_two_group_bluff_model_from_random_starts():
    """Tables 8-9 (two groups for the moment): Lin with two groups in phi_My, phi_Ma,
    fitted from six seeded random starts, predicts the onset within 2 %."""
    from indicial.identify.general import fit_load_model

    c = presets.CASES["bluff-2"]
    groups = (1, 1, 2, 2)
    build = _lin_builder(c.model.CL_slope, c.model.CM_slope, groups)
    data = c.model.derivatives(np.linspace(1.0, 12.0, 40))
    n = sum(groups)
    rng = np.random.default_rng(1)
    x0 = np.array([
        np.r_[rng.uniform(-1, 1, 4),
              np.column_stack([rng.uniform(-2, 2, n), np.log(rng.uniform(0.1, 3, n))]).ravel()]
        for _ in range(6)
    ])
    lo = np.r_[[-10.0] * 4, [-100.0, np.log(0.01)] * n]
    hi = np.r_[[10.0] * 4, [100.0, np.log(100.0)] * n]
    fit = fit_load_model(data, build, x0, lo, hi)
    assert fit.max_residual < 0.01
    lin = flutter_onset(c.section, fit.model, RHO)
    paper = flutter_onset(c.section, c.model, RHO)
    assert lin.U == pytest.approx(paper.U, rel=0.02)
    assert lin.f == pytest.approx(paper.f, rel=0.02)


def test_lin_bad_input():
    ok = IndicialFunction([(0.5, 1.0)], a0=0.0)
    with pytest.raises(ValueError, match="lift_heave must have a0 = 0"):
        lin_model(6.0, 1.0, IndicialFunction([(0.5, 1.0)]), ok, ok, ok)
    with pytest.raises(ValueError, match="moment_heave must have a0 = 0"):
        lin_model(6.0, 1.0, ok, ok, [(0.5, 1.0)], ok)
    with pytest.raises(ValueError, match="d_Ma must be finite"):
        lin_model(6.0, 1.0, ok, ok, ok, ok, d_Ma=np.nan)
    with pytest.raises(ValueError, match="lift_torsion must be an IndicialFunction"):
        lin_model(6.0, 1.0, ok, "fast", ok, ok)


def test_bad_elastic_axis_and_derivative_source():
    with pytest.raises(ValueError, match=r"elastic_axis must lie in \[-1, 1\]"):
        LoadModel((), elastic_axis=2.0)
    with pytest.raises(ValueError, match="derivatives must be FlutterDerivatives, ExactDerivatives"):
        eigen_flutter(presets.STREAMLINED_SECTION, "Theodorsen", RHO)
    with pytest.raises(ValueError, match="U_red must be > 0"):
        theodorsen_derivatives().values([1.0, -2.0])
