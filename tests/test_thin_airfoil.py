"""Thin-airfoil theory in the time domain: the exact Theodorsen limit of the engine.

Wagner's function on the three-quarter-chord downwash plus the non-circulatory terms
*is* Theodorsen's theory. With R.T. Jones' two-exponential Wagner function the
state-space model (eigenvalues of A(U)) and a p-k analysis with Jones' rational C(k)
solve the same neutral-stability problem, so their onsets must agree to the solvers'
tolerances; with the exact C(k) the p-k onset differs only by Jones' approximation.
"""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from indicial import (
    Section,
    eigen_flutter,
    flat_plate_derivatives,
    flutter_onset,
    kuessner,
    presets,
    state_space,
    theodorsen,
    theodorsen_derivatives,
    thin_airfoil,
    wagner,
)

from .conftest import RHO

#: An asymmetric deck: the streamlined section of Table 1 with its elastic axis
#: 0.3 b ahead of mid-chord and the centre of mass 0.15 b aft of it.
ASYMMETRIC_SECTION = dataclasses.replace(presets.STREAMLINED_SECTION, a=-0.3, x_alpha=0.15)

SECTIONS = {
    "streamlined": presets.STREAMLINED_SECTION,
    "bluff": presets.BLUFF_SECTION,
    "asymmetric": ASYMMETRIC_SECTION,
}


def hodges_pierce_section(b=0.5, rho=RHO, f_torsion=2.0):
    """Hodges & Pierce's typical section (Ch. 5): a = -1/5, x_alpha = 1/10, mu = 20,
    r^2 = 6/25, omega_h/omega_alpha = 2/5, no damping, with mu = m/(pi rho b^2) and
    r^2 = I/(m b^2), I about the elastic axis. b, rho and f_torsion are arbitrary."""
    m = 20 * np.pi * rho * b**2
    return Section(
        m=m, I=6 / 25 * m * b**2, f_heave=0.4 * f_torsion, f_torsion=f_torsion,
        zeta_heave=0.0, zeta_torsion=0.0, B=2 * b, a=-0.2, x_alpha=0.1,
    )


# ----------------------------------------------------------------- classic functions


def test_jones_C_is_the_transfer_function_of_jones_wagner():
    # C(k) = 1 - 0.165 ik/(0.0455 + ik) - 0.335 ik/(0.3 + ik) (R.T. Jones, NACA Rep. 681)
    k = np.linspace(0.0, 5.0, 101)
    ik = 1j * k
    expected = 1 - 0.165 * ik / (0.0455 + ik) - 0.335 * ik / (0.3 + ik)
    assert np.allclose(theodorsen(k, approximation="jones"), expected, rtol=0, atol=1e-15)
    assert np.allclose(wagner().transfer(k), expected, rtol=0, atol=1e-15)
    # Jones' fit is within 0.02 of the exact C(k) in modulus (Bisplinghoff et al. 1955)
    assert np.abs(theodorsen(k, "jones") - theodorsen(k)).max() < 0.02
    assert isinstance(theodorsen(0.3, "jones"), complex)


def test_kuessner_sears_sparks():
    # Psi(s) = 1 - 0.5 exp(-0.13 s) - 0.5 exp(-s): zero lift on entry, 1 far downstream
    psi = kuessner()
    s = np.array([0.0, 1.0, 5.0, 50.0])
    assert np.allclose(psi(s), 1 - 0.5 * np.exp(-0.13 * s) - 0.5 * np.exp(-s), atol=1e-15)
    assert psi.initial == 0.0 and psi.a0 == 1.0


def test_bad_approximation():
    with pytest.raises(ValueError, match="approximation must be one of 'exact', 'jones'"):
        theodorsen(0.2, approximation="pade")
    with pytest.raises(ValueError, match="approximation must be one of"):
        theodorsen_derivatives(approximation="sears")


# -------------------------------------------------------- derivatives, exactly equal


def _model_md_flat_plate(U_red, C):
    """shared/design/model.md's mid-chord flat plate (Simiu & Scanlan), typed in again."""
    K = 2 * np.pi / U_red
    F, G = C.real, C.imag
    pi = np.pi
    return np.array([
        -2 * pi * F / K,
        -pi / (2 * K) * (1 + F + 4 * G / K),
        -2 * pi / K**2 * (F - K * G / 4),
        pi / 2 * (1 + 4 * G / K),
        pi * F / (2 * K),
        -pi / (8 * K) * (1 - F - 4 * G / K),
        pi / (2 * K**2) * (K**2 / 32 + F - K * G / 4),
        -pi * G / (2 * K),
    ])


@pytest.mark.parametrize("approximation", ["exact", "jones"])
def test_mid_chord_flat_plate_is_model_md(approximation):
    U_red = np.linspace(0.3, 60.0, 400)
    C = theodorsen(np.pi / U_red, approximation=approximation)
    got = flat_plate_derivatives(U_red, approximation=approximation).as_array()
    expected = _model_md_flat_plate(U_red, C)
    assert np.allclose(got, expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())


@settings(max_examples=25, deadline=None)
@given(a=st.floats(-1.0, 1.0))
def test_thin_airfoil_derivatives_are_jones_flat_plate(a):
    """Two derivations of the same theory: the load model's harmonic response (its
    LoadTerms, direct and rate matrices) and the closed forms for an elastic axis at a.
    Only Jones' C(k) is a finite sum of exponentials, so only it can be compared so."""
    U_red = np.geomspace(0.2, 80.0, 60)
    model = thin_airfoil(a=a)
    got = model.derivatives(U_red).as_array()
    expected = flat_plate_derivatives(U_red, a=a, approximation="jones").as_array()
    assert np.allclose(got, expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())
    # ... and the exact-evaluation path of a load model is the same numbers.
    assert np.array_equal(model.derivative_values(U_red), got)


def test_moment_transfer_to_another_axis():
    """Statics: about an axis d = (a2 - a1) b further aft, M2 = M1 + d F_L (a lift up
    ahead of the axis is nose-up). Normalised, M2/(q B^2) = M1/(q B^2) + (a2 - a1)/2
    F_L/(q B), i.e. A_i*(a2) = A_i*(a1) - (a2 - a1)/2 H_i* with Scanlan's lift down.
    Torsion about another axis is another motion (it adds heave), so only the heave
    derivatives transfer this simply; lift from heave does not depend on the axis."""
    U_red = np.linspace(0.5, 30.0, 50)
    a1, a2 = -0.4, 0.25
    d1 = theodorsen_derivatives(a1).values(U_red)
    d2 = theodorsen_derivatives(a2).values(U_red)
    half = (a2 - a1) / 2
    # heave: A1, A4 (moment) against H1, H4 (lift down = -lift up)
    assert np.allclose(d2[4], d1[4] - half * d1[0], rtol=1e-12)
    assert np.allclose(d2[7], d1[7] - half * d1[3], rtol=1e-12)
    assert np.allclose(d2[[0, 3]], d1[[0, 3]], rtol=1e-13)  # lift from heave: no axis


# ------------------------------------------------------------------ flutter, exact


@pytest.mark.parametrize("key", sorted(SECTIONS))
def test_state_space_onset_equals_pk_with_jones_C(key):
    section = SECTIONS[key]
    model = thin_airfoil(a=section.a)
    ss = flutter_onset(section, model, RHO)
    pk_jones = eigen_flutter(section, theodorsen_derivatives(section.a, "jones"), RHO)
    pk_exact = eigen_flutter(section, theodorsen_derivatives(section.a), RHO)
    assert ss.found and pk_jones.found and pk_exact.found
    assert ss.kind == "flutter"
    # the issue: 1e-6 relative (measured: below 4e-9 on all three)
    assert ss.U == pytest.approx(pk_jones.U, rel=1e-6)
    assert ss.f == pytest.approx(pk_jones.f, rel=1e-6)
    assert ss.branch == pk_jones.branch
    # ... and within 1.5 % of Theodorsen with the exact C(k) (measured: 0.4-1.0 %)
    assert ss.U == pytest.approx(pk_exact.U, rel=0.015)
    assert ss.f == pytest.approx(pk_exact.f, rel=0.015)


def test_pk_accepts_the_load_model_itself():
    """p-k on the thin-airfoil load model (its exact derivative_values) is p-k with
    Jones' closed forms; a table of the same derivatives agrees to interpolation error."""
    section = ASYMMETRIC_SECTION
    model = thin_airfoil(a=section.a)
    direct = eigen_flutter(section, model, RHO)
    closed = eigen_flutter(section, theodorsen_derivatives(section.a, "jones"), RHO)
    assert direct.U == pytest.approx(closed.U, rel=1e-9)
    table = eigen_flutter(section, model.derivatives(np.linspace(0.5, 60, 400)), RHO)
    assert table.U == pytest.approx(closed.U, rel=1e-4)


def test_hodges_pierce_typical_section():
    """D.H. Hodges, G.A. Pierce, *Introduction to Structural Dynamics and Aeroelasticity*,
    2nd ed., Cambridge Univ. Press (2011), Ch. 5, p-k example: a = -1/5, x_alpha = 1/10,
    mu = 20, r^2 = 6/25, omega_h/omega_alpha = 2/5, no damping. The book's figures show
    the damping crossing zero near U_F/(b omega_alpha) = 2.17-2.2 with omega/omega_alpha
    near 0.64; the four-digit values below are the independent recomputation quoted in
    issue 6 (2.1839, 0.6490 exact C(k); 2.1704, 0.6443 Jones' C(k)); the tolerance is
    the last printed digit."""
    section = hodges_pierce_section()
    w_a, b = section.omega_torsion, section.b

    def reduced(r):
        return r.U / (b * w_a), 2 * np.pi * r.f / w_a

    exact = reduced(eigen_flutter(section, theodorsen_derivatives(section.a), RHO))
    jones = reduced(eigen_flutter(section, theodorsen_derivatives(section.a, "jones"), RHO))
    ss = reduced(flutter_onset(section, thin_airfoil(a=section.a), RHO))
    assert exact == pytest.approx((2.1839, 0.6490), abs=6e-5)
    assert jones == pytest.approx((2.1704, 0.6443), abs=6e-5)
    assert ss == pytest.approx(jones, rel=1e-6)


def test_hodges_pierce_is_dimensionless():
    """Only mu, r^2, the frequency ratio, a and x_alpha matter: another b, rho and
    frequency give the same reduced flutter speed."""
    one = hodges_pierce_section()
    two = hodges_pierce_section(b=3.0, rho=0.6, f_torsion=0.3)
    r1 = flutter_onset(one, thin_airfoil(a=one.a), RHO)
    r2 = flutter_onset(two, thin_airfoil(a=two.a), 0.6)
    assert r1.U / (one.b * one.omega_torsion) == pytest.approx(
        r2.U / (two.b * two.omega_torsion), rel=1e-6
    )
    assert r1.f / one.f_torsion == pytest.approx(r2.f / two.f_torsion, rel=1e-6)


# ------------------------------------------------- the state-space model, frequency domain


def _theodorsen_forces(section, U, rho, omega, C):
    """Theodorsen's lift (up) and moment (nose-up, about the elastic axis) per unit
    heave y (down) and torsion alpha, harmonic at omega (Hodges & Pierce Eq. 5.305-5.306,
    Bisplinghoff et al. Eq. 5-308), typed in dimensional form:
    L = pi rho b^2 (h'' + U a' - b a alpha'') + 2 pi rho U b C (h' + U alpha + b (1/2 - a) alpha'),
    M = pi rho b^2 (b a h'' - U b (1/2 - a) alpha' - b^2 (1/8 + a^2) alpha'')
        + 2 pi rho U b^2 (a + 1/2) C (h' + U alpha + b (1/2 - a) alpha')."""
    b, a = section.b, section.a
    iw = 1j * omega
    pi = np.pi
    Q = np.array([iw, U + b * (0.5 - a) * iw])  # h' + U alpha + b (1/2 - a) alpha'
    L = pi * rho * b**2 * np.array([iw**2, U * iw - b * a * iw**2]) + 2 * pi * rho * U * b * C * Q
    M = pi * rho * b**2 * np.array(
        [b * a * iw**2, -U * b * (0.5 - a) * iw - b**2 * (0.125 + a * a) * iw**2]
    ) + 2 * pi * rho * U * b**2 * (a + 0.5) * C * Q
    return np.vstack([L, M])


@pytest.mark.parametrize("U_red", [0.8, 3.0, 12.0, 40.0])
def test_state_space_frequency_response_is_theodorsen(U_red):
    """control.StateSpace's response at i omega (its A, B, C and D, with the added mass
    moved to the left-hand side and fed through to the force outputs) gives Theodorsen's
    forces with Jones' C(k), on the asymmetric section."""
    s, U = ASYMMETRIC_SECTION, 9.0
    sys = state_space(s, thin_airfoil(a=s.a), U=U, rho=RHO)
    omega = 2 * np.pi * U / (U_red * s.B)
    H = sys(1j * omega)
    S = np.diag([-1.0, 1.0])
    Z = s.stiffness_matrix - omega**2 * s.mass_matrix + 1j * omega * s.damping_matrix
    X_ss = np.linalg.solve(S, Z) - np.linalg.inv(H[:2])
    C = theodorsen(omega * s.b / U, approximation="jones")
    X_th = _theodorsen_forces(s, U, RHO, omega, C)
    assert np.allclose(X_ss, X_th, rtol=1e-8, atol=1e-10 * np.abs(X_th).max())
    assert np.allclose(H[2:], X_th @ H[:2], rtol=1e-8, atol=1e-10 * np.abs(H[2:]).max())


def test_without_added_mass_the_model_is_not_theodorsen():
    s = ASYMMETRIC_SECTION
    full = thin_airfoil(a=s.a)
    bare = thin_airfoil(a=s.a, added_mass=False)
    assert not bare.rate.any() and not bare.direct.any()
    assert full.n_states == bare.n_states == 12
    U_red = np.linspace(1.0, 20.0, 5)
    diff = full.derivatives(U_red).as_array() - bare.derivatives(U_red).as_array()
    assert np.abs(diff).max() > 0.05


# ------------------------------------------------------------------ consistency, input


def test_model_and_section_must_share_the_elastic_axis():
    s = ASYMMETRIC_SECTION  # a = -0.3
    wrong = thin_airfoil(a=0.0)
    with pytest.raises(ValueError, match=r"elastic axis a = 0.0, but the section has a = -0.3"):
        flutter_onset(s, wrong, RHO)
    with pytest.raises(ValueError, match="section has a = -0.3"):
        state_space(s, wrong, U=5.0, rho=RHO)
    with pytest.raises(ValueError, match="section has a = -0.3"):
        eigen_flutter(s, wrong, RHO)
    with pytest.raises(ValueError, match="section has a = -0.3"):
        eigen_flutter(s, theodorsen_derivatives(0.0), RHO)


@pytest.mark.parametrize("a", [-1.01, 1.5, np.nan])
def test_bad_elastic_axis(a):
    with pytest.raises(ValueError, match="a must"):
        thin_airfoil(a=a)
    with pytest.raises(ValueError, match="a must"):
        theodorsen_derivatives(a)


def test_bad_function():
    with pytest.raises(ValueError, match="function must be an IndicialFunction"):
        thin_airfoil(function="wagner")
