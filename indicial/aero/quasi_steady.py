"""Derivative models from formulas: the benchmark's flat plate and quasi-steady decks.

* :func:`flat_plate_benchmark`: Theodorsen's flat plate, optionally without the pitch
  apparent inertia (the IABSE TG3.1 benchmark's), with its thin-airfoil load model;
* :func:`quasi_steady_derivatives` / :func:`flutterbridge_derivatives`: the 18
  quasi-steady derivatives of a deck from its static coefficients (FlutterBridge_FD,
  Jain, Jones & Scanlan 1996), and :func:`flutterbridge_load_model` the memoryless load
  model with the same derivatives.

Library convention: Scanlan & Tomko's derivatives against ``U_red = U / (f B)``
(:mod:`indicial.aero.derivatives`).
"""

from __future__ import annotations

import math

import numpy as np

from .derivatives import ALL_NAMES, ExactDerivatives


def flat_plate_benchmark(pitch_inertia: bool = False, a: float = 0.0) -> ExactDerivatives:
    """Theodorsen's flat-plate derivatives, optionally without the pitch apparent inertia.

    ``pitch_inertia=True`` is :func:`indicial.theodorsen_derivatives` (complete); the
    default leaves out the ``pi (1/8 + a^2)/8`` of A3* (the ``K^2/32`` of
    ``A3* = pi/(2K^2) (K^2/32 + F - K G/4)``), as the IABSE TG3.1 benchmark's flat plate
    does.
    """
    from .derivatives import theodorsen_derivatives

    full = theodorsen_derivatives(a)
    if pitch_inertia:
        return full
    inertia = math.pi * (0.125 + a * a) / 8

    def evaluate(U_red):
        v = np.array(full.function(U_red), dtype=float)
        v[6] = v[6] - inertia
        return v

    return ExactDerivatives(
        evaluate, source=full.source + ", without the pitch apparent inertia pi(1/8+a^2)/8 "
        "in A3* (the IABSE TG3.1 benchmark's flat plate)", elastic_axis=a)


def _flat_plate_load_model(pitch_inertia: bool, a: float = 0.0):
    from .formulations import thin_airfoil
    from .loads import LoadModel

    model = thin_airfoil(a)
    if pitch_inertia:
        return model
    rate = np.array(model.rate, dtype=float)
    rate[1, 2] = 0.0  # moment from the pitch acceleration: -(pi/2)(1/8 + a^2)
    return LoadModel(terms=model.terms, direct=model.direct, rate=rate,
                     name=model.name + ", without the pitch apparent inertia",
                     elastic_axis=a)


def quasi_steady_derivatives(B: float, D: float, Cd: float, dCd: float, Cl: float,
                             dCl: float, Cm: float, dCm: float,
                             k_theta: float = 0.25) -> ExactDerivatives:
    """Quasi-steady flutter derivatives (all 18) from static coefficients, for decks without tests.

    The slopes are per radian of the angle of attack (nose-up), the drag coefficient
    normalised by the depth ``D``, lift and moment by ``B``; ``k_theta`` places the
    point whose vertical velocity sets the angle of attack (a quarter chord by default).
    The formulas are those of :func:`flutterbridge_derivatives` (Jain, Jones & Scanlan
    1996); as ``U_red -> inf`` they are the flat plate's limits when ``dCl = 2 pi``,
    ``dCm = pi/2`` and the other coefficients are 0 (tested).

    Examples
    --------
    >>> from indicial.aero.quasi_steady import quasi_steady_derivatives
    >>> qs = quasi_steady_derivatives(31.0, 4.0, 0.0, 0.0, 0.0, 6.283185307179586, 0.0, 1.5707963267948966)
    >>> round(float(qs.values(10.0)[0]), 4)  # H1* = -U_red, Theodorsen's with F = 1
    -10.0
    """
    return flutterbridge_derivatives(B, D, Cd, dCd, Cl, dCl, Cm, dCm, k_theta)


def flutterbridge_derivatives(B: float, D: float, Cd: float, dCd: float, Cl: float,
                              dCl: float, Cm: float, dCm: float,
                              k_theta: float = 0.25) -> ExactDerivatives:
    """FlutterBridge_FD's quasi-steady model as the library's 18 derivatives.

    The source's forces on (lateral y downwind, vertical z up, torsion theta nose-up)
    are ``F = U^2 Ka0 q + U Ca0 q'`` (E. Cheynet's FlutterBridge_FD, its
    ``flutterFD.m``); with ``p = y``, ``y_lib = -z``, ``alpha = theta`` and ``v = 1/K =
    U_red/(2 pi)``:
    ``P1 = -2 (D/B) Cd v``, ``P2 = -k ((D/B) dCd - Cl) v``, ``P3 = (D/B) dCd v^2``,
    ``P5 = ((D/B) dCd - Cl) v``, ``H1 = -(dCl + (D/B) Cd) v``,
    ``H2 = k (dCl + (D/B) Cd) v``, ``H3 = -dCl v^2``, ``H5 = 2 Cl v``,
    ``A1 = dCm v``, ``A2 = -k dCm v``, ``A3 = dCm v^2``, ``A5 = -2 Cm v``; P4, P6, H4,
    H6, A4, A6 are zero. ``k = kTheta`` (1/4 in the source).
    """
    r = D / B

    def evaluate(U_red):
        v = np.asarray(U_red, dtype=float) / (2 * math.pi)
        z = np.zeros_like(v)
        vals = {
            "H1": -(dCl + r * Cd) * v, "H2": k_theta * (dCl + r * Cd) * v, "H3": -dCl * v**2,
            "H4": z, "A1": dCm * v, "A2": -k_theta * dCm * v, "A3": dCm * v**2, "A4": z,
            "H5": 2 * Cl * v, "H6": z, "A5": -2 * Cm * v, "A6": z,
            "P1": -2 * r * Cd * v, "P2": -k_theta * (r * dCd - Cl) * v, "P3": r * dCd * v**2,
            "P4": z, "P5": (r * dCd - Cl) * v, "P6": z,
        }
        return np.stack([vals[n] for n in ALL_NAMES])

    return ExactDerivatives(
        evaluate,
        source=(f"quasi-steady (FlutterBridge_FD, Jain, Jones & Scanlan 1996): B = {B:g}, "
                f"D = {D:g}, Cd = {Cd:g}, dCd = {dCd:g}, Cl = {Cl:g}, dCl = {dCl:g}, "
                f"Cm = {Cm:g}, dCm = {dCm:g}, kTheta = {k_theta:g}"),
    )


def flutterbridge_load_model(B: float, D: float, Cd: float, dCd: float, Cl: float,
                             dCl: float, Cm: float, dCm: float, k_theta: float = 0.25):
    """FlutterBridge_FD's quasi-steady model as a memoryless :class:`~indicial.LoadModel`.

    No indicial terms, only the ``direct`` matrix (forces lift up, moment nose-up, drag
    downwind over ``q B^n``; inputs ``w = y'/U``, ``alpha``, ``theta = b alpha'/U``,
    ``v = p'/U``), so that its derivatives are :func:`flutterbridge_derivatives` exactly
    and the state space (:func:`indicial.flutter_onset`) needs no lag states.
    """
    from .loads import LoadModel

    r, k = D / B, k_theta
    direct = np.array([
        [dCl + r * Cd, dCl, -2 * k * (dCl + r * Cd), -2 * Cl],     # lift (up)
        [dCm, dCm, -2 * k * dCm, -2 * Cm],                          # moment (nose-up)
        [r * dCd - Cl, r * dCd, -2 * k * (r * dCd - Cl), -2 * r * Cd],  # drag (downwind)
    ])
    return LoadModel(terms=(), direct=direct, name="quasi-steady (FlutterBridge_FD)")
