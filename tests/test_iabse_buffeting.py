"""IABSE TG3.1 buffeting benchmark, steps 1.1c and 2a: ``Buffeting.spectral`` vs the report.

Reference values: IABSE TG3.1 report values (Diana et al., Struct. Eng. Int. 30(3), 2020)
as quoted in knutankv/wawi tests/test_IABSE_step11c.py and tests/test_IABSE_step2a.py
(MIT). What the numbers are, worked out from that code:

* PSDs are one-sided per Hz: wawi's ``S(omega)`` is one-sided per rad/s and the tests
  multiply it by ``2 pi``. Check: the 1.1c u spectrum 7.2139 m^2/s^2/Hz at 0.278 Hz and
  45 m/s is von Karman's one-sided ``4 sigma^2 (L/V) / (1 + 70.8 n^2)^(5/6)`` per Hz
  (``test_11c_wind_spectra``). The library's PSDs are one-sided per Hz too.
* Torsion PSDs are in m^2/Hz: rad^2/Hz times ``(B/2)^2 = 15.5^2``; torsion RMS in m: rad
  times ``B/2``. Lateral and vertical in m (signs do not enter a PSD or an RMS).
* 2a response points: wawi's node 36 is x = 0 (midspan), node 26 is x = -400 m
  (wawi tests/models/model_2a/element.json), a deck node here too, not the main-span
  quarter point -406 m (there the RMS are 0.3-1.3 % lower).

What disagrees and why (measured)
--------------------------------
``read_buffeting_case`` takes the self-excited forces from the load model identified from
the derivatives (``indicial.cases.identified``: candidates checked against p-k and against
the spectral method on the derivatives at the case's speeds, the fewest states among
those that pass). On 2a that is the two-lag Roger fit on the measured range
(``case.measured_range``: 1.3-17 for BB3), the default before; on 1.1c the per-entry fit
with two rates per entry, 24 states (the two-lag Roger fit was 57 % off the derivatives'
RMS at 15 m/s). (A fit over the whole padded table, U_red 0.05-500, let the padding
dominate: BB3's heave damping H1* came out 20-30 % short at the modes and the 2a
vertical RMS up to 20 % high; that was the default until these tests found it.)

* With the flutter derivatives themselves (the impedance at each frequency, as wawi and
  the report do; ``impedance_from_derivatives`` below) and this library's load spectra,
  the 1.1c impedance matches the report to 0.1 %, the 1.1c spectra at 45 m/s to 0.4 %,
  the 2a spectra at 45 m/s to 8 % (vertical) and 14 % (torsion), the 2a RMS to 10 %.
* 2a with the default model: every RMS within 10.2 %, the spectra within 8.3 %
  (vertical) and 13.9 % (torsion) of the report.
* 1.1c with the default (per-entry) model: every RMS within 7.1 % of the report (the
  two-lag Roger fit missed three by 34-38 %), the lateral impedance within 0.9 %. Still
  off: the vertical and torsional impedance at 0.278 Hz, 45 m/s (U_red 5.2, the bottom
  of the measured range) by 2.8 % and 3.7 %, and the spectra at 45 m/s by up to 46 %
  between the peaks. Those numbers are strict xfails, each with its measured value: when
  the self-excited model improves they XPASS and fail, and the mark is to be removed.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from indicial.cases.bridges import read_bridge_case
from indicial.cases.buffeting import read_buffeting_case
from indicial.wind.span import node_shapes
from indicial.aero.derivatives import ALL_NAMES

B = 31.0  # deck width of both steps [m]
HALF_B = B / 2  # torsion [rad] -> edge displacement [m], the report's unit
COMPONENT = {"lateral": 0, "vertical": 1, "torsion": 2}  # rows of node_shapes

DEFAULT_FIT = ("read_buffeting_case's self-excited model for 1.1c (the per-entry fit with "
               "two rates per entry that indicial.cases.identified selects; module docstring)")


# --------------------------------------------------------------------------- helpers


@functools.cache
def buffeting(name: str):
    return read_buffeting_case(name).buffeting


@functools.cache
def spectral(name: str, U: float):
    buf = buffeting(name)
    return buf.spectral(U, NODES_2A) if name == "iabse-2a" else buf.spectral(U)


def impedance_from_derivatives(structure, derivatives, rho, f, U):
    """``Z(f) = K - w^2 M + i w C - (aerodynamic stiffness + i w damping)`` in ``q`` from
    the flutter derivatives at ``U_red = U / (f B)`` (no rational fit): the frequency-
    domain model of the report and of wawi. Scanlan & Tomko per unit length on
    (p, y, alpha), forces (drag, lift down, moment nose-up), integrated over the span with
    ``structure.modal_integral``."""
    st = structure
    G = [[st.modal_integral(c1, c2) for c2 in range(3)] for c1 in range(3)]
    out = []
    for fk in f:
        w = 2 * np.pi * fk
        d = dict(zip(ALL_NAMES, derivatives.values_all(U / (fk * B))))
        K3 = [[d["P4"], d["P6"], B * d["P3"]], [d["H6"], d["H4"], B * d["H3"]],
              [B * d["A6"], B * d["A4"], B * B * d["A3"]]]
        C3 = [[d["P1"], d["P5"], B * d["P2"]], [d["H5"], d["H1"], B * d["H2"]],
              [B * d["A5"], B * d["A1"], B * B * d["A2"]]]
        # harmonic motion, K = w B / U: e.g. q B [K H1 y'/U + K^2 H4 y/B]
        # = 1/2 rho B^2 w^2 (H4 + i H1) y (y' = i w y)
        aero = w * w * sum((K3[i][j] + 1j * C3[i][j]) * G[i][j]
                           for i in range(3) for j in range(3))
        out.append(st.stiffness - w * w * st.mass + 1j * w * st.damping
                   - 0.5 * rho * B * B * aero)
    return np.array(out)


def response_psd(name, f, U, H=None):
    """One-sided PSD [m^2/Hz, rad^2/Hz] of each named response at ``f`` from the public
    pieces: ``H S_ff H^*`` (``H`` the model's frequency response unless given)."""
    buf = buffeting(name)
    if H is None:
        H = buf.frequency_response(f, U)
    Sqq = np.einsum("fij,fjk,flk->fil", H, buf.load_psd(f, U), H.conj()).real
    out = {}
    nodes = NODES_2A if name == "iabse-2a" else None
    for label, shp in node_shapes(buf.structure, nodes):
        for comp, c in COMPONENT.items():
            row = shp[c]
            out[comp + label] = np.einsum("i,fij,j->f", row, Sqq, row)
    return out


def exact_H(name, f, U):
    """Frequency response from the inputs (``force_signs * Q``) with the derivatives."""
    buf, case = buffeting(name), read_bridge_case(name)
    Z = impedance_from_derivatives(buf.structure, case.aerodynamics, buf.rho, f, U)
    return np.linalg.inv(Z) * buf.structure.force_signs[None, None, :]


def in_report_units(key, values):
    return values * HALF_B ** 2 if key.startswith("torsion") else values


# --------------------------------------------------------------------------- step 1.1c

# test_mean_speed_45 of wawi tests/test_IABSE_step11c.py: 45 m/s, 0.278 Hz
F_11C = 0.278
S_WIND_11C = {"u": 7.2139, "w": 5.2599}  # [m^2/s^2/Hz]
# the load matrix 1/2 rho V B chi(fB/V) [[2 (D/B) Cd, (D/B) dCd - Cl], [2 Cl, dCl + (D/B) Cd],
# [2 B Cm, B dCm]] on (u, w) ("BqBq" in wawi), 2-4 significant digits
BQ_11C = np.array([[0.0088, 0.0116], [0.0076, 0.2536], [0.099, 2.0687]]) * 1e4
# the diagonal of the impedance [N/m/m, N m/rad/m]; unchanged by the coordinates' signs
Z_11C = {"lateral": (-6.74 + 0.11j) * 1e4, "vertical": (-6.25 + 0.80j) * 1e4,
         "torsion": (-158.52 + 79.71j) * 1e4}

# test_response_spectra of the same file at 45 m/s (3 significant digits; the response PSD
# S_exp of test_mean_speed_45 at 0.278 Hz is the 0.278 Hz column to its 1-2 digits)
F_RS_11C = np.array([0.001, 0.01, 0.052, 0.1, 0.2, 0.234, 0.278, 0.3, 0.35])
RS_11C_45 = {
    "lateral": [1.16E+00, 1.10E+00, 4.02E+02, 1.74E-02, 3.07E-04, 2.02E-04, 2.56E-05, 1.55E-05,
                5.92E-06],
    "vertical": [2.58E+00, 2.55E+00, 3.56E+00, 1.74E+01, 2.18E-01, 2.11E-01, 2.03E-03, 1.45E-03,
                 1.08E-03],
    "torsion": [6.12E-02, 5.91E-02, 4.50E-02, 2.94E-04, 1.95E-01, 1.11E+00, 1.89E-01, 5.54E-02,
                9.36E-03],  # [m^2/Hz]
}

# test_RMS_response of the same file: lateral, vertical [m], torsion * B/2 [m]. The 45 m/s
# lateral value is wawi's from the report's spectral plot (its table is wrong, wawi notes).
RMS_11C = {15.0: (0.0952, 0.173, 0.0211), 30.0: (0.4319, 0.5596, 0.1134),
           45.0: (0.99, 0.9888, 0.2984), 60.0: (1.7349, 1.5557, 0.7181)}
# tolerance: wawi's 15 % ("5-15 % std reported in the paper", 10-20 % for torsion), the
# scatter of the benchmark's participants
RMS_TOL_11C = 0.15
# measured with the default (per-entry) model: all twelve within 7.1 % (vertical at 15
# m/s). The two-lag Roger fit, the default before, was outside RMS_TOL_11C at 15 m/s
# (lateral 0.1341, vertical 0.2392) and 60 m/s (lateral 1.4591): strict xfails until the
# per-entry fit passed them.


def test_11c_wind_spectra():
    # The report's one-point spectra (5 digits); measured 0.003 % (u), 0.04 % (w): the
    # tolerance allows for the four-digit constants of von Karman's w spectrum.
    buf = buffeting("iabse-1.1c")
    for comp, ref in S_WIND_11C.items():
        ours = float(buf.turbulence.psd(comp, np.array([F_11C]), 45.0)[0])
        assert ours == pytest.approx(ref, rel=2e-3), comp


def test_11c_load_psd():
    # One strip: S_ff = Bq diag(Su, Sw) Bq^T. Measured 0.4 % (drag), 0.01 % (lift), 0.04 %
    # (moment); the tolerance is the rounding of the report's 88 and 116 (+-0.6 %, squared).
    ref = np.diag(BQ_11C @ np.diag(list(S_WIND_11C.values())) @ BQ_11C.T)
    ours = np.diag(buffeting("iabse-1.1c").load_psd(np.array([F_11C]), 45.0)[0])
    np.testing.assert_allclose(ours, ref, rtol=1.5e-2)


def _impedance_library(buf, f, U):
    # H maps force_signs * Q to q, so Z = diag(force_signs) H^-1
    return buf.structure.force_signs[:, None] * np.linalg.inv(buf.frequency_response([f], U)[0])


@pytest.mark.parametrize("comp", list(Z_11C))
def test_11c_impedance_from_derivatives(comp):
    # The case's structure and derivatives (torsion sign, heave sign) are the report's:
    # measured within 0.1 %; tolerance wawi's 1 %.
    buf, case = buffeting("iabse-1.1c"), read_bridge_case("iabse-1.1c")
    Z = impedance_from_derivatives(buf.structure, case.aerodynamics, buf.rho, [F_11C], 45.0)[0]
    c = COMPONENT[comp]
    assert abs(Z[c, c] - Z_11C[comp]) <= 1e-2 * abs(Z_11C[comp])


@pytest.mark.parametrize("comp", ["lateral"] + [
    pytest.param(comp, marks=pytest.mark.xfail(strict=True, reason=(
        f"{DEFAULT_FIT}: Z_{comp} at 0.278 Hz, 45 m/s is {ours} e4 against {Z_11C[comp] / 1e4} "
        f"e4 ({err} off); the derivatives give the report's within 0.1 %")))
    for comp, ours, err in [("vertical", "-6.10+0.70j", "2.8 %"),
                            ("torsion", "-151.96+79.13j", "3.7 %")]])
def test_11c_impedance(comp):
    # wawi's 1 % (the report gives 3-5 digits). Measured: lateral -6.70+0.07j e4, 0.84 %
    # off (the two-lag Roger fit: -6.73+0.01j, 1.5 %)
    Z = _impedance_library(buffeting("iabse-1.1c"), F_11C, 45.0)
    c = COMPONENT[comp]
    assert abs(Z[c, c] - Z_11C[comp]) <= 1e-2 * abs(Z_11C[comp])


@pytest.mark.parametrize("comp", list(RS_11C_45))
def test_11c_spectra_45_from_derivatives(comp):
    # The library's load spectra through the derivatives' impedance: measured within 0.4 %;
    # tolerance 1 % (the report's 3 digits round by up to 0.5 %). 0.001 Hz is left out:
    # U_red = 1450 is beyond the padded table (500), where the source extrapolates differently.
    f = F_RS_11C[1:]
    ours = in_report_units(comp, response_psd("iabse-1.1c", f, 45.0,
                                              H=exact_H("iabse-1.1c", f, 45.0))[comp])
    np.testing.assert_allclose(ours, RS_11C_45[comp][1:], rtol=1e-2)


@pytest.mark.parametrize("comp", [
    pytest.param(comp, marks=pytest.mark.xfail(strict=True, reason=(
        f"{DEFAULT_FIT}: 1.1c {comp} PSD at 45 m/s up to {worst} off the report (at {where} "
        f"Hz); with the derivatives within 0.4 %")))
    for comp, worst, where in [("lateral", "+33 %", "0.234"), ("vertical", "-15 %", "0.278"),
                               ("torsion", "+46 %", "0.1")]])
def test_11c_spectra_45(comp):
    # wawi's 5 %
    ours = in_report_units(comp, response_psd("iabse-1.1c", F_RS_11C, 45.0)[comp])
    np.testing.assert_allclose(ours, RS_11C_45[comp], rtol=5e-2)


@pytest.mark.parametrize("U, comp", [(U, comp) for U in RMS_11C for comp in COMPONENT])
def test_11c_rms(U, comp):
    r = spectral("iabse-1.1c", U)
    ours = r.rms[comp] * (HALF_B if comp == "torsion" else 1.0)
    assert ours == pytest.approx(RMS_11C[U][COMPONENT[comp]], rel=RMS_TOL_11C)


# --------------------------------------------------------------------------- step 2a

NODES_2A = (0.0, -400.0)  # wawi's nodes 36 and 26 [m]

# test_RMS_response of wawi tests/test_IABSE_step2a.py: (lateral, vertical, torsion * B/2)
# [m] at midspan, then at the quarter span
RMS_2A = {15.0: (0.019, 0.058, 0.009, 0.015, 0.078, 0.006),
          30.0: (0.128, 0.238, 0.051, 0.091, 0.296, 0.035),
          45.0: (0.316, 0.508, 0.150, 0.225, 0.563, 0.103),
          60.0: (0.557, 0.879, 0.417, 0.413, 0.880, 0.273)}
RMS_KEYS_2A = ("lateral@0", "vertical@0", "torsion@0",
               "lateral@-400", "vertical@-400", "torsion@-400")
# tolerance: wawi's, 15 % (20 % for the quarter-span torsion), the participants' scatter;
# measured with the default model: the worst is 10.2 % (lateral at 15 m/s; 0.019 has two
# digits), as with the derivatives' impedance (10.1 %)
RMS_TOL_2A = {key: 0.20 if key == "torsion@-400" else 0.15 for key in RMS_KEYS_2A}

# test_RS_spectra of the same file at 45 m/s: PSDs [m^2/Hz] (torsion times (B/2)^2) at the
# first len(...) of these frequencies [Hz]
F_RS_2A = np.array([0.086, 0.1, 0.123, 0.142, 0.151, 0.179, 0.2, 0.236, 0.247, 0.262, 0.278,
                    0.283, 0.3, 0.379])
RS_2A_45 = {
    "vertical@0": [2.5816E+00, 3.9291E+00, 1.2792E+00, 8.3683E-01, 3.6548E-01, 6.1153E-02,
                   2.5616E-02],
    "torsion@0": [9.7440E-03, 4.1529E-03, 1.1582E-02, 1.2131E-02, 1.2402E-02, 1.4801E-02,
                  2.0026E-02, 9.3995E-02, 3.5115E-01, 2.9514E-01, 3.1238E-02, 2.0048E-02,
                  6.3728E-03],
    "vertical@-400": [5.7483E+00, 2.3605E+00, 7.0894E-01, 4.9097E-01, 2.1767E-01, 3.9699E-02,
                      1.7792E-02],
    "torsion@-400": [4.0150E-03, 3.5677E-03, 4.8657E-03, 5.4711E-03, 5.5522E-03, 6.1715E-03,
                     7.8843E-03, 3.2631E-02, 1.1894E-01, 1.0044E-01, 1.1859E-02, 8.1749E-03,
                     3.9972E-03, 1.5413E-02],
}
# tolerance: wawi's 10 % (vertical) and 20 % (torsion; wawi has 35 % at the quarter span).
# With the derivatives' impedance: vertical within 8.2 %, torsion within 11.4 % (midspan)
# and 13.8 % (quarter span, 0.379 Hz). The rest is the span integral of the loads at the
# torsional frequencies, where the w coherence length V / (Cw f) ~ 28 m is shorter than the
# elements (up to 52 m): lumping at the 71 nodes (gauss=0, wawi's way) puts the torsion
# PSD 2-31 % ABOVE the report (hence wawi's 35 %), the converged integral (the default,
# Gauss points on 4 parts of every element) up to 14 % below; the report lies between.
RS_TOL_2A = {"vertical@0": 0.10, "torsion@0": 0.20, "vertical@-400": 0.10,
             "torsion@-400": 0.20}


@pytest.mark.parametrize("U, key", [(U, key) for U in RMS_2A for key in RMS_KEYS_2A])
def test_2a_rms(U, key):
    r = spectral("iabse-2a", U)
    ours = r.rms[key] * (HALF_B if key.startswith("torsion") else 1.0)
    assert ours == pytest.approx(RMS_2A[U][RMS_KEYS_2A.index(key)], rel=RMS_TOL_2A[key])


@pytest.mark.parametrize("key", list(RS_2A_45))
def test_2a_spectra_45_from_derivatives(key):
    # The load spectra (coherence, admittance, span integral) through the derivatives'
    # impedance; tolerances RS_TOL_2A.
    f = F_RS_2A[:len(RS_2A_45[key])]
    ours = in_report_units(key, response_psd("iabse-2a", f, 45.0, H=exact_H("iabse-2a", f, 45.0))[key])
    np.testing.assert_allclose(ours, RS_2A_45[key], rtol=RS_TOL_2A[key])


@pytest.mark.parametrize("key", list(RS_2A_45))
def test_2a_spectra_45(key):
    # the default model; measured: vertical within 8.3 %, torsion within 13.9 %
    f = F_RS_2A[:len(RS_2A_45[key])]
    ours = in_report_units(key, response_psd("iabse-2a", f, 45.0)[key])
    np.testing.assert_allclose(ours, RS_2A_45[key], rtol=RS_TOL_2A[key])


@pytest.mark.parametrize("name", ["iabse-1.1c", "iabse-2a"])
def test_spectral_psd_is_the_pieces(name):
    # Buffeting.spectral's own PSD (its grid, interpolated) agrees with H S_ff H^* at the
    # report's frequencies: measured within 0.9 % (1.1c) and 0.5 % (2a)
    f, keys = (F_RS_11C, list(COMPONENT)) if name == "iabse-1.1c" else (F_RS_2A, list(RS_2A_45))
    r = spectral(name, 45.0)
    pieces = response_psd(name, f, 45.0)
    for key in keys:
        np.testing.assert_allclose(np.interp(f, r.f, r.psd[key]), pieces[key],
                                   rtol=2e-2, err_msg=key)


@pytest.mark.parametrize("name", ["iabse-1.1c", "iabse-2a"])
def test_library_impedance_from_derivatives_is_this_files(name):
    # impedance_from_derivatives above is written from Scanlan & Tomko's forces on purpose,
    # independently of the library's derivative_frequency_response (which reuses the
    # multimode p-k's aerodynamic matrices): the two agree
    from indicial.wind.random_response import derivative_frequency_response

    buf, case = buffeting(name), read_bridge_case(name)
    f = F_RS_11C[1:] if name == "iabse-1.1c" else F_RS_2A
    ours = derivative_frequency_response(buf.structure, case.aerodynamics, buf.rho, f, 45.0)
    ref = exact_H(name, f, 45.0)
    scale = np.abs(ref).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(ours / scale, ref / scale, atol=1e-9)


# --------------------------------------------------------------------------- derivatives


@functools.cache
def spectral_from_derivatives(name: str, U: float):
    buf = buffeting(name)
    nodes = NODES_2A if name == "iabse-2a" else None
    return buf.spectral(U, nodes, aerodynamics="derivatives")


@pytest.mark.parametrize("U", list(RMS_11C))
def test_11c_rms_with_the_derivatives_themselves(U):
    # Buffeting.spectral(aerodynamics="derivatives"): the library's own impedance from the
    # case's derivatives (derivative_frequency_response), no rational fit. Measured: all
    # 12 within 12.0 % (vertical at 15 m/s); the default model: test_11c_rms.
    r = spectral_from_derivatives("iabse-1.1c", U)
    for comp, c in COMPONENT.items():
        ours = r.rms[comp] * (HALF_B if comp == "torsion" else 1.0)
        assert ours == pytest.approx(RMS_11C[U][c], rel=RMS_TOL_11C), comp


@pytest.mark.parametrize("U", list(RMS_2A))
def test_2a_rms_with_the_derivatives_themselves(U):
    # measured: all 24 within 10.2 % (lateral at midspan, 15 m/s), as the default model
    r = spectral_from_derivatives("iabse-2a", U)
    for key, ref in zip(RMS_KEYS_2A, RMS_2A[U]):
        ours = r.rms[key] * (HALF_B if key.startswith("torsion") else 1.0)
        assert ours == pytest.approx(ref, rel=RMS_TOL_2A[key]), key
