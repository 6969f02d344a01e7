"""Validation shared by the public API (indicial._support.checks): nothing is silently altered.

No external reference: these tests state the project's
rule "bad input raises ValueError naming the parameter, the value and what is valid".
"""

from __future__ import annotations

import numpy as np
import pytest

from indicial import FlutterDerivatives, presets, simulate
from indicial._support import checks as _checks


@pytest.mark.parametrize(
    "values, match",
    [
        (np.array([0, 0.01 + 0.5j, 0, 0]), r"x0 must be real.*\(0.01\+0.5j\) at index \(1,\)"),
        ([1.0, 2 + 1j], r"x0 must be real.*\(2\+1j\) at index \(1,\)"),
        (np.array([1.0, 2.0], dtype=complex), r"x0 must be real.*imaginary parts 0"),
    ],
)
def test_finite_array_refuses_complex(values, match):
    """np.asarray(x, dtype=float) would drop the imaginary part with only a warning."""
    with pytest.raises(ValueError, match=match):
        _checks.finite_array("x0", values)


def test_real_inputs_still_pass():
    np.testing.assert_array_equal(_checks.finite_array("x", [1, 2.5]), [1.0, 2.5])
    assert _checks.finite_array("x", np.float32(3)).dtype == float
    assert _checks.finite("a", np.float64(0.5)) == 0.5
    assert _checks.integer("n", np.int64(3)) == 3


@pytest.mark.parametrize("check", [_checks.finite, _checks.positive, _checks.integer])
def test_scalar_checks_refuse_complex(check):
    with pytest.raises(ValueError, match=r"^a must be"):
        check("a", np.complex128(1 + 1j))
    with pytest.raises(ValueError, match=r"^a must be"):
        check("a", np.complex128(1 + 0j))


def test_simulate_refuses_a_complex_initial_state():
    """Reviewer's reproducer: x0 with an imaginary torsion ran with it dropped."""
    with pytest.raises(ValueError, match=r"x0 must be real"):
        simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, 10.0, presets.RHO,
                 0.01, 1e-3, x0=np.array([0, 0.01 + 0.5j, 0, 0]))


def test_flutter_derivatives_from_array_refuses_complex():
    """from_array((1+1j) * ones) stored 1.0 before."""
    with pytest.raises(ValueError, match=r"values must be real"):
        FlutterDerivatives.from_array([1.0, 2.0], (1 + 1j) * np.ones((8, 2)))
    with pytest.raises(ValueError, match=r"H1 must be real"):
        FlutterDerivatives([1.0, 2.0], *((1 + 1j) * np.ones((8, 2))))


@pytest.mark.parametrize(
    "call, match",
    [
        # an indicial function is defined from the step on (s >= 0)
        (lambda: presets.STREAMLINED_MODEL.lift_heave(-10.0), r"s must be >= 0, got -10.0"),
        (lambda: FUNCTION([0.0, np.nan]), r"s must be finite everywhere, got nan at index \(1,\)"),
        (lambda: FUNCTION.derivative(-1.0), r"s must be >= 0"),
        (lambda: FUNCTION.transfer([0.5, -0.1]), r"k must be >= 0, got -0.1 at index \(1,\)"),
        (lambda: FUNCTION.transfer(np.inf), r"k must be finite"),
        (lambda: LOAD.derivative_values(0.0), r"U_red must be > 0, got 0.0"),
        (lambda: LOAD.derivative_values([2.0, np.nan]), r"U_red must be finite"),
        (lambda: LOAD.derivative_values(-3.0), r"U_red must be > 0, got -3.0"),
        (lambda: presets.STREAMLINED_SECTION.reduced_velocity(-3, 0), r"U must be >= 0, got -3"),
        (lambda: presets.STREAMLINED_SECTION.reduced_velocity(3, 0), r"f must be > 0, got 0"),
        (lambda: TABLE.values(np.nan, extrapolate=True), r"U_red must be finite"),
        (lambda: TABLE.values(np.nan), r"U_red must be finite"),  # not "outside the range"
        (lambda: TABLE.values(-1.0, extrapolate=True), r"U_red must be > 0, got -1.0"),
    ],
)
def test_public_numeric_methods_validate(call, match):
    """Reviewer's reproducers: these returned NaN, numbers or ZeroDivisionError."""
    with pytest.raises(ValueError, match=match):
        call()


FUNCTION = presets.STREAMLINED_MODEL.lift_heave
LOAD = presets.STREAMLINED_MODEL.as_load_model()
TABLE = presets.STREAMLINED_MODEL.derivatives(np.linspace(1.0, 20.0, 8))


def test_valid_calls_unchanged():
    assert FUNCTION(0.0) == pytest.approx(FUNCTION.initial)
    assert FUNCTION.transfer(0.0) == pytest.approx(FUNCTION.a0)
    assert presets.STREAMLINED_SECTION.reduced_velocity(0.0) == 0.0
    np.testing.assert_allclose(TABLE.values(TABLE.U_red), TABLE.as_array(), rtol=1e-12)
    np.testing.assert_allclose(LOAD.derivative_values(TABLE.U_red), TABLE.as_array(), rtol=1e-14)


# ----------------------------------------------------------------- strict types (issue 13, item 6)


@pytest.mark.parametrize("value, what", [(True, "a boolean"), (np.bool_(False), "a boolean"),
                                         ("10", "a string"), (b"10", "a string")])
@pytest.mark.parametrize("check", [_checks.finite, _checks.positive, _checks.non_negative])
def test_scalar_checks_refuse_booleans_and_strings(check, value, what):
    """Issue 13: Section(m=True) and U="10" were taken as 1.0 and 10.0."""
    with pytest.raises(ValueError, match=rf"^m must be a real number, got {what}"):
        check("m", value)


@pytest.mark.parametrize("value", [True, "3", np.bool_(True)])
def test_integer_refuses_booleans_and_strings(value):
    with pytest.raises(ValueError, match=r"^n must be an integer"):
        _checks.integer("n", value)


@pytest.mark.parametrize("values", [[True, False], ["1", "2"], np.array(["0.1"])])
def test_array_checks_refuse_booleans_and_strings(values):
    with pytest.raises(ValueError, match=r"^x0 must be an array of real numbers, got"):
        _checks.finite_array("x0", values)


@pytest.mark.parametrize("value", ["no", "yes", 0, 1, None, "False"])
def test_flag_wants_true_or_false(value):
    """Issue 13: extrapolate="no" was true."""
    with pytest.raises(ValueError, match=r"^extrapolate must be True or False, got"):
        _checks.flag("extrapolate", value)
    assert _checks.flag("extrapolate", np.bool_(True)) is True


def test_choice_refuses_a_non_string():
    with pytest.raises(ValueError, match=r"method must be one of"):
        _checks.choice("method", ["recursive"], ("recursive", "history"))


def test_simulate_refuses_a_string_wind_speed():
    with pytest.raises(ValueError, match=r"U must be a real number, got a string '10'"):
        simulate(presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, "10", presets.RHO,
                 0.01, 1e-3)


# ----------------------------------------------------------------- plausibility warnings


def test_plausible_warns_outside_and_is_silent_inside():
    import warnings

    from indicial import PlausibilityWarning

    with pytest.warns(PlausibilityWarning, match=r"rho = 1250 kg/m\^3 is outside .* 0.5-2"):
        assert _checks.air_density("rho", 1250.0) == 1250.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _checks.air_density("rho", 1.22) == 1.22
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)  # silenceable
        _checks.air_density("rho", 12.0)


@pytest.mark.parametrize("kind, value", [
    ("B", 0.375), ("B", 31.0), ("frequency", 8.3), ("frequency", 0.08),  # paper's model; a suspension bridge
    ("damping", 0.0028), ("damping", 0.0), ("rho", 1.25), ("rho", 0.9),   # 0.9: at altitude
])
def test_real_decks_and_wind_tunnel_models_do_not_warn(kind, value):
    """The paper's wind-tunnel model (B = 0.375 m, 8.3 Hz) must not warn."""
    assert _checks.plausible_as(kind, "x", value)


@pytest.mark.parametrize("kind, value, hint", [
    ("B", 375.0, "mm"), ("frequency", 52.2, "rad/s"), ("damping", 0.3, "percent"),
    ("rho", 12.0, "swapped"),
])
def test_implausible_values_warn_with_the_likely_mistake(kind, value, hint):
    from indicial import PlausibilityWarning

    with pytest.warns(PlausibilityWarning, match=hint):
        assert not _checks.plausible_as(kind, "x", value)
