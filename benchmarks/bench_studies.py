"""A study of many flutter onsets: Dask's local scheduler against a plain loop.

``--samples`` (1000) Monte Carlo samples of air density and structural damping on a
case (default the paper's streamlined section), each the flutter onset exactly as
``indicial flutter CASE --rho R --damping Z`` computes it, run

* in a plain loop in this process (``scheduler="loop"``),
* on Dask's local ``processes`` scheduler (the default of :func:`indicial.workflows.studies.study`
  when Dask is installed) and on its ``threads`` scheduler,

and the overhead per task: the same runs with an analysis that does nothing
(``(t_dask - t_loop) / samples``). Reports the medians of one run each, the speed-up
on this machine's cores and that every sample gives the same onset.

Usage: ``python benchmarks/bench_studies.py [--samples 1000] [--case streamlined] [--json FILE]``
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from indicial import studies
from indicial.cases.sections import read_case


def nothing(sample):
    return {}


def _run(analysis, samples, scheduler):
    t0 = time.perf_counter()
    res = studies.study(analysis, samples, scheduler=scheduler)
    return time.perf_counter() - t0, res


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--case", default="streamlined")
    parser.add_argument("--seed", type=int, default=2006)
    parser.add_argument("--schedulers", default="processes,threads")
    parser.add_argument("--json", help="write the results to this JSON file")
    args = parser.parse_args(argv)
    case = read_case(args.case)
    samples = studies.monte_carlo(args.samples, args.seed, rho=("uniform", 1.15, 1.30),
                                  damping=("uniform", 0.002, 0.006))
    analysis = studies.flutter_analysis(case)
    studies.study(analysis, samples[:3], scheduler="loop")  # warm up imports

    def say(msg):
        print(msg, file=sys.stderr, flush=True)

    t_loop, loop = _run(analysis, samples, "loop")
    say(f"loop: {t_loop:.3g} s ({1e3 * t_loop / len(samples):.3g} ms per onset)")
    t_loop0, _ = _run(nothing, samples, "loop")
    out = {"case": args.case, "samples": len(samples), "cpu_count": os.cpu_count(),
           "loop_s": t_loop, "loop_ms_per_sample": 1e3 * t_loop / len(samples),
           "failed_loop": len(loop.failed), "schedulers": {}}
    for sched in args.schedulers.split(","):
        t, res = _run(analysis, samples, sched)
        t0, _ = _run(nothing, samples, sched)
        same = all(a["U"] == b["U"] and a["f"] == b["f"] for a, b in zip(res.rows, loop.rows))
        out["schedulers"][sched] = {
            "where": res.scheduler, "seconds": t, "speedup_vs_loop": t_loop / t,
            "overhead_ms_per_sample": 1e3 * (t0 - t_loop0) / len(samples),
            "empty_study_s": t0, "same_onsets_as_loop": same, "failed": len(res.failed),
        }
        say(f"{res.scheduler}: {t:.3g} s, speed-up {t_loop / t:.2f}, overhead "
            f"{1e3 * (t0 - t_loop0) / len(samples):.3g} ms per sample, same onsets {same}")
    print(f"{len(samples)} flutter onsets of {args.case} on {os.cpu_count()} cores: loop "
          f"{t_loop:.3g} s ({out['loop_ms_per_sample']:.3g} ms each)")
    for sched, r in out["schedulers"].items():
        print(f"  {r['where']:<16} {r['seconds']:.3g} s, speed-up {r['speedup_vs_loop']:.2f}, "
              f"overhead {r['overhead_ms_per_sample']:.3g} ms per sample (empty study "
              f"{r['empty_study_s']:.3g} s), same onsets as the loop: {r['same_onsets_as_loop']}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
