"""Full-bridge flutter: the state-space onset against the multimode p-k (IABSE 2a).

The IABSE TG3.1 step 2a bridge (shipped case ``iabse-2a``, 12 modes, measured BB3
derivatives) with a rational load model of ``--lags`` shared lag rates fitted to the
derivatives (:func:`indicial.identify.rational.fit_rational`): times ``flutter_onset`` (the
state space; with and without branch tracking) and ``eigen_flutter`` (p-k with the
measured derivatives, and with the fitted model's own derivatives) at the same
relative tolerance, in one run, and prints medians, their ratio and the state count.
Then the growth of the onset time with the number of modes: 12, 24 and 48 modes made
by repeating the 12 (each copy's frequencies shifted by 0.5 % so that no root is
double).

Usage: ``python benchmarks/bench_bridge.py [--repeat N] [--lags P] [--json FILE]``
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from bench_flutter import _median_time  # same folder: the one timing rule of the benchmarks

from indicial import eigen_flutter, flutter_onset
from indicial.cases.bridges import read_bridge_case
from indicial.identify.rational import fit_rational
from indicial.analysis.statespace import assemble
from indicial.structure.modal import ModalStructure


def repeated(st: ModalStructure, copies: int) -> ModalStructure:
    """The structure's modes repeated ``copies`` times, each copy 0.5 % stiffer."""
    N = st.n_coordinates
    eye = np.eye(copies)
    shift = np.diag(1.005 ** (2 * np.arange(copies)))
    return ModalStructure(
        mass=np.kron(eye, st.mass), damping=np.kron(np.sqrt(shift), st.damping),
        stiffness=np.kron(shift, st.stiffness), shapes=np.tile(st.shapes, (1, 1, copies)) / np.sqrt(copies),
        weights=st.weights, B=st.B, x=st.x,
        branches=tuple(f"{b} #{c + 1}" for c in range(copies) for b in st.branches),
        coordinates=tuple(f"q{j + 1}" for j in range(N * copies)),
    )


def renoded(st: ModalStructure, factor: float) -> ModalStructure:
    """The structure on other deck nodes: every ``1/factor``-th node (factor < 1), or
    ``factor - 1`` nodes linearly interpolated into each element (factor > 1)."""
    import dataclasses

    from indicial.structure.modal import span_weights

    if factor < 1:
        keep = np.unique(np.r_[np.arange(0, st.n_nodes, int(round(1 / factor))), st.n_nodes - 1])
        x, shapes = st.x[keep], st.shapes[keep]
    else:
        k = int(factor)
        x = np.concatenate([np.linspace(a, b, k, endpoint=False) for a, b in zip(st.x[:-1], st.x[1:])]
                           + [st.x[-1:]])
        shapes = np.stack([np.stack([np.interp(x, st.x, st.shapes[:, c, j])
                                     for j in range(st.n_coordinates)], axis=-1)
                           for c in range(3)], axis=1)
    return dataclasses.replace(st, x=x, shapes=shapes, weights=span_weights(x))


def run(repeat: int = 5, lags: int = 2, rtol: float = 1e-6) -> dict:
    case = read_bridge_case("iabse-2a")
    st, fd, rho = case.structure, case.aerodynamics, case.rho
    t_fit, fit = _median_time(lambda: fit_rational(fd, lags, U_red_range=(1.3, 17.0)), repeat)
    model = fit.model
    n_states = assemble(st, model, rho).n_states
    t_ss, ss = _median_time(lambda: flutter_onset(st, model, rho, rtol=rtol), repeat)
    t_ss0, ss0 = _median_time(lambda: flutter_onset(st, model, rho, rtol=rtol, track=False),
                              repeat)
    t_pk, pk = _median_time(lambda: eigen_flutter(st, model, rho, rtol=rtol), repeat)
    t_pkd, pkd = _median_time(
        lambda: eigen_flutter(st, fd, rho, rtol=rtol, extrapolate=True), repeat)
    rows = {
        "case": "iabse-2a", "lags": lags, "n_states": n_states, "fit_s": t_fit,
        "state_space_s": t_ss, "state_space_untracked_s": t_ss0,
        "pk_model_s": t_pk, "pk_data_s": t_pkd,
        "ratio_pk_model_to_state_space": t_pk / t_ss,
        "U_state_space": ss.U, "U_pk_model": pk.U, "U_pk_data": pkd.U,
        "model_vs_data": ss.U / pkd.U - 1,
        "growth": [],
        "nodes": [],
    }
    for factor in (0.5, 1, 2, 4):
        big = st if factor == 1 else renoded(st, factor)
        r = eigen_flutter(big, fd, rho, rtol=rtol, extrapolate=True, n_grid=50)
        rows["nodes"].append({"nodes": big.n_nodes, "U_pk_data": r.U, "f": r.f})
    for copies in (1, 2, 4):
        big = repeated(st, copies)
        n = assemble(big, model, rho).n_states
        t, r = _median_time(lambda: flutter_onset(big, model, rho, rtol=rtol), max(1, repeat // 2))
        t0, _ = _median_time(lambda: flutter_onset(big, model, rho, rtol=rtol, track=False),
                             max(1, repeat // 2))
        rows["growth"].append({"modes": big.n_coordinates, "n_states": n, "tracked_s": t,
                               "untracked_s": t0, "U": r.U})
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--lags", type=int, default=2)
    parser.add_argument("--json", help="also write the results to this JSON file")
    args = parser.parse_args(argv)
    r = run(args.repeat, args.lags)
    print(f"IABSE 2a, rational model with {r['lags']} lags: {r['n_states']} states "
          f"(fit {r['fit_s']:.3f} s)")
    print(f"  state-space onset    {r['state_space_s']:.3f} s  U = {r['U_state_space']:.4f} m/s"
          f"  (untracked sweep {r['state_space_untracked_s']:.3f} s)")
    print(f"  p-k, model's own     {r['pk_model_s']:.3f} s  U = {r['U_pk_model']:.4f} m/s"
          f"  ratio {r['ratio_pk_model_to_state_space']:.1f}x")
    print(f"  p-k, measured data   {r['pk_data_s']:.3f} s  U = {r['U_pk_data']:.4f} m/s"
          f"  (fitted model {100 * r['model_vs_data']:+.2f} %)")
    print("  modes  states  tracked [s]  untracked [s]")
    for g in r["growth"]:
        print(f"  {g['modes']:5d}  {g['n_states']:6d}  {g['tracked_s']:11.3f}  {g['untracked_s']:13.3f}")
    print("  span integral (trapezoid) against node count, p-k on the data:")
    for g in r["nodes"]:
        print(f"  {g['nodes']:5d} nodes  U = {g['U_pk_data']:.4f} m/s  f = {g['f']:.5f} Hz")
    if len(r["growth"]) >= 3:
        m = np.log([g["modes"] for g in r["growth"]])
        for key in ("tracked_s", "untracked_s"):
            slope = np.polyfit(m, np.log([g[key] for g in r["growth"]]), 1)[0]
            print(f"  {key[:-2]} time grows as modes^{slope:.2f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(r, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
