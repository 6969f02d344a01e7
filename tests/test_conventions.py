"""Sign conventions, reduced-velocity definitions and polynomial smoothing.

References: Scanlan & Tomko's convention and the paper's airfoil convention as fixed in
shared/design/model.md; the NTNU convention as stated in
shared/data/langenuen-ntnu/README.md and checked here against its data.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from indicial import FlutterDerivatives, flat_plate_derivatives, presets
from indicial.aero.conventions import (
    CONVENTIONS,
    from_scanlan,
    quasi_steady_slopes,
    smooth_polynomial,
    to_scanlan,
)

from .conftest import ntnu_series

NAMES = ("H1", "H2", "H3", "H4", "A1", "A2", "A3", "A4")


def ntnu_keys(shared_data):
    path = shared_data / "langenuen-ntnu" / "flutter-derivatives.csv"
    with open(path, newline="", encoding="utf-8") as fh:
        return sorted({(r["campaign"], int(r["girder_height_mm"])) for r in csv.DictReader(fh)})


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_round_trip_every_convention(convention):
    fd = flat_plate_derivatives(np.linspace(1.0, 20.0, 12))
    U_red, values = from_scanlan(fd, convention)
    back = to_scanlan(U_red, values, convention)
    np.testing.assert_allclose(back.U_red, fd.U_red, rtol=1e-14)
    np.testing.assert_allclose(back.as_array(), fd.as_array(), rtol=1e-14)


def test_airfoil_convention_is_the_papers_model():
    """model.md: the paper's H_i* (lift up) are minus Scanlan's; its A_i* the same.

    Eq. 12 of the paper gives (2 pi / U_red) H1* = CL' [1 - a pi^2/(b^2 U_red^2 + pi^2)]
    in its own (airfoil) convention, positive for the streamlined model.
    """
    m = presets.STREAMLINED_MODEL
    U = np.linspace(2.0, 16.0, 8)
    _, airfoil = from_scanlan(m.derivatives(U), "airfoil")
    a, b = m.lift_heave.terms[0]
    eq12 = U / (2 * np.pi) * m.CL_slope * (1 - a * np.pi**2 / (b**2 * U**2 + np.pi**2))
    np.testing.assert_allclose(airfoil[0], eq12, rtol=1e-12)
    np.testing.assert_allclose(airfoil[4:], m.derivatives(U).as_array()[4:], rtol=1e-14)


def test_reduced_velocity_definitions():
    """U/(omega B) = U/(fB) / (2 pi); U/(omega b) = U/(fB) / pi; U/(fb) = 2 U/(fB)."""
    fd = flat_plate_derivatives([3.0, 6.0])
    for rv, factor in (("U/(omega B)", 2 * np.pi), ("U/(omega b)", np.pi), ("U/(fb)", 0.5)):
        U_red, _ = from_scanlan(fd, "scanlan", rv)
        np.testing.assert_allclose(U_red * factor, fd.U_red, rtol=1e-15)


def test_ntnu_signs():
    """README: H2, H3, A1, A4 change sign; H1, H4, A2, A3 do not."""
    ones = np.ones((8, 2))
    fd = to_scanlan([1.0, 2.0], ones, "ntnu")
    np.testing.assert_array_equal(fd.as_array()[:, 0], [1, -1, -1, 1, -1, 1, 1, -1])
    np.testing.assert_allclose(fd.U_red, [2 * np.pi, 4 * np.pi])


def test_quasi_steady_slopes_of_the_papers_model():
    """As U_red -> infinity Eq. 12-13 tend to the slopes: -K H1 = -K^2 H3 = CL'."""
    qs = quasi_steady_slopes(presets.BLUFF_MODEL_1.derivatives([1e5, 1e6]))
    assert qs.consistent
    for value, slope in ((qs.CL_from_H1, 7.84), (qs.CL_from_H3, 7.84),
                         (qs.CM_from_A1, -1.26), (qs.CM_from_A3, -1.26)):
        assert value == pytest.approx(slope, rel=1e-4)


def test_ntnu_signs_against_the_langenuen_data(shared_data):
    """Quasi-steady check of the README's signs on every series of the data set.

    Read as Scanlan's, -K H1 and -K^2 H3 (and K A1, K^2 A3) disagree in sign in all 32
    series; converted, both pairs agree in at least 30 (measured: 30; the two others
    have lift estimates near zero at their highest reduced velocity).
    """
    raw_ok = converted_ok = n = 0
    for campaign, height in ntnu_keys(shared_data):
        for series in (1, 2):
            V, values, spread = ntnu_series(shared_data, campaign, height, series)
            assert spread < 0.02
            raw = to_scanlan(V, values, "scanlan", "U/(omega B)")
            raw_ok += quasi_steady_slopes(raw).consistent
            converted_ok += quasi_steady_slopes(to_scanlan(V, values, "ntnu")).consistent
            n += 1
    assert n == 32
    assert raw_ok == 0
    assert converted_ok >= 30


def test_ntnu_series_chosen_resembles_a_flat_plate(shared_data):
    """LN21, 5500 mm, series 1 after conversion: a box girder near a flat plate.

    Below U/(fB) = 12, H1, H2, H3, A1, A2, A3 have Theodorsen's signs, and the
    quasi-steady lift slope lies between 2.5 and 4 per radian (a box girder; the flat
    plate has 2 pi).
    """
    V, values, _ = ntnu_series(shared_data)
    fd = to_scanlan(V, values, "ntnu")
    plate = flat_plate_derivatives(fd.U_red)
    low = fd.U_red < 12
    for name in ("H1", "H2", "H3", "A1", "A2", "A3"):
        assert (np.sign(getattr(fd, name)[low]) == np.sign(getattr(plate, name)[low])).all(), name
    qs = quasi_steady_slopes(fd)
    assert 2.5 < qs.CL_from_H1 < 4 and 2.5 < qs.CL_from_H3 < 4


def test_smoothing_orders_of_the_paper():
    """Third order everywhere, second for A2*: a cubic survives, A2's cubic term does not."""
    x = np.linspace(1.0, 10.0, 12)
    cubic = 0.1 * x**3 - x + 2
    fd = FlutterDerivatives.from_array(x, np.vstack([cubic] * 8))
    sm = smooth_polynomial(fd)
    np.testing.assert_allclose(sm.H1, cubic, rtol=1e-10)
    assert np.abs(sm.A2 - cubic).max() > 0.1
    quad = np.polynomial.Polynomial.fit(x, cubic, 2)(x)
    np.testing.assert_allclose(sm.A2, quad, rtol=1e-10)


def test_smoothing_reduces_seeded_noise():
    """Noise of 3 % of each derivative's RMS on a smooth model: the cubic is closer."""
    m = presets.STREAMLINED_MODEL
    U = np.linspace(4.0, 12.0, 15)
    true = m.derivatives(U).as_array()
    scale = np.sqrt(np.mean(true**2, axis=1))[:, None]
    rng = np.random.default_rng(0)
    noisy = FlutterDerivatives.from_array(U, true + 0.03 * scale * rng.standard_normal(true.shape))
    sm = smooth_polynomial(noisy, orders=3)
    before = np.sqrt(np.mean((noisy.as_array() - true) ** 2))
    after = np.sqrt(np.mean((sm.as_array() - true) ** 2))
    assert after < 0.8 * before


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: to_scanlan([1, 2], np.ones((8, 2)), "stroemmen"), "convention must be one of"),
        (lambda: to_scanlan([1, 2], np.ones((8, 2)), "ntnu", "U/f"), "reduced_velocity must"),
        (lambda: to_scanlan([1, 2, 3], np.ones((8, 2)), "scanlan"), r"shape \(8, 3\)"),
        (lambda: to_scanlan([1, 2], {"H1": [1, 2]}, "scanlan"), "missing H2"),
        (lambda: to_scanlan([1, np.nan], np.ones((8, 2)), "scanlan"), "finite"),
        (lambda: to_scanlan([1, 2], np.full((8, 2), np.nan), "scanlan"), "finite"),
        # the caller's value, not the converted -6.28 = -1 * 2 pi
        (lambda: to_scanlan([-1, 2], np.ones((8, 2)), "ntnu"), r"U_red\[0\] = -1\b"),
        (lambda: to_scanlan([3, 2], np.ones((8, 2)), "ntnu"), r"U_red\[0\] = 3.0 is followed by 2.0"),
        (lambda: smooth_polynomial(flat_plate_derivatives([1.0, 2.0, 3.0])), "orders"),
        (lambda: smooth_polynomial(flat_plate_derivatives(np.arange(1.0, 9.0)), U_red=[0.5, 2]),
         "inside the data's range"),
    ],
)
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
