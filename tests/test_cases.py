"""Case files: the shipped decks are the paper's, writing reads back, errors are one clear line.

The shipped numbers are checked against ``indicial.cases.presets`` (typed in from Costa & Borri
2006, Tables 1-3 and 5-9, doi:10.1016/j.jweia.2006.06.004) - two independent transcriptions
of the same tables.
"""

from __future__ import annotations

import numpy as np
import pytest

from indicial import IndicialFunction, LoadModel, LoadTerm, Section, presets
from indicial.cases.sections import CaseError, case_toml, parse_case, read_case, shipped_cases

SECTION = """
rho = 1.25
[section]
m = 3.81
I = 0.037
f_heave = 5.87
f_torsion = 8.30
zeta_heave = 0.0018
zeta_torsion = 0.0028
B = 0.375
"""
MODEL = """
[model]
type = "indicial"
CL_slope = 6.48
CM_slope = 1.04
lift_heave = [[0.9711, 2.146]]
lift_torsion = [[1.0218, 0.6636]]
moment_heave = [[0.2022, 19.6084]]
moment_torsion = [[0.9541, 2.0731]]
"""


def _same_model(a, b):
    return (a.CL_slope == b.CL_slope and a.CM_slope == b.CM_slope
            and all(getattr(a, f) == getattr(b, f) for f in
                    ("lift_heave", "lift_torsion", "moment_heave", "moment_torsion")))


@pytest.mark.parametrize("name, section, model", [
    ("streamlined", presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL),
    ("bluff-1", presets.BLUFF_SECTION, presets.BLUFF_MODEL_1),
    ("bluff-2", presets.BLUFF_SECTION, presets.BLUFF_MODEL_2),
])
def test_shipped_cases_are_the_papers_tables(name, section, model):
    case = read_case(name)
    assert case.section == section
    assert _same_model(case.model, model)
    assert case.rho == presets.RHO
    assert case.simulate["U"] > 0 and case.flutter["U_max"] > 0


@pytest.mark.parametrize("name, section", [
    ("streamlined-flat-plate", presets.STREAMLINED_SECTION),
    ("bluff-flat-plate", presets.BLUFF_SECTION),
])
def test_flat_plate_cases(name, section):
    """Flat-plate derivatives for p-k (row a) and Theodorsen's time-domain model."""
    case = read_case(name)
    assert case.section == section and case.flutter["method"] == "p-k"
    assert case.model.name.startswith("thin airfoil") and case.simulate["U"] > 0
    # Theodorsen's H1* = -2 pi F / K -> -U_red as U_red -> inf (F -> 1): check one value
    # against the closed form of flat_plate_derivatives on the same point
    from indicial import flat_plate_derivatives

    ref = flat_plate_derivatives([5.0, 6.0])
    assert case.derivatives.values(5.0)[0] == pytest.approx(ref.H1[0], rel=1e-6)


def test_every_shipped_case_reads():
    """The paper's five decks and the five bridge benchmarks (issue 9 item 4)."""
    assert len(shipped_cases()) == 10
    for path in shipped_cases().values():
        case = read_case(path)
        assert case.section is not None
        assert case.model is not None or case.derivatives is not None
    bridge = read_case("iabse-2a")
    assert bridge.bridge is not None and bridge.section.n_coordinates == 12


def test_round_trip_indicial_model_with_offsets():
    section = Section(2.0, 0.05, 1.0, 2.0, 0.01, 0.02, 0.5, a=-0.2, x_alpha=0.1)
    text = case_toml(rho=1.2, section=section, model=presets.BLUFF_MODEL_2,
                     name="x", description='a "quoted" deck', comments="line one\nline two",
                     simulate={"U": 3.0, "x0": {"alpha": 0.01}})
    case = parse_case(text)
    assert case.section == section
    assert case.model == presets.BLUFF_MODEL_2
    assert case.description == 'a "quoted" deck'
    assert case.simulate == {"U": 3.0, "x0": {"alpha": 0.01}}


def test_round_trip_general_load_model():
    model = LoadModel(
        terms=(LoadTerm("lift", "torsion", 6.0, IndicialFunction([(0.5, 0.3)], a0=0.9)),
               LoadTerm("moment", "torsion_velocity", -1.0, IndicialFunction([]))),
        direct=np.arange(6.0).reshape(2, 3), rate=np.eye(2, 3), name="g",
    )
    case = parse_case(SECTION + case_toml(rho=1.0, model=model).split("\n", 1)[1])
    back = case.model
    assert isinstance(back, LoadModel)
    assert back.terms == model.terms
    np.testing.assert_array_equal(back.direct, model.direct)
    np.testing.assert_array_equal(back.rate, model.rate)
    # the two describe the same forces at any reduced frequency
    k = np.array([0.1, 1.0])
    np.testing.assert_allclose(back.harmonic(k), model.harmonic(k), rtol=1e-15)


def test_derivatives_file(tmp_path):
    from indicial.cases.derivative_csv import write_flutter_derivatives

    fd = presets.STREAMLINED_MODEL.derivatives(np.linspace(1.0, 12.0, 12))
    fd = type(fd).from_array(fd.U_red, fd.as_array(), source="test")
    write_flutter_derivatives(tmp_path / "deck.csv", fd, convention="ntnu")
    path = tmp_path / "deck.toml"
    path.write_text(SECTION + '[derivatives]\nfile = "deck.csv"\nconvention = "ntnu"\n')
    case = read_case(path)
    np.testing.assert_allclose(case.derivatives.as_array(), fd.as_array(), rtol=1e-12)
    path.write_text(SECTION + '[derivatives]\nfile = "deck.csv"\nconvention = "scanlan"\n')
    with pytest.raises(CaseError, match="states 'convention: ntnu'"):
        read_case(path)


def _error(text, tmp_path) -> str:
    path = tmp_path / "deck.toml"
    path.write_text(text)
    with pytest.raises(CaseError) as info:
        read_case(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


@pytest.mark.parametrize("text, expected", [
    (SECTION.replace("m = 3.81\n", ""), "missing key 'section.m' (mass per unit length"),
    (SECTION.replace("m = 3.81", 'm = "heavy"'), "key 'section.m' must be a number"),
    (SECTION.replace("m = 3.81", "m = -3.81"), "key 'section.m' = -3.81 is not valid: m must be > 0"),
    (SECTION.replace("zeta_heave = 0.0018", "zeta_heave = 1.5"), "'section.zeta_heave' = 1.5"),
    (SECTION.replace("B = 0.375", "B = 0.375\nmass = 3"), "unknown key 'section.mass'; valid keys"),
    (SECTION + '[derivatives]\nfile = "x.csv"\nconvention = "martian"\n',
     "key 'derivatives.convention' = 'martian' is not valid; use one of 'scanlan', 'airfoil', 'ntnu'"),
    (SECTION + '[derivatives]\nfile = "missing.csv"\n', "no such file"),
    (SECTION + "[derivatives]\nflat_plate = true\nfile = 'x.csv'\n", "exactly one of"),
    (SECTION + MODEL.replace("[[0.9711, 2.146]]", "[[0.9711]]"),
     "key 'model.lift_heave' entry 0 must be a pair of numbers"),
    (SECTION + MODEL.replace("[[0.9711, 2.146]]", "[[0.9711, -2.146]]"),
     "must be > 0 (a memory that fades)"),
    (SECTION + MODEL.replace('type = "indicial"', 'type = "neural"'),
     "key 'model.type' = 'neural' is not valid; use one of 'indicial', 'general'"),
    (SECTION + MODEL.replace("moment_torsion = [[0.9541, 2.0731]]\n", ""),
     "missing key 'model.moment_torsion'"),
    (SECTION.replace("rho = 1.25", "rho = 0"), "key 'rho' = 0.0 must be > 0"),
    (SECTION.replace("rho = 1.25\n", ""), "missing key 'rho'"),
    (SECTION + "[simulate]\nmethod = 'euler'\n", "key 'simulate.method' = 'euler' is not valid"),
    (SECTION + "[simulate]\nx0 = { z = 1.0 }\n", "unknown key 'simulate.x0.z'"),
    (SECTION + "[flutter]\nn_grid = 2\n", "'flutter.n_grid' must be an integer >= 3"),
    ("rho = = 1", "not valid TOML"),
])
def test_errors_name_file_key_value_and_what_is_valid(text, expected, tmp_path):
    assert expected in _error(text, tmp_path)


def test_unknown_case_name_lists_the_shipped_ones():
    with pytest.raises(CaseError, match="shipped case: bluff-1, bluff-2"):
        read_case("no-such-deck")


# ----------------------------------------------------------------- thin airfoil (issue 13 item 10)

_SECTION = SECTION + "a = {a}\n"  # the same section with its elastic axis


def test_thin_airfoil_model_is_theodorsens_about_the_sections_axis():
    """[model] type = "thin_airfoil" was refused; it is indicial.thin_airfoil(a=section.a)."""
    from indicial import thin_airfoil
    from indicial.cases.sections import parse_case

    case = parse_case(_SECTION.format(a=-0.2) + '[model]\ntype = "thin_airfoil"\n')
    ref = thin_airfoil(a=-0.2)
    assert case.model.elastic_axis == -0.2
    assert case.model.terms == ref.terms
    np.testing.assert_array_equal(case.model.rate, ref.rate)
    quasi = parse_case(_SECTION.format(a=0.0)
                       + '[model]\ntype = "thin_airfoil"\nadded_mass = false\n').model
    assert not quasi.rate.any()


@pytest.mark.parametrize("extra, match", [
    ("added_mass = 1", r"key 'model.added_mass' must be true or false, got integer 1"),
    ("CL_slope = 6.0", r"unknown key 'model.CL_slope'; valid keys are type, name, function"),
    ("function = [[0.5]]", r"key 'model.function' entry 0 must be a pair"),
])
def test_thin_airfoil_bad_keys_are_one_line(extra, match):
    from indicial.cases.sections import CaseError, parse_case

    with pytest.raises(CaseError, match=match):
        parse_case(_SECTION.format(a=0.0) + f'[model]\ntype = "thin_airfoil"\n{extra}\n')


def test_case_rho_outside_air_warns_naming_the_file_key():
    from indicial import PlausibilityWarning
    from indicial.cases.sections import parse_case

    with pytest.warns(PlausibilityWarning, match=r"deck.toml: key 'rho' = 1250 kg/m\^3 is "
                                                 r"outside the plausible range"):
        parse_case(_SECTION.format(a=0.0).replace("rho = 1.25", "rho = 1250.0"), "deck.toml")


def test_keep_every_is_a_simulate_key():
    from indicial.cases.sections import CaseError, parse_case

    case = parse_case(_SECTION.format(a=0.0) + "[simulate]\nkeep_every = 10\n")
    assert case.simulate["keep_every"] == 10
    with pytest.raises(CaseError, match=r"simulate.keep_every' must be an integer >= 1"):
        parse_case(_SECTION.format(a=0.0) + "[simulate]\nkeep_every = 0\n")


def test_readme_case_file_example_reads(tmp_path):
    """The README's complete case file (issue 13 item 10) is valid and is Table 1-3's deck."""
    import re
    from pathlib import Path

    readme = Path(__file__).resolve().parents[1] / "README.md"
    blocks = re.findall(r"```toml\n(.*?)```", readme.read_text(encoding="utf-8"), re.S)
    assert len(blocks) == 1
    path = tmp_path / "deck.toml"
    path.write_text(blocks[0])
    case = read_case(path)
    assert case.section == presets.STREAMLINED_SECTION
    assert _same_model(case.model, presets.STREAMLINED_MODEL)
    assert case.derivatives is not None and case.simulate["x0"] == {"y": 0.005, "alpha": 0.02}
