"""Indicial functions and Theodorsen's circulation function."""

import numpy as np
import pytest
from scipy.special import kv

from indicial import IndicialFunction, theodorsen, wagner


# Bisplinghoff, Ashley & Halfman, *Aeroelasticity* (1955), table of C(k) = F + iG,
# four printed digits.
@pytest.mark.parametrize(
    "k, F, G",
    [
        (0.1, 0.8319, -0.1723),
        (0.2, 0.7276, -0.1886),
        (0.3, 0.6650, -0.1793),
        (0.5, 0.5979, -0.1507),
        (1.0, 0.5394, -0.1003),
        (10.0, 0.5006, -0.0124),
    ],
)
def test_theodorsen_table(k, F, G):
    c = theodorsen(k)
    assert c.real == pytest.approx(F, abs=6e-5)
    assert c.imag == pytest.approx(G, abs=6e-5)


def test_theodorsen_bessel_form():
    # A second closed form: C(k) = K1(ik) / (K0(ik) + K1(ik)) (modified Bessel functions).
    k = np.geomspace(1e-3, 50, 40)
    z = 1j * k
    assert np.allclose(theodorsen(k), kv(1, z) / (kv(0, z) + kv(1, z)), rtol=1e-12, atol=0)
    assert theodorsen(0.0) == 1.0


def test_theodorsen_bad_input():
    with pytest.raises(ValueError, match="k must be >= 0"):
        theodorsen(-0.1)
    with pytest.raises(ValueError, match="finite"):
        theodorsen([0.1, np.nan])


def test_theodorsen_at_tiny_k_is_one_not_nan():
    """scipy's Hankel functions overflow below k ~ 2e-305 (NaN); C(k) is 1 there.

    For small k, 1 - C(k) = O(k log k) (Bisplinghoff et al. 1955, Sec. 5-6), so at
    k = 1e-300 C(k) is 1 to double precision and the result must be continuous.
    """
    k = np.array([0.0, 1e-308, 1e-305, 1e-302, 1e-300, 1e-299, 1e-200])
    c = theodorsen(k)
    assert np.isfinite(c).all()
    np.testing.assert_allclose(c, 1.0, rtol=0, atol=1e-15)
    assert theodorsen(1e-308) == 1.0


def test_wagner_jones():
    phi = wagner()
    s = np.array([0.0, 1.0, 10.0])
    exact = 1 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
    assert np.allclose(phi(s), exact, rtol=0, atol=1e-15)
    assert phi.initial == pytest.approx(0.5)


def test_transfer_matches_duhamel_integral():
    # The steady-state response to u = exp(iks) of int_0^s Phi(s - sigma) u'(sigma) d sigma,
    # computed by quadrature of int_0^inf Phi(tau) ik exp(-ik tau) d tau.
    from scipy.integrate import quad

    phi = IndicialFunction([(0.7, 0.4), (-0.2, 2.0)], a0=1.3)
    k = 0.37
    # split Phi = a0 + (Phi - a0): the constant gives a0, the decaying part converges
    re = quad(lambda t: (phi(t) - phi.a0) * (1j * k * np.exp(-1j * k * t)).real, 0, 200, limit=400)[0]
    im = quad(lambda t: (phi(t) - phi.a0) * (1j * k * np.exp(-1j * k * t)).imag, 0, 200, limit=400)[0]
    assert phi.transfer(k) == pytest.approx(phi.a0 + re + 1j * im, rel=1e-8)


def test_derivative_is_slope():
    phi = IndicialFunction([(0.9711, 2.146)])
    s = np.linspace(0.01, 3, 7)  # central differences need s - h >= 0
    h = 1e-6
    assert np.allclose(phi.derivative(s), (phi(s + h) - phi(s - h)) / (2 * h), atol=1e-7)


@pytest.mark.parametrize(
    "terms, match",
    [
        ([(1.0, 0.0)], "b_1 must be > 0"),
        ([(1.0, -2.0)], "b_1 must be > 0"),
        ([(np.nan, 1.0)], "finite"),
        ([(1.0, np.inf)], "finite"),
        ([(1.0,)], "must be a pair"),
    ],
)
def test_bad_terms(terms, match):
    with pytest.raises(ValueError, match=match):
        IndicialFunction(terms)


@pytest.mark.parametrize("b", [1e300, 3e11, 5e-11, 1e-300])
def test_decay_rates_outside_the_range_the_state_space_resolves_are_refused(b):
    """b = 1e300 gave a state-space divergence at 0.1 m/s and b = 1e-300 one at 1e-7
    m/s where p-k found flutter, and 3e11 missed the flutter at 15.6 m/s: round-off
    decides the lag root. Refused, naming the term and the valid range."""
    with pytest.raises(ValueError, match=r"terms\[1\] b_2 must lie in \[1e-10, 1e\+11\], got .*round-off"):
        IndicialFunction([(0.3, 0.5), (0.2, b)])


def test_at_the_decay_rate_bounds_state_space_and_p_k_agree():
    """The bounds are inside the range the state space resolves: the streamlined model
    with its lift-heave rate at 1e11 or 1e-10 has the same onset by the state space as by p-k
    with the model's own derivatives."""
    from indicial import IndicialModel, eigen_flutter, flutter_onset, presets

    s, m = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
    for b in (1e11, 1e-10):
        fn = IndicialFunction([(m.lift_heave.terms[0][0], b)])
        model = IndicialModel(m.CL_slope, m.CM_slope, fn, m.lift_torsion, m.moment_heave,
                              m.moment_torsion)
        ss = flutter_onset(s, model, 1.25, U_max=40.0, n_grid=60)
        pk = eigen_flutter(s, model.derivatives(np.linspace(0.2, 40.0, 400)), 1.25,
                           U_max=40.0, n_grid=60)
        assert ss.found and pk.found and ss.kind == pk.kind == "flutter"
        assert pk.U == pytest.approx(ss.U, rel=1e-6)
        assert pk.f == pytest.approx(ss.f, rel=1e-6)
