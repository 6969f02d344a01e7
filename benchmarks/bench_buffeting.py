"""Buffeting of IABSE 2a: the covariance (Lyapunov) method against the spectral integral,
and the time method's cost per simulated hour (wind field and response separately).

One run measures, at one wind speed (default 45 m/s):

* the spectral RMS on a reference grid (many points) and on the default grid, and the
  time of each (medians of ``--repeat`` runs);
* the covariance RMS: the time of the first call (fitting the shaping filters and the
  rational coherence model, functions of ``n = f L / V`` only, reused at every other
  speed) and of a call with them fitted (the Lyapunov solution itself), its difference
  from the reference spectral RMS and its reported ``coherence_error`` and
  ``filter_error``;
* the spectral method at equal accuracy: the coarsest of a ladder of grids whose
  largest RMS difference from the reference is no more than the covariance method's,
  and its time (the speed-up the issue asks about);
* the time method per simulated hour: wind-field generation at the load points and
  the response through ``indicial.simulate``, separately, and a Monte Carlo over
  ``--seeds`` records: the sample RMS against the spectral RMS in units of the
  stated standard error.

Usage: ``python benchmarks/bench_buffeting.py [--U 45] [--repeat 3] [--seeds 8]
[--hours 1] [--json]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def _median(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    times.sort()
    return times[len(times) // 2], out


def main(argv=None) -> int:
    import numpy as np

    from indicial.cases.buffeting import read_buffeting_case
    from indicial.analysis.response import simulate
    from indicial.wind.turbulence import simulate_wind

    p = argparse.ArgumentParser(prog="bench_buffeting", description=__doc__.splitlines()[0])
    p.add_argument("--U", type=float, default=45.0)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--seeds", type=int, default=8)
    p.add_argument("--hours", type=float, default=1.0)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    U = args.U
    report = {"U": U}
    bc = read_buffeting_case("iabse-2a")
    buf = bc.buffeting
    nodes = list(buf.nodes)  # the case's: the benchmark's nodes 36 and 26, x = 0 and -400 m
    names = None

    t_ref, ref = _median(lambda: buf.spectral(U, nodes, n_base=1600, n_peak=801), 1)
    t_spec, spec = _median(lambda: buf.spectral(U, nodes), args.repeat)
    names = [k for k in ref.rms if not k.startswith("q:")]
    report["spectral"] = {
        "seconds": t_spec, "n_frequencies": int(spec.f.size),
        "rms": {k: spec.rms[k] for k in names},
        "rel_diff_to_reference": {k: spec.rms[k] / ref.rms[k] - 1 for k in names},
        "reference_seconds": t_ref, "reference_n_frequencies": int(ref.f.size)}
    t0 = time.perf_counter()
    cov = buf.covariance(U, nodes)
    t_first = time.perf_counter() - t0
    t_filters = cov.info["seconds_filters"]
    coherence_error = cov.info["coherence_error"]
    # the Lyapunov solution with the filters fitted, without the error check
    t_cov, cov = _median(lambda: buf.covariance(U, nodes), args.repeat)
    report["covariance"] = {
        "seconds_first_call": t_first, "seconds_filters": t_filters, "seconds_fitted": t_cov,
        "n_states": cov.info["n_states"], "filter_error": cov.info["filter_error"],
        "coherence_error": coherence_error,
        "rms": {k: cov.rms[k] for k in names},
        "rel_diff_to_reference_spectral": {k: cov.rms[k] / ref.rms[k] - 1 for k in names},
        "speedup_vs_spectral_fitted": t_spec / t_cov,
        "speedup_vs_spectral_first_call": t_spec / t_first}
    cov_err = max(abs(cov.rms[k] / ref.rms[k] - 1) for k in names)
    equal = None
    # from the smallest grid spectral() accepts (GRID_MINIMUM, 100 and 51)
    for n_base, n_peak in ((100, 51), (200, 101), (400, 201), (800, 401)):
        t_eq, eq = _median(lambda: buf.spectral(U, nodes, n_base=n_base, n_peak=n_peak),
                           args.repeat)
        err = max(abs(eq.rms[k] / ref.rms[k] - 1) for k in names)
        if err <= cov_err:
            equal = {"n_base": n_base, "n_peak": n_peak, "n_frequencies": int(eq.f.size),
                     "seconds": t_eq, "max_rel_diff": err, "covariance_max_rel_diff": cov_err,
                     "speedup_covariance_fitted": t_eq / t_cov}
            break
    report["spectral_equal_accuracy"] = equal

    # time method, coarser load points (the wind field's memory grows with them)
    coarse = read_buffeting_case("iabse-2a", gauss=2, subdivide=1).buffeting
    duration = 3600.0 * args.hours
    dt = 0.125
    t0 = time.perf_counter()
    wind = simulate_wind(coarse.turbulence, U, coarse._points, duration, dt, seed=0)
    t_wind = time.perf_counter() - t0
    Q = coarse.generalised_forces(wind, U)
    t0 = time.perf_counter()
    simulate(coarse.structure, coarse.model, U, coarse.rho, (Q.shape[1] - 1) * dt, dt, forces=Q)
    t_resp = time.perf_counter() - t0
    spec_c = coarse.spectral(U, nodes)
    z = {k: [] for k in names}
    for seed in range(args.seeds):
        r = coarse.time(U, nodes, duration=duration, dt=dt, seed=seed)
        for k in names:
            se = r.info["rms_standard_error"][k]
            z[k].append((r.rms[k] / spec_c.rms[k] - 1) / se if se > 0 else 0.0)
    report["time"] = {
        "load_points": int(coarse._points.size), "dt": dt, "hours": args.hours,
        "seconds_wind_per_hour": t_wind / args.hours,
        "seconds_response_per_hour": t_resp / args.hours,
        "monte_carlo_seeds": args.seeds,
        "z_mean": {k: float(np.mean(v)) for k, v in z.items()},
        "z_std": {k: float(np.std(v, ddof=1)) if len(v) > 1 else None for k, v in z.items()}}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        s, c, t = report["spectral"], report["covariance"], report["time"]
        print(f"IABSE 2a at U = {U:g} m/s")
        print(f"spectral: {s['seconds']:.2f} s on {s['n_frequencies']} frequencies "
              f"(reference {s['reference_seconds']:.1f} s on {s['reference_n_frequencies']})")
        print(f"covariance: first call {c['seconds_first_call']:.1f} s (filters "
              f"{c['seconds_filters']:.1f} s), fitted {c['seconds_fitted']:.3f} s, "
              f"{c['n_states']} states; speed-up over spectral {c['speedup_vs_spectral_fitted']:.1f}x "
              f"fitted, {c['speedup_vs_spectral_first_call']:.2f}x first call; coherence_error "
              f"{c['coherence_error']:.2g}, filter_error {c['filter_error']:.3f}")
        e = report["spectral_equal_accuracy"]
        if e is None:
            print("spectral at equal accuracy: no grid of the ladder is as accurate")
        else:
            print(f"spectral at equal accuracy (max RMS diff {e['max_rel_diff']:.2%} <= "
                  f"{e['covariance_max_rel_diff']:.2%}): {e['seconds']:.3f} s on "
                  f"{e['n_frequencies']} frequencies; covariance {e['speedup_covariance_fitted']:.0f}x "
                  f"faster")
        for k in names:
            print(f"  {k:14s} ref {ref.rms[k]:.4g}  spectral {s['rel_diff_to_reference'][k]:+.2%}"
                  f"  covariance {c['rel_diff_to_reference_spectral'][k]:+.2%}")
        print(f"time: {t['load_points']} load points, wind {t['seconds_wind_per_hour']:.1f} s and "
              f"response {t['seconds_response_per_hour']:.3f} s per simulated hour; Monte Carlo "
              f"over {t['monte_carlo_seeds']} seeds, (sample - spectral) / s.e.:")
        for k in names:
            print(f"  {k:14s} mean {t['z_mean'][k]:+.2f}  std {t['z_std'][k]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
