"""The state-space model against the paper's Eq. 12-13 and the still-air structure."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from indicial import IndicialModel, Section, presets, state_space
from indicial.analysis.statespace import assemble

from .conftest import RHO


def test_names_and_shapes():
    sys = state_space(presets.BLUFF_SECTION, presets.BLUFF_MODEL_2, U=7.2, rho=RHO)
    # Tables 8-9: one group for each lift function, two for each moment function.
    assert sys.nstates == 4 + 1 + 1 + 2 + 2
    assert sys.state_labels[:4] == ["y", "alpha", "ydot", "alphadot"]
    assert sys.state_labels[4:] == ["z_Ly1", "z_La1", "z_My1", "z_My2", "z_Ma1", "z_Ma2"]
    assert sys.input_labels == ["L_ext", "M_ext"]
    assert sys.output_labels == ["y", "alpha", "L_se", "M_se"]


def _scanlan_forces(fd, section, U, rho, omega):
    """Motion -> force matrix X (lift up, moment nose-up) from Scanlan's expression.

    L (down) = q B [K H1 ydot/U + K H2 B alphadot/U + K^2 H3 alpha + K^2 H4 y/B],
    M = q B^2 [K A1 ydot/U + K A2 B alphadot/U + K^2 A3 alpha + K^2 A4 y/B].
    """
    B = section.B
    q = 0.5 * rho * U**2
    K = omega * B / U
    H1, H2, H3, H4, A1, A2, A3, A4 = fd.values(2 * np.pi / K)
    iw = 1j * omega
    lift_down = q * B * np.array([K * H1 * iw / U + K**2 * H4 / B, K * H2 * B * iw / U + K**2 * H3])
    moment = q * B**2 * np.array([K * A1 * iw / U + K**2 * A4 / B, K * A2 * B * iw / U + K**2 * A3])
    return np.vstack([-lift_down, moment])


@pytest.mark.parametrize("case", ["streamlined", "bluff-1", "bluff-2"])
@pytest.mark.parametrize("U_red", [1.3, 4.0, 9.0, 25.0])
def test_frequency_response_is_eq_12_13(case, U_red):
    """The closed-loop frequency response of control.StateSpace, unpicked, gives the
    aerodynamic forces of Eq. 12-13 at that reduced frequency."""
    c = presets.CASES[case]
    s, U = c.section, 7.0
    sys = state_space(s, c.model, U=U, rho=RHO)
    omega = 2 * np.pi * U / (U_red * s.B)
    H = sys(1j * omega)  # (4 outputs, 2 inputs), evaluated by python-control
    # H[:2] = (Z - S X)^-1 S with Z = K - w^2 M + i w C, hence X = S^-1 Z - H^-1 ...
    S = np.diag([-1.0, 1.0])
    Z = s.stiffness_matrix - omega**2 * s.mass_matrix + 1j * omega * s.damping_matrix
    X_ss = np.linalg.solve(S, Z) - np.linalg.inv(H[:2])
    fd = c.model.derivatives([U_red * 0.999, U_red, U_red * 1.001])
    X_eq = _scanlan_forces(fd, s, U, RHO, omega)
    assert np.allclose(X_ss, X_eq, rtol=1e-7, atol=1e-9 * np.abs(X_eq).max())
    # ... and the force outputs are X times the motion.
    assert np.allclose(H[2:], X_eq @ H[:2], rtol=1e-7, atol=1e-9 * np.abs(H[2:]).max())


def test_derivatives_are_eq_12_13_as_printed():
    """IndicialModel.derivatives against Eq. 12-13 typed from the paper, with the
    A2* typo corrected (a_iMa b_iMa, model.md) and the paper's H_i* negated
    (lift up -> Scanlan's lift down)."""
    m = presets.BLUFF_MODEL_2
    U = np.linspace(0.5, 20, 30)
    fd = m.derivatives(U)

    def sums(phi):
        a, b = phi.a[:, None], phi.b[:, None]
        den = b**2 * U**2 + np.pi**2
        return (a * np.pi**2 / den).sum(0), (a * b / den).sum(0)

    pLy, qLy = sums(m.lift_heave)
    pLa, qLa = sums(m.lift_torsion)
    pMy, qMy = sums(m.moment_heave)
    pMa, qMa = sums(m.moment_torsion)
    CL, CM = m.CL_slope, m.CM_slope
    assert np.allclose(-fd.H1, CL * (1 - pLy) * U / (2 * np.pi))
    assert np.allclose(-fd.H4, CL * qLy * U**2 / 2)
    assert np.allclose(-fd.H2, -CL * qLa * U**3 / (4 * np.pi))
    assert np.allclose(-fd.H3, CL * (1 - pLa) * U**2 / (4 * np.pi**2))
    assert np.allclose(fd.A1, CM * (1 - pMy) * U / (2 * np.pi))
    assert np.allclose(fd.A4, CM * qMy * U**2 / 2)
    assert np.allclose(fd.A2, -CM * qMa * U**3 / (4 * np.pi))
    assert np.allclose(fd.A3, CM * (1 - pMa) * U**2 / (4 * np.pi**2))


sections = st.builds(
    Section,
    m=st.floats(0.5, 50),
    I=st.floats(0.005, 5),
    f_heave=st.floats(0.1, 10),
    f_torsion=st.floats(0.1, 10),
    zeta_heave=st.floats(0, 0.05),
    zeta_torsion=st.floats(0, 0.05),
    B=st.floats(0.1, 40),
)


@settings(max_examples=40, deadline=None)
@given(section=sections, case=st.sampled_from(sorted(presets.CASES)))
def test_small_wind_speed_gives_structural_eigenvalues(section, case):
    """As U -> 0 the section's eigenvalues tend to the still-air ones and the
    aerodynamic ones to 0 (they decay at -U b_i / b)."""
    model = presets.CASES[case].model
    asm = assemble(section, model, RHO)
    lam = np.linalg.eigvals(asm.A(1e-7 * section.f_torsion * section.B))
    M, C, K = section.mass_matrix, section.damping_matrix, section.stiffness_matrix
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ref = np.linalg.eigvals(A)
    scale = np.abs(ref).max()
    structural = lam[np.abs(lam) > 1e-3 * np.abs(ref).min()]
    assert structural.size == 4
    for r in ref:
        assert np.min(np.abs(structural - r)) < 1e-4 * scale
    assert np.sum(np.abs(lam) <= 1e-3 * np.abs(ref).min()) == asm.n_states - 4


def test_zero_slopes_leave_the_structure_alone():
    s = presets.STREAMLINED_SECTION
    m = IndicialModel(0.0, 0.0, [(0.5, 1.0)], [(0.5, 1.0)], [(0.5, 1.0)], [(0.5, 1.0)])
    sys = state_space(s, m, U=20.0, rho=RHO)
    lam = np.linalg.eigvals(sys.A)
    f = np.sort(np.abs(lam[lam.imag > 1].imag)) / (2 * np.pi)
    # damped frequencies f sqrt(1 - zeta^2)
    assert f == pytest.approx([5.87 * np.sqrt(1 - 0.0018**2), 8.30 * np.sqrt(1 - 0.0028**2)])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"U": 0.0}, "U must be > 0"),
        ({"U": -3.0}, "U must be > 0"),
        ({"U": np.nan}, "U must be finite"),
        ({"rho": 0.0}, "rho must be > 0"),
        ({"rho": np.inf}, "rho must be finite"),
    ],
)
def test_bad_input(kwargs, match):
    args = {"U": 10.0, "rho": RHO} | kwargs
    with pytest.raises(ValueError, match=match):
        state_space(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, **args)


def test_not_a_model():
    with pytest.raises(ValueError, match="model must be"):
        state_space(presets.STREAMLINED_SECTION, "Tables 2-3", U=10.0, rho=RHO)
    with pytest.raises(ValueError, match="structure must be a Section"):
        state_space({"m": 1}, presets.STREAMLINED_MODEL, U=10.0, rho=RHO)


def test_python_control_simulates_it():
    """The returned system works with python-control's own solvers (at a wind speed
    with decimals: python-control allows no "." in a system name)."""
    import control

    sys = state_space(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, U=11.69, rho=RHO)
    t = np.linspace(0.0, 0.5, 501)
    x0 = np.zeros(sys.nstates)
    x0[1] = 0.01
    r = control.initial_response(sys, t, X0=x0)
    from scipy.linalg import expm

    expected = sys.C @ expm(sys.A * t[-1]) @ x0
    assert np.allclose(r.outputs[:, -1], expected, rtol=1e-6, atol=1e-12)


def test_no_nan_without_an_error():
    """issue 13 item 5: these returned NaN (or an OverflowError traceback) without a word."""
    import warnings

    from indicial import Section, simulate, theodorsen

    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the implausible wind speeds warn first
        with pytest.raises(ValueError, match="U = 1e\\+200 m/s makes the state matrix overflow"):
            state_space(s, m, U=1e200, rho=RHO)
        with pytest.raises(ValueError, match="exp\\(A dt\\) overflows at U = 1e\\+06"):
            simulate(s, m, 1e6, RHO, 0.01, 1e-3, x0=(0.0, 0.01, 0.0, 0.0))
        with pytest.raises(ValueError, match="f_torsion = 1e\\+200 Hz makes the stiffness overflow"):
            Section(3.81, 0.037, 5.87, 1e200, 0.0018, 0.0028, 0.375)
    # Theodorsen's C(k) -> 1/2 - i/(8k) for large k (Hankel asymptotics)
    c = theodorsen(1e20)
    assert c == pytest.approx(0.5 - 1j / 8e20, rel=1e-15)
    assert theodorsen(1e8) == pytest.approx(0.5 - 1j / 8e8, rel=1e-12)
