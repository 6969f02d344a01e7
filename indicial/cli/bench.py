"""``indicial bench``: the paper's full-history solver against the recursive engine.

The measurements are :func:`indicial.workflows.benchmark.benchmark`'s; this module prints
them as a table (or, with ``--json``, one JSON document) and writes them to
``--out``/``bench_time_domain.json``. It imports no NumPy until the run, so that
``--blas-threads`` can still be set in the environment before NumPy is loaded (by
default the environment is left alone: the library limits its own kernels to one
thread, so a user's default setting is what is measured).
"""

from __future__ import annotations

import argparse
import os
import sys

from ..workflows.benchmark import LENGTHS, MIN_FIT_POINTS, Progress, benchmark
from . import _output

RESULT_FILE = "bench_time_domain.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``indicial bench``."""
    parser.add_argument("--case", default="streamlined",
                        help="paper case: streamlined, bluff-1 or bluff-2 (default streamlined)")
    parser.add_argument("--U", type=float, default=11.69,
                        help="wind speed [m/s] (default 11.69, the paper's Fig. 4)")
    parser.add_argument("--dt", type=float, default=1e-3,
                        help="time step [s] (default 1e-3, the paper's)")
    parser.add_argument("--lengths", default=",".join(map(str, LENGTHS)),
                        help="comma-separated numbers of steps (default %(default)s)")
    parser.add_argument("--budget", type=float, default=300.0,
                        help="time budget of the history solver over all lengths [s] "
                             "(default 300)")
    parser.add_argument("--repeat", type=int, default=5,
                        help="timed repeats per length (median; the history solver "
                             "repeats only while a run takes under 1 s) (default 5)")
    parser.add_argument("--peer-steps", type=int, default=10**6,
                        help="steps of the control.forced_response comparison (default 1e6)")
    parser.add_argument("--stream-steps", type=int, default=10**7,
                        help="steps of the streamed run (default 1e7)")
    parser.add_argument("--convergence-t-end", type=float, default=0.5,
                        help="length of the dt-convergence runs [s] (default 0.5)")
    parser.add_argument("--blas-threads", type=int, default=0,
                        help="OpenBLAS/OpenMP threads, set in the environment before NumPy "
                             "is imported (0: leave the environment alone; the library "
                             "limits its own kernels either way) (default 0)")
    parser.add_argument("--blas-repeat", type=int, default=15,
                        help="repeats of the BLAS-threads comparison, each setting in a "
                             "fresh process (0: skip it) (default 15)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--out", default=None,
                        help=f"folder to write {RESULT_FILE} to")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _lengths(text: str) -> list[int]:
    try:
        values = [int(float(v)) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--lengths must be comma-separated integers, got {text!r}") from None
    if not values or any(v < 10 for v in values):
        raise ValueError(f"--lengths must list integers >= 10, got {text!r}")
    return sorted(set(values))


def _fmt(v, spec):
    """``v`` formatted by ``spec``; ``-`` in the same width when it is None."""
    if v is None:
        width = "".join(ch for ch in spec.split(".")[0] if ch.isdigit())
        return "-".rjust(int(width) if width else 1)
    return format(v, spec)


def _table(res: dict) -> str:
    """The results as the text ``indicial bench`` prints."""
    lines = _length_lines(res) + _exponent_lines(res) + _peer_lines(res)
    lines += _convergence_lines(res) + _blas_lines(res.get("blas_threads"))
    return "\n".join(lines)


def _length_lines(res: dict) -> list[str]:
    """The title and one row per simulation length."""
    lines = [
        f"indicial bench: {res['config']['description']}, U = {res['config']['U']:g} m/s, "
        f"dt = {res['config']['dt']:g} s",
        "",
        f"{'steps':>8} {'history s':>10} {'recursive s':>12} {'speedup':>9} "
        f"{'hist MB':>8} {'rec MB':>7} {'stream MB':>9} {'max diff':>9}",
    ]
    for r in res["lengths"]:
        lines.append(
            f"{r['steps']:>8} {_fmt(r['history_time'], '10.4g')} {r['recursive_time']:>12.4g} "
            f"{_fmt(r['speedup'], '9.4g')} "
            f"{_fmt(None if r['history_peak_bytes'] is None else r['history_peak_bytes'] / 1e6, '8.3g')} "
            f"{r['recursive_peak_bytes'] / 1e6:>7.3g} {r['recursive_stream_peak_bytes'] / 1e6:>9.3g} "
            f"{_fmt(r['max_difference'], '9.3g')}"
        )
    for r in res["lengths"]:
        if r["history_skipped"]:
            lines.append(f"  history skipped at {r['steps']} steps: {r['history_skipped']}")
    return lines


def _exponent_lines(res: dict) -> list[str]:
    """The growth exponents and the history time's cost model."""
    e = res["exponents"]
    n_lengths = len(res["lengths"])
    if n_lengths < MIN_FIT_POINTS:
        lines = ["", f"growth exponents: too few lengths to fit ({n_lengths}; give at least "
                     f"{MIN_FIT_POINTS} with --lengths)"]
    else:
        lines = [
            "",
            "growth exponents p (value ~ steps^p): "
            f"history time {_fmt(e['history_time'], '.3g')} (n >= 1e4: "
            f"{_fmt(e['history_time_n_ge_1e4'], '.3g')}), recursive time "
            f"{_fmt(e['recursive_time'], '.3g')} (n >= 1e4: {_fmt(e['recursive_time_n_ge_1e4'], '.3g')}), "
            f"history memory {_fmt(e['history_memory'], '.3g')}, recursive memory "
            f"{_fmt(e['recursive_memory'], '.3g')}, streamed {_fmt(e['recursive_stream_memory'], '.3g')}; "
            f"history between the two largest lengths {_fmt(e['history_time_last_two'], '.3g')}",
        ]
    if e.get("history_time_model"):
        h = e["history_time_model"]
        if h["per_step"] < 0 or h["per_step_squared"] < 0:
            lines.append(f"history time = {h['per_step']:.3g} s n + {h['per_step_squared']:.3g} "
                         f"s n^2: a negative coefficient, so the timings do not follow "
                         f"a n + c n^2 (noise at small n?); not a cost model")
        else:
            lines.append(f"history time = {h['per_step']:.3g} s n + {h['per_step_squared']:.3g} "
                         f"s n^2 (the n^2 term is {100 * h['quadratic_share_at_largest']:.0f} % "
                         f"at the largest length)")
    return lines


def _peer_lines(res: dict) -> list[str]:
    """control.forced_response against the recursive engine, and the streamed run."""
    p = res["peer"]
    d = p["max_relative_difference"]
    s = res["streaming"]
    return [
        "",
        f"peer, {p['steps']} steps of random forces: control.forced_response "
        f"{p['control_time']:.4g} s, recursive {p['recursive_time']:.4g} s, "
        f"speedup {p['speedup']:.3g}; max relative difference "
        + ", ".join(f"{k} {v:.2g}" for k, v in d.items()),
        f"streamed {s['steps']} steps at U = {s['U']:.4g} m/s (onset): {s['time']:.4g} s ({s['ns_per_step']:.3g} ns/step, "
        f"{s['n_states']} states), peak memory {s['peak_bytes'] / 1e6:.3g} MB; floor "
        f"{s['floor_ns_per_step']:.3g} ns/step ({s['plain_recursion_multiply_adds_per_step']} "
        f"multiply-adds per step in one BLAS product)",
    ]


def _convergence_lines(res: dict) -> list[str]:
    """History against recursive at halving dt."""
    lines = [
        "",
        "history vs recursive against dt (first order: ratio ~2 per halving)",
        f"{'integrator':>16} {'dt':>10} {'steps':>7} {'max diff':>10} {'ratio':>6}",
    ]
    for c in res["convergence"]:
        name = c["integrator"] + ("" if c["beta"] is None else f" b={c['beta']:.3g}")
        lines.append(f"{name:>16} {c['dt']:>10.4g} {c['steps']:>7} {c['max_difference']:>10.3g} "
                     f"{_fmt(c['ratio_to_previous'], '6.3g')}")
    return lines


def _blas_lines(b) -> list[str]:
    """The BLAS-threads comparison (none when it was skipped)."""
    if not b:
        return []
    d, s1 = b["default"], b["single"]
    return [
        "",
        f"BLAS threads (medians of {b['repeat']}, a fresh process each): 20 s simulation "
        f"{1e3 * d['simulate_20s']:.3g} ms with the pools' default threads "
        f"{d['pools']} vs {1e3 * s1['simulate_20s']:.3g} ms with OPENBLAS_NUM_THREADS=1 "
        f"(ratio {b['simulate_ratio_default_over_single']:.2f}; without the library's "
        f"thread control {1e3 * d['simulate_20s_uncontrolled']:.3g} ms, ratio "
        f"{b['simulate_ratio_uncontrolled_over_single']:.2f}); {b['stream_steps']} "
        f"streamed steps {d['stream']:.3g} s vs {s1['stream']:.3g} s "
        f"(ratio {b['stream_ratio_default_over_single']:.2f})",
    ]


def run(args: argparse.Namespace) -> int:
    """Run ``indicial bench``; returns the exit status."""
    if args.blas_threads < 0:
        raise ValueError(f"--blas-threads must be >= 0, got {args.blas_threads!r}")
    applied = args.blas_threads > 0 and "numpy" not in sys.modules
    if applied:
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[var] = str(args.blas_threads)
    from .._support import files as _files

    lengths = _lengths(args.lengths)
    # an unusable --out fails now, not after minutes of timing
    out = None if args.out is None else _files.output_dir(args.out)
    progress = Progress(1, enabled=not args.no_progress)
    res = benchmark(args.case, args.U, args.dt, lengths, args.budget, args.repeat,
                    args.peer_steps, args.stream_steps, args.convergence_t_end, progress,
                    args.blas_repeat)
    res["config"]["blas_threads_set_by_bench"] = applied
    if out is not None:
        _files.write_json(out / RESULT_FILE, res)
    lines = [_table(res)]
    if args.out is not None:
        lines.append(f"\nwritten: {os.path.join(args.out, RESULT_FILE)}")
    _output.emit(args, res, lines)
    return 0
