"""Bridge cases: the shipped IABSE TG3.1 and FlutterBridge_FD inputs, their conventions checked
against the data, and one-line errors on bad input.

The shipped files suffice for every test except those comparing them with the raw data in
``../shared/data`` (skipped when that folder is absent).
"""

from __future__ import annotations

import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from indicial import theodorsen_derivatives
from indicial.aero.quasi_steady import (
    flat_plate_benchmark,
    flutterbridge_derivatives,
    flutterbridge_load_model,
)
from indicial.cases.bridges import (
    BridgeCase,
    BridgeCaseError,
    read_bridge_case,
    shipped_bridge_cases,
)
from indicial.cases.mode_shapes import MODE_CONVENTIONS, read_mode_shapes
from indicial.cases.polimi import polimi_to_library, read_polimi_derivatives
from indicial.aero.derivatives import ALL_NAMES
from indicial.structure.section import Section
from indicial.structure.modal import ModalStructure, Section3

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

NAMES = ["iabse-1.1a", "iabse-1.1c", "iabse-2a", "flutterbridge-1", "flutterbridge-2"]
SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "data"
needs_shared = pytest.mark.skipif(not (SHARED / "iabse-tg31").is_dir(),
                                  reason="../shared/data (raw benchmark data) not present")


def _toml(name):
    return tomllib.loads(shipped_bridge_cases()[name].read_text(encoding="utf-8"))["bridge"]


def _rows(path):
    return [ln for ln in Path(path).read_text(encoding="utf-8").splitlines()
            if ln.strip() and not ln.startswith("#")]


def _lib_forces(values, U, omega, B, rho, q):
    """(D, L_down, M) per unit length for harmonic motion q = (p, y, alpha), library form."""
    d = dict(zip(ALL_NAMES, values))
    K = omega * B / U
    qd = 0.5 * rho * U**2
    p, y, a = q
    iw = 1j * omega
    D = qd * B * (K * d["P1"] * iw * p / U + K * d["P2"] * B * iw * a / U + K**2 * d["P3"] * a
                  + K**2 * d["P4"] * p / B + K * d["P5"] * iw * y / U + K**2 * d["P6"] * y / B)
    L = qd * B * (K * d["H1"] * iw * y / U + K * d["H2"] * B * iw * a / U + K**2 * d["H3"] * a
                  + K**2 * d["H4"] * y / B + K * d["H5"] * iw * p / U + K**2 * d["H6"] * p / B)
    M = qd * B**2 * (K * d["A1"] * iw * y / U + K * d["A2"] * B * iw * a / U
                     + K**2 * d["A3"] * a + K**2 * d["A4"] * y / B + K * d["A5"] * iw * p / U
                     + K**2 * d["A6"] * p / B)
    return np.array([D, L, M])


# --------------------------------------------------------------------------- loading


def test_the_five_cases_ship():
    assert sorted(shipped_bridge_cases()) == sorted(NAMES)


def test_bridge_cases_are_shipped_cases_too():
    """`indicial flutter iabse-2a` reads them through the case reader: one list of
    shipped cases, the paper's five decks and these five."""
    from indicial.cases.sections import read_case, shipped_cases

    assert set(NAMES) <= set(shipped_cases())
    case = read_case("iabse-1.1c")
    assert case.bridge is not None and case.bridge.name == "iabse-1.1c"


@pytest.mark.parametrize("name", NAMES)
def test_each_case_loads_with_provenance(name):
    case = read_bridge_case(name)
    assert isinstance(case, BridgeCase) and case.name == name
    assert case.rho > 0 and 0 < case.damping < 0.01
    assert case.licence.startswith("MIT" if name.startswith("iabse") else "BSD-3-Clause")
    text = case.path.read_text(encoding="utf-8")
    assert ("Permission is hereby granted" in text) == name.startswith("iabse")
    assert ("Redistribution and use in source and binary forms" in text) != name.startswith("iabse")
    assert "LIBRARY CONVENTION" in text and "NOSE-UP" in text and "DOWNWARDS" in text
    assert case.notes and case.published["flutter_speed"] > 0
    with pytest.raises(AttributeError):
        case.rho = 1.0  # frozen


def test_structures_are_of_the_right_kind():
    assert isinstance(read_bridge_case("iabse-1.1a").structure, Section)
    assert isinstance(read_bridge_case("iabse-1.1c").structure, Section3)
    for name in ("iabse-2a", "flutterbridge-1", "flutterbridge-2"):
        st = read_bridge_case(name).structure
        assert isinstance(st, ModalStructure) and st.is_modal
    assert read_bridge_case("iabse-2a").structure.n_coordinates == 12
    assert read_bridge_case("iabse-2a").structure.n_nodes == 71
    assert read_bridge_case("flutterbridge-1").structure.n_coordinates == 18


def test_a_path_reads_like_a_name(tmp_path):
    src = shipped_bridge_cases()["iabse-2a"].parent
    dst = tmp_path / "copy"
    shutil.copytree(src, dst)
    case = read_bridge_case(dst / "iabse-2a.toml")
    assert np.array_equal(case.structure.stiffness, read_bridge_case("iabse-2a").structure.stiffness)


# --------------------------------------------------------------------------- sections


def test_section_stiffnesses_give_the_listed_frequencies():
    for name in ("iabse-1.1a", "iabse-1.1c"):
        s = _toml(name)["structure"]
        assert math.sqrt(s["k_heave"] / s["m"]) / (2 * math.pi) == pytest.approx(s["f_heave"], rel=1e-6)
        assert math.sqrt(s["k_torsion"] / s["I"]) / (2 * math.pi) == pytest.approx(s["f_torsion"], rel=1e-6)
    st = read_bridge_case("iabse-1.1c").structure
    assert (st.f_lateral, st.f_heave, st.f_torsion) == (0.052, 0.1, 0.278)


def test_flat_plate_default_is_the_benchmarks_without_pitch_inertia():
    U_red = np.array([2.0, 8.0, 20.0])
    bench = read_bridge_case("iabse-1.1a").aerodynamics.values_all(U_red)
    full = read_bridge_case("iabse-1.1a", pitch_inertia=True).aerodynamics.values_all(U_red)
    assert np.allclose(full, theodorsen_derivatives().values_all(U_red), rtol=1e-14)
    diff = full - bench
    assert np.allclose(diff[6], np.pi / 64, rtol=1e-12)  # the K^2/32 of A3* = pi/64
    assert np.all(np.delete(diff, 6, axis=0) == 0)
    # the load model drops the same term: the moment's pitch-acceleration coefficient
    lm_b = read_bridge_case("iabse-1.1a").load_model
    lm_f = read_bridge_case("iabse-1.1a", pitch_inertia=True).load_model
    assert lm_f.rate[1, 2] == pytest.approx(-np.pi / 16) and lm_b.rate[1, 2] == 0.0
    assert np.allclose(flat_plate_benchmark(True).values_all(U_red), full)


def test_flat_plate_in_the_source_convention_is_theta_nose_down():
    # the source's flat plate (wawi.wind.flatplate_ads) H3 = 2 pi (F v - G/4) v and
    # A1 = -pi/2 F v are minus Theodorsen's H3*, A1*: its theta is nose-down (s = -1)
    from indicial.aero.functions import theodorsen

    U_red = np.array([3.0, 12.0])
    v = U_red / (2 * np.pi)
    C = np.asarray(theodorsen(np.pi / U_red))
    F, G = C.real, C.imag
    lib = theodorsen_derivatives().values_all(U_red)
    assert np.allclose(-(2 * np.pi * (F * v - G / 4) * v), lib[2], rtol=1e-12)
    assert np.allclose(-(-np.pi / 2 * F * v), lib[4], rtol=1e-12)


# --------------------------------------------------------------------------- full bridge


def test_2a_modal_stiffness_over_mass_gives_the_listed_frequencies():
    modes = _toml("iabse-2a")["modes"]
    path = shipped_bridge_cases()["iabse-2a"].parent / modes["file"]
    _, _, f = read_mode_shapes(path, "library")
    k, m = np.array(modes["modal_stiffness"]), np.array(modes["modal_mass"])
    assert np.allclose(np.sqrt(k / m) / (2 * np.pi), f, rtol=1e-6)
    st = read_bridge_case("iabse-2a").structure
    assert np.allclose(np.sqrt(np.diag(st.stiffness) / np.diag(st.mass)) / (2 * np.pi), f, rtol=1e-12)
    assert np.allclose(np.diag(st.damping) / (2 * m * 2 * np.pi * f), 0.003)


def test_2a_mode_9_lateral_to_torsion_ratio():
    path = shipped_bridge_cases()["iabse-2a"].parent / "iabse-2a-modeshapes.csv"
    x, raw, _ = read_mode_shapes(path, "library")  # library label = the columns as they are
    uy, rx = raw[8, 0], raw[8, 2]
    assert np.abs(rx).max() == pytest.approx(1.0) and np.abs(uy).max() == pytest.approx(7.2432, abs=1e-4)
    mid = int(np.argmin(np.abs(x)))
    assert x[mid] == 0.0 and rx[mid] == pytest.approx(1.0)
    assert uy[mid] / rx[mid] == pytest.approx(-1.9595, abs=1e-4)
    assert np.abs(raw[10, 0]).max() == pytest.approx(9.8082, abs=1e-4)  # mode 11
    # benchmark recipe: alpha = +rx; physical: alpha = -rx; p = uy and y = -uz in both
    bench = read_bridge_case("iabse-2a").structure.shapes      # (nodes, 3, modes)
    phys = read_bridge_case("iabse-2a", mode_convention="z-up/wind+y/rx-right-hand").structure.shapes
    assert np.array_equal(bench[:, 0, 8], uy) and np.array_equal(bench[:, 2, 8], rx)
    assert np.array_equal(phys[:, 0, 8], uy) and np.array_equal(phys[:, 2, 8], -rx)
    assert np.array_equal(bench[:, 1], -raw[:, 1].T) and np.array_equal(phys[:, 1], bench[:, 1])


def test_2a_flip_in_the_shapes_equals_flip_in_the_derivatives():
    # only the product of the shapes' and the derivatives' torsion signs matters
    a = read_bridge_case("iabse-2a")
    b = read_bridge_case("iabse-2a", mode_convention="z-up/wind+y/rx-right-hand", theta="nose-up")
    U_red = np.array([1.5, 6.0, 16.0])
    Ta = np.diag([1.0, 1.0, -1.0])
    da, db = a.aerodynamics.values_all(U_red), b.aerodynamics.values_all(U_red)
    odd = [ALL_NAMES.index(n) for n in ("A1", "A4", "A5", "A6", "H2", "H3", "P2", "P3")]
    assert np.allclose(db[odd], -da[odd]) and np.allclose(np.delete(db, odd, 0), np.delete(da, odd, 0))
    assert np.array_equal(np.einsum("ij,njm->nim", Ta, a.structure.shapes), b.structure.shapes)


# --------------------------------------------------------------------------- derivatives


@pytest.mark.parametrize("name,deck", [("iabse-1.1c", "SB"), ("iabse-2a", "BB3")])
def test_scanlan_signs_of_the_measured_decks(name, deck):
    fd = read_bridge_case(name).aerodynamics
    lo, hi = (1.3, 17.0) if deck == "BB3" else (5.0, 35.0)
    grid = fd.U_red[(fd.U_red >= lo) & (fd.U_red <= hi)]
    vals = dict(zip(ALL_NAMES, fd.values_all(grid)))
    assert np.all(vals["A1"] > 0) and np.all(vals["H3"] < 0)   # flat plate and boxes
    assert np.all(vals["H1"] < 0) and np.all(vals["A3"] > 0)
    flipped = read_bridge_case(name, theta="nose-up").aerodynamics.values_all(grid)
    assert np.all(flipped[ALL_NAMES.index("A1")] < 0) and np.all(flipped[ALL_NAMES.index("H3")] > 0)


def test_bb3_lateral_constants_are_the_quasi_steady_values():
    ad = _toml("iabse-2a")["aerodynamics"]
    st, r = ad["static"], ad["D"] / 31.0
    path = shipped_bridge_cases()["iabse-2a"].parent / ad["file"]
    polimi = {}
    for ln in _rows(path)[1:]:
        deck, name, vs, v, value = ln.split(",")
        polimi.setdefault(name, []).append(float(value))
    for name, expected in (("h5*", 2 * st["Cl"]), ("a5*", -2 * st["Cm"]),
                           ("p5*", 2 * st["Cd"] * r), ("p3*", st["dCd"] * r),
                           ("p1*", st["dCd"] * r - st["Cl"]), ("p2*", st["dCd"] * r - st["Cl"])):
        assert np.allclose(polimi[name], expected, rtol=1e-3), name  # 5 digits
    for name in ("h6*", "a6*", "p4*", "p6*"):
        assert np.all(np.array(polimi[name]) == 0)
    # in the library: the quasi-steady formulas with lift up, drag downwind, angle nose-up
    # and the nose-up moment coefficient Cm' = -Cm (the source's Cm is in its theta's sense)
    fd = read_bridge_case("iabse-2a").aerodynamics
    U_red = np.array([2.0, 5.7, 12.0])
    v = U_red / (2 * np.pi)
    d = dict(zip(ALL_NAMES, fd.values_all(U_red)))
    assert np.allclose(d["H5"], 2 * st["Cl"] * v, rtol=1e-3)
    assert np.allclose(d["A5"], -2 * (-st["Cm"]) * v, rtol=1e-3)
    assert np.allclose(d["P1"], -2 * r * st["Cd"] * v, rtol=1e-3)
    assert np.allclose(d["P3"], r * st["dCd"] * v**2, rtol=1e-3)
    assert np.allclose(d["P5"], (r * st["dCd"] - st["Cl"]) * v, rtol=1e-3)
    # and the measured lift slope agrees with the static one: H3* -> -dCl v^2 at V* = 17
    assert d["H3"][-1] / v[-1] ** 2 < 0
    h3_17 = fd.values_all(17.0)[2] / (17.0 / (2 * np.pi)) ** 2
    assert h3_17 == pytest.approx(-st["dCl"], rel=0.05)


def test_polimi_conversion_equals_the_sources_force_model():
    # the source's Kae, Cae on (y, z up, theta) with theta = s * alpha ... against the
    # library's forces from the converted derivatives, for any motion
    rng = np.random.default_rng(1)
    B, rho, U, omega = 31.0, 1.22, 40.0, 1.3
    vred = U / (omega * B)
    Ured = 2 * np.pi * vred
    table = {k: ([1.0, Ured, 50.0], list(rng.normal(size=3))) for k in
             [f"{c}{i}" for c in "hap" for i in range(1, 7)]}
    for theta, s in (("nose-down", -1.0), ("nose-up", 1.0)):
        fd = read_polimi_derivatives(table, theta=theta)
        lib = fd.values_all(Ured)
        w = {}
        for k, (x, y) in table.items():
            val = np.interp(Ured, x, y)
            i = int(k[1])
            fac = {1: -vred, 2: -vred, 3: vred**2, 4: np.pi / 2, 5: -vred, 6: np.pi / 2}[i]
            target = {"h": "H", "a": "A"}.get(k[0], "P") + str(i) if k[0] != "p" else \
                {1: "P5", 2: "P2", 3: "P3", 4: "P6", 5: "P1", 6: "P4"}[i]
            w[target] = fac * val
        Kae = 0.5 * rho * B**2 * omega**2 * np.array(
            [[w["P4"], w["P6"], -B * w["P3"]], [w["H6"], w["H4"], -B * w["H3"]],
             [-B * w["A6"], -B * w["A4"], B**2 * w["A3"]]])
        Cae = 0.5 * rho * B**2 * omega * np.array(
            [[w["P1"], w["P5"], -B * w["P2"]], [w["H5"], w["H1"], -B * w["H2"]],
             [-B * w["A5"], -B * w["A1"], B**2 * w["A2"]]])
        T = np.diag([1.0, -1.0, s])  # (p, y_down, alpha) = T (y, z, theta)
        for _ in range(3):
            q_lib = rng.normal(size=3) + 1j * rng.normal(size=3)
            q_src = T @ q_lib  # T is its own inverse
            F_src = (Kae + 1j * omega * Cae) @ q_src
            # generalised forces on (p, y_down, alpha): T F_src (virtual work)
            expected = T @ F_src
            D, L, M = _lib_forces(lib, U, omega, B, rho, q_lib)
            assert np.allclose([D, L, M], expected, rtol=1e-8)  # V* rounded to 1e-9


def test_polimi_examples():
    assert polimi_to_library("p1*", 2.0, 1.0)[0] == "P5"
    assert float(polimi_to_library("p1", 2.0, 1.0)[1]) == 2.0   # P5 = -P5w = v p1
    assert float(polimi_to_library("h4", 2.0, 1.0)[1]) == pytest.approx(np.pi / 2)
    assert float(polimi_to_library("a4", 2.0, 1.0, "nose-up")[1]) == pytest.approx(np.pi / 2)


def test_interpolation_is_the_sources_polimi_then_converted():
    path = shipped_bridge_cases()["iabse-1.1c"].parent / "derivatives-SB-polimi.csv"
    fd = read_polimi_derivatives(path, "SB", pad=(0.05, 500.0))
    h3 = {float(ln.split(",")[2]): float(ln.split(",")[4]) for ln in _rows(path)[1:]
          if ln.split(",")[1] == "h3*"}
    xs, ys = np.array(sorted(h3)), np.array([h3[k] for k in sorted(h3)])
    for U in (5.0, 12.5, 13.1, 35.0):  # table points and between them
        v = U / (2 * np.pi)
        assert fd.values_all(U)[2] == pytest.approx(-v * v * np.interp(U, xs, ys), rel=2e-4)
    # outside: the end Polimi values held, converted (H3 grows as v^2, H4 constant)
    for U in (0.2, 100.0):
        v = U / (2 * np.pi)
        assert fd.values_all(U)[2] == pytest.approx(-v * v * np.interp(U, xs, ys), rel=3e-4)
    assert fd.values_all(0.1)[3] == pytest.approx(np.pi / 2 * 0.847, rel=1e-12)
    assert fd.U_red_range == (0.05, 500.0)
    unpadded = read_polimi_derivatives(path, "SB")
    assert unpadded.U_red_range == (5.0, 35.0)
    with pytest.raises(ValueError, match="outside the measured range"):
        unpadded.values_all(40.0)


def test_derivatives_say_where_they_come_from():
    fd = read_bridge_case("iabse-2a").aerodynamics
    assert "derivatives-BB3-polimi.csv deck BB3" in fd.source and "nose-down" in fd.source
    assert fd.interpolation == "linear" and len(fd.given) == 18


# --------------------------------------------------------------------------- FlutterBridge_FD


@pytest.mark.parametrize("name", ["flutterbridge-1", "flutterbridge-2"])
def test_flutterbridge_modal_masses_and_components(name):
    b = _toml(name)
    x, shapes, f = read_mode_shapes(shipped_bridge_cases()[name].parent / b["modes"]["file"],
                                    b["modes"]["convention"])
    masses = np.array(b["modes"]["modal_mass"])
    fam = np.arange(18) % 3
    for j in range(18):
        own = shapes[j, fam[j]]
        assert np.all(np.delete(shapes[j], fam[j], axis=0) == 0)  # single component
        assert np.abs(own).max() > 0
    L = x[-1]
    assert x[0] == 0 and x.size == 100
    mline = {1200.0: (13000.0, 430000.0), 446.0: (6166.0, 59000.0)}[L]
    for j in range(18):
        mj = mline[1] if fam[j] == 2 else mline[0]
        assert masses[j] == pytest.approx(mj * np.trapezoid(shapes[j, fam[j]] ** 2, x), rel=1e-12)


def test_flutterbridge_derivatives_equal_the_sources_force_model():
    B, D, Cd, dCd, Cl, dCl, Cm, dCm, k = 20.0, 3.0, 1.0, 0.2, -0.3, 3.0, 0.01, 0.5, 0.25
    fd = flutterbridge_derivatives(B, D, Cd, dCd, Cl, dCl, Cm, dCm, k)
    rho, U, omega = 1.25, 50.0, 1.7
    CST = 0.5 * B * U * rho
    Cae = -CST * np.array([[2 * D / B * Cd, D / B * dCd - Cl, k * B * (D / B * dCd - Cl)],
                           [2 * Cl, dCl + D / B * Cd, k * B * (dCl + D / B * Cd)],
                           [2 * B * Cm, B * dCm, k * dCm * B * B]])
    Kae = CST * U * np.array([[0, 0, D / B * dCd], [0, 0, dCl], [0, 0, dCm * B]])
    T = np.diag([1.0, -1.0, 1.0])  # (p, y_down, alpha) from (y, z up, theta nose-up)
    lib = fd.values_all(2 * np.pi * U / (omega * B))
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = rng.normal(size=3) + 1j * rng.normal(size=3)
        expected = T @ ((Kae + 1j * omega * Cae) @ (T @ q))
        assert np.allclose(_lib_forces(lib, U, omega, B, rho, q), expected, rtol=1e-12)


def test_flutterbridge_load_model_implies_the_same_derivatives():
    args = (20.0, 3.0, 1.0, 0.2, -0.3, 3.0, 0.01, 0.5, 0.25)
    U_red = np.array([1.0, 7.0, 60.0])
    model = flutterbridge_load_model(*args)
    assert model.n_states == 0
    assert np.allclose(model.derivative_values_all(U_red),
                       flutterbridge_derivatives(*args).values_all(U_red), rtol=1e-13, atol=1e-13)
    case = read_bridge_case("flutterbridge-2")
    assert np.allclose(case.load_model.derivative_values_all(U_red),
                       case.aerodynamics.values_all(U_red), rtol=1e-13, atol=1e-13)


# --------------------------------------------------------------------------- bad input


def _copy_case(tmp_path, name="iabse-2a"):
    dst = tmp_path / name
    shutil.copytree(shipped_bridge_cases()[name].parent, dst)
    return dst


def _edit_csv(path, fn):
    lines = path.read_text(encoding="utf-8").splitlines()
    out = []
    for ln in lines:
        if ln.startswith("#") or ln.startswith("node"):
            out.append(ln)
            continue
        cells = ln.split(",")
        new = fn(cells)
        if new is not None:
            out.append(",".join(new))
    path.write_text("\n".join(out) + "\n", encoding="utf-8")


def _one_line(err):
    msg = str(err.value)
    assert "\n" not in msg
    return msg


def test_node_count_differing_from_the_positions(tmp_path):
    folder = _copy_case(tmp_path)
    csv = folder / "iabse-2a-modeshapes.csv"
    _edit_csv(csv, lambda c: None if (c[4] == "3" and c[0] == "20") else c)
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(folder / "iabse-2a.toml")
    msg = _one_line(err)
    assert "iabse-2a-modeshapes.csv" in msg and "mode 3 has 70 nodes but mode 1 has 71" in msg
    # and the structure itself refuses shapes with another node count than x
    x, shapes, f = read_mode_shapes(shipped_bridge_cases()["iabse-2a"].parent /
                                    "iabse-2a-modeshapes.csv", "library")
    with pytest.raises(ValueError, match="shapes have 71 nodes but x has 70 positions"):
        ModalStructure.from_modes(x[:-1], shapes, f, 0.003, np.ones(12), 31.0)


def test_a_mode_with_zero_modal_mass(tmp_path):
    folder = _copy_case(tmp_path)
    toml = folder / "iabse-2a.toml"
    text = toml.read_text(encoding="utf-8").replace("modal_mass = [17400000.0,", "modal_mass = [0.0,")
    toml.write_text(text, encoding="utf-8")
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(toml)
    msg = _one_line(err)
    assert str(toml) in msg and "'bridge.modes.modal_mass[0]' = 0.0 must be > 0" in msg


def test_nan_in_a_shape(tmp_path):
    folder = _copy_case(tmp_path)
    csv = folder / "iabse-2a-modeshapes.csv"
    _edit_csv(csv, lambda c: c[:7] + ["nan"] + c[8:] if (c[4] == "9" and c[0] == "30") else c)
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(folder / "iabse-2a.toml")
    msg = _one_line(err)
    assert "iabse-2a-modeshapes.csv" in msg and "NaN or infinite uy at node 30 of mode 9" in msg


def test_torsion_given_in_degrees(tmp_path):
    folder = _copy_case(tmp_path)
    csv = folder / "iabse-2a-modeshapes.csv"
    _edit_csv(csv, lambda c: c[:9] + [repr(float(c[9]) * 180 / np.pi)] + c[10:]
              if c[4] == "9" else c)
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(folder / "iabse-2a.toml")
    msg = _one_line(err)
    assert "iabse-2a-modeshapes.csv" in msg and "mode 9" in msg and "not degrees" in msg


def test_unknown_convention_label(tmp_path):
    csv = shipped_bridge_cases()["iabse-2a"].parent / "iabse-2a-modeshapes.csv"
    with pytest.raises(BridgeCaseError) as err:
        read_mode_shapes(csv, "z-up/rx-left")
    msg = _one_line(err)
    assert "'z-up/rx-left'" in msg and all(repr(k) in msg for k in MODE_CONVENTIONS)
    folder = _copy_case(tmp_path)
    toml = folder / "iabse-2a.toml"
    toml.write_text(toml.read_text(encoding="utf-8").replace(
        'convention = "z-up/wind+y/rx-nose-up"', 'convention = "y-up"'), encoding="utf-8")
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(toml)
    msg = _one_line(err)
    assert str(toml) in msg and "bridge.modes.convention" in msg and "'y-up'" in msg
    with pytest.raises(BridgeCaseError, match="mode_convention: unknown mode-shape convention 'x'"):
        read_bridge_case("iabse-2a", mode_convention="x")


def test_stiffness_that_does_not_give_the_frequency(tmp_path):
    folder = _copy_case(tmp_path)
    toml = folder / "iabse-2a.toml"
    toml.write_text(toml.read_text(encoding="utf-8").replace(
        "modal_stiffness = [1864594.6406123233,", "modal_stiffness = [1964594.6406123233,"),
        encoding="utf-8")
    with pytest.raises(BridgeCaseError, match=r"modal_stiffness\[0\]' / modal_mass gives"):
        read_bridge_case(toml)


def test_other_bad_input_is_one_line():
    with pytest.raises(BridgeCaseError, match="shipped bridge case: flutterbridge-1"):
        read_bridge_case("no-such-bridge")
    from indicial.cases.sections import shipped_cases

    with pytest.raises(BridgeCaseError, match=r"has no \[bridge\] table"):
        read_bridge_case(shipped_cases()["streamlined"])
    path = shipped_bridge_cases()["iabse-2a"].parent / "derivatives-BB3-polimi.csv"
    with pytest.raises(BridgeCaseError, match="unknown deck 'XX'; valid: BB3"):
        read_polimi_derivatives(path, "XX")
    with pytest.raises(BridgeCaseError, match="unknown theta convention 'up'"):
        read_polimi_derivatives(path, "BB3", theta="up")
    with pytest.raises(BridgeCaseError, match=r"pad = \(2, 600\) must satisfy"):
        read_polimi_derivatives(path, "BB3", pad=(2.0, 600.0))
    with pytest.raises(BridgeCaseError, match="unknown Polimi derivative 'q1'"):
        read_polimi_derivatives({"q1": [[1.0, 2.0], [0.0, 1.0]]})


def test_damping_and_mode_subset_options():
    case = read_bridge_case("iabse-2a", damping=0.01, modes=(3, 9))
    st = case.structure
    assert st.branches == ("mode 3", "mode 9") and case.damping == 0.01
    full = read_bridge_case("iabse-2a").structure
    assert np.array_equal(st.shapes, full.shapes[:, :, [2, 8]])
    assert np.allclose(np.diag(st.damping) / (2 * np.sqrt(np.diag(st.stiffness) * np.diag(st.mass))), 0.01)
    sec = read_bridge_case("iabse-1.1c", damping=0.0).structure
    assert sec.zeta_lateral == sec.zeta_heave == sec.zeta_torsion == 0.0
    with pytest.raises(BridgeCaseError, match=r"modes: must be distinct mode numbers in 1..12"):
        read_bridge_case("iabse-2a", modes=(0, 9))
    with pytest.raises(BridgeCaseError, match="modes: applies to modal cases only"):
        read_bridge_case("iabse-1.1a", modes=(1,))
    with pytest.raises(BridgeCaseError, match=r"damping: must be a number in \[0, 1\)"):
        read_bridge_case("iabse-1.1a", damping=1.5)


def test_unknown_key_is_named(tmp_path):
    folder = _copy_case(tmp_path)
    toml = folder / "iabse-2a.toml"
    toml.write_text(toml.read_text(encoding="utf-8").replace("modal_mass =", "modal_mas ="),
                    encoding="utf-8")
    with pytest.raises(BridgeCaseError) as err:
        read_bridge_case(toml)
    assert "unknown key 'bridge.modes.modal_mas'; valid: file, convention" in _one_line(err)


def test_parse_from_text_resolves_files_next_to_the_path():
    from indicial.cases.bridges import parse_bridge_case

    path = shipped_bridge_cases()["iabse-2a"]
    case = parse_bridge_case(path.read_text(encoding="utf-8"), path, theta="nose-up")
    assert case.structure.n_coordinates == 12 and "nose-up" in case.aerodynamics.source


# --------------------------------------------------------------------------- raw data


@needs_shared
def test_shipped_iabse_files_are_the_raw_data():
    raw = SHARED / "iabse-tg31"
    ship = shipped_bridge_cases()["iabse-2a"].parent
    assert _rows(ship / "iabse-2a-modeshapes.csv") == _rows(raw / "full-bridge-2a-modeshapes.csv")
    assert _rows(ship / "derivatives-BB3-polimi.csv") == _rows(raw / "derivatives-BB3-polimi.csv")
    sb = shipped_bridge_cases()["iabse-1.1c"].parent / "derivatives-SB-polimi.csv"
    assert _rows(sb) == _rows(raw / "derivatives-SB-polimi.csv")
    modal = json.loads((raw / "full-bridge-2a-modal.json").read_text())
    b = _toml("iabse-2a")
    assert b["modes"]["modal_mass"] == [m["modal_mass"] for m in modal["modes"]]
    assert b["modes"]["modal_stiffness"] == [m["modal_stiffness"] for m in modal["modes"]]
    assert b["aerodynamics"]["static"] == {k: modal["static_coefficients"][k]
                                           for k in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm")}
    assert b["rho"] == modal["rho"] and b["damping"] == modal["damping_ratio_all_modes"]
    x, _, _ = read_mode_shapes(ship / "iabse-2a-modeshapes.csv", "library")
    assert np.array_equal(x, modal["node_x_m"])
    sec = json.loads((raw / "section-models.json").read_text())
    s = _toml("iabse-1.1c")["structure"]
    assert [s["m"], s["m"], s["I"]] == sec["11c"]["masses"]
    assert [s["f_lateral"], s["f_heave"], s["f_torsion"]] == sec["11c"]["f_Hz"]
    tables = json.loads((raw / "derivatives-polimi-tables.json").read_text())
    a = read_polimi_derivatives(ship / "derivatives-BB3-polimi.csv", "BB3")
    b2 = read_polimi_derivatives(raw / "derivatives-polimi-tables.json", "BB3")
    assert np.allclose(a.as_array_all(), b2.as_array_all(), rtol=1e-12, atol=1e-12)
    assert set(tables) == {"BB3", "SB"}


@needs_shared
@pytest.mark.parametrize("i", [1, 2])
def test_shipped_flutterbridge_files_are_the_raw_data(i):
    raw = json.loads((SHARED / "cheynet-flutterfd" / "cases.json").read_text())[f"case{i}"]
    name = f"flutterbridge-{i}"
    b = _toml(name)
    x, shapes, f = read_mode_shapes(shipped_bridge_cases()[name].parent / b["modes"]["file"],
                                    b["modes"]["convention"])
    phi = np.array(raw["phi"]).reshape(-1, 100, order="F")  # MATLAB reshape(phi, [], 100)
    fam = np.arange(18) % 3
    sign = np.array(MODE_CONVENTIONS[b["modes"]["convention"]])
    for j in range(18):
        assert np.array_equal(shapes[j, fam[j]], sign[fam[j]] * phi[j])
    assert np.allclose(f, np.array(raw["wn"]).reshape(-1, order="F") / (2 * np.pi), rtol=1e-15)
    assert np.allclose(x, np.linspace(0, raw["params"]["L"], 100))
    P = raw["params"]
    ad = b["aerodynamics"]
    assert [ad[k] for k in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm", "D")] == \
        [P[k] for k in ("Cd", "dCd", "Cl", "dCl", "Cm", "dCm", "D")]
    assert b["B"] == P["B"]


# --------------------------------------------------------------------------- published numbers


def test_1_1a_flutter_speed_both_flat_plates():
    from indicial import eigen_flutter

    bench = read_bridge_case("iabse-1.1a")
    full = read_bridge_case("iabse-1.1a", pitch_inertia=True)
    r_b = eigen_flutter(bench.structure, bench.aerodynamics, bench.rho, U_max=150)
    r_f = eigen_flutter(full.structure, full.aerodynamics, full.rho, U_max=150)
    assert r_b.U == pytest.approx(77.45, rel=1e-3)            # published
    assert 0.995 < r_f.U / r_b.U < 0.999                       # complete Theodorsen ~0.3 % less


def test_1_1c_flutter_speed():
    from indicial import eigen_flutter

    case = read_bridge_case("iabse-1.1c")
    r = eigen_flutter(case.structure, case.aerodynamics, case.rho, U_min=1.0, U_max=120)
    assert r.U == pytest.approx(72.3, rel=0.01) and r.branch == "torsion"


def test_2a_flutter_speed_and_mode_9_with_the_benchmarks_recipe():
    from indicial import eigen_flutter

    case = read_bridge_case("iabse-2a")
    pub = case.published
    r = eigen_flutter(case.structure, case.aerodynamics, case.rho, U_min=1.0, U_max=100)
    assert r.U == pytest.approx(pub["flutter_speed"], rel=0.01) and r.branch == "mode 9"
    sweep = eigen_flutter(case.structure, case.aerodynamics, case.rho, U_min=15.0,
                          U_max=68.0, n_grid=54).sweep
    j = list(sweep.branches).index("mode 9")
    U = np.asarray(sweep.U)
    for u, f, zeta in zip(pub["mode9_U"], pub["mode9_f"], pub["mode9_zeta"]):
        i = int(np.argmin(np.abs(U - u)))
        assert U[i] == pytest.approx(u, abs=1e-9)
        tol = 0.15 if u == 68.0 else 0.1                       # the source's tolerances
        assert np.asarray(sweep.frequency)[j, i] == pytest.approx(f, rel=tol)
        assert np.asarray(sweep.damping)[j, i] == pytest.approx(zeta, rel=tol)
    phys = read_bridge_case("iabse-2a", mode_convention="z-up/wind+y/rx-right-hand")
    r_p = eigen_flutter(phys.structure, phys.aerodynamics, phys.rho, U_min=1.0, U_max=100)
    assert r_p.U < 0.98 * r.U                                  # the flip matters on 2a


def test_the_moved_names_are_still_reachable_where_they_were():
    # indicial.cases.bridges (and the deprecated indicial.bridges) kept every public name
    # when the readers and the formula models moved to their own modules
    import indicial
    import indicial.aero.quasi_steady as qs
    import indicial.cases as cases
    import indicial.cases.bridges as bridges

    old = ("BridgeCase", "BridgeCaseError", "MODE_CONVENTIONS", "THETA_CONVENTIONS",
           "flutterbridge_derivatives", "flutterbridge_load_model", "flat_plate_benchmark",
           "polimi_to_library", "parse_bridge_case", "quasi_steady_derivatives",
           "read_bridge_case", "read_mode_shapes", "read_polimi_derivatives",
           "shipped_bridge_cases")
    assert all(hasattr(bridges, n) for n in old)
    for n in set(old) & set(cases._NAMES):
        assert getattr(cases, n) is getattr(bridges, n)
    assert indicial.quasi_steady_derivatives is qs.quasi_steady_derivatives
    assert cases.flat_plate_benchmark is qs.flat_plate_benchmark
