"""``indicial bench``: the paper's full-history solver against the recursive engine.

What is measured, in one run, on one of the paper's cases (free response released
twisted, at a wind speed below flutter):

* per simulation length (default 10^3 .. 10^5 steps, and 3 10^5, 10^6 for the
  recursive engine alone): median wall time of the
  history solver (:mod:`indicial.analysis.history`, RK4 with full-history convolutions) and of
  the recursive engine (:mod:`indicial.analysis.response`), their peak memory (``tracemalloc``,
  in a separate run so that tracing does not distort the times), the recursive
  engine's peak memory when streaming (chunks reduced on the fly), and the largest
  difference between the two responses; the history solver is skipped at the lengths
  its predicted time would take it over a time budget;
* the fitted exponents ``p`` of ``time ~ n^p`` and ``memory ~ n^p``;
* the peer: ``control.forced_response`` of the same system with random forces on
  10^6 steps against the recursive engine (same first-order hold, identical results);
* the convergence table: history vs recursive at halving ``dt`` for RK4 and
  Newmark-beta (``beta = 1/6, 1/4``) - first order, the rectangular rule;
* a streamed run of 10^7 steps (at the flutter onset, a free response that stays
  finite and clear of subnormal numbers): time and peak memory, and the floor, the
  plain recursion's ``n^2`` multiply-adds per step done as one BLAS product.

* BLAS threads: the 20 s streamlined simulation and a 10^6-step stream, each setting
  in a fresh process - the pools' default threads and ``OPENBLAS_NUM_THREADS=1`` -
  with the library's own thread control (:mod:`indicial._support.threads`, the default) and
  without it (``set_blas_threads(None)``, for reference).

All heavy imports happen inside the functions, so that ``run`` can still set
``--blas-threads`` in the environment before NumPy is loaded (by default it leaves
the environment alone: the library limits its own kernels to one thread, so a user's
default setting is what is measured).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

#: Default simulation lengths [steps]: the history solver's range 10^3 .. 10^5, then two
#: lengths where only the recursive engine runs (the budget skips the history one),
#: so that its growth exponent is not set by its fixed setup cost alone.
LENGTHS = (1000, 3000, 10000, 30000, 60000, 100000, 300000, 1000000)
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


class Progress:
    """A one-line progress bar on stderr (a line per update when not a terminal)."""

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total = max(int(total), 1)
        self.done = 0
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.tty = getattr(self.stream, "isatty", lambda: False)()

    def step(self, label: str, amount: int = 1) -> None:
        self.done = min(self.total, self.done + amount)
        if not self.enabled:
            return
        width = 30
        filled = int(round(width * self.done / self.total))
        bar = "#" * filled + "." * (width - filled)
        line = f"[{bar}] {self.done}/{self.total} {label}"
        if self.tty:
            self.stream.write("\r" + line[:100].ljust(100))
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def _median_time(fn, repeat: int, max_single: float | None = None):
    import statistics

    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        if max_single is not None and times[-1] > max_single:
            break
    return statistics.median(times), len(times), result


def _peak_memory(fn) -> int:
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return int(tracemalloc.get_traced_memory()[1])
    finally:
        tracemalloc.stop()


#: the fewest lengths a growth law is fitted to: through two points any line fits exactly,
#: so timing noise at small n gives exponents like -1 with nothing to show it
MIN_FIT_POINTS = 3


def fit_exponent(n, values, min_points: int = MIN_FIT_POINTS) -> float | None:
    """Least-squares ``p`` in ``value ~ n^p`` (None with fewer than ``min_points`` points)."""
    import numpy as np

    pairs = [(a, b) for a, b in zip(n, values) if b is not None and b > 0]
    if len(pairs) < max(min_points, 2):
        return None
    x, y = np.log([p[0] for p in pairs]), np.log([p[1] for p in pairs])
    return float(np.polyfit(x, y, 1)[0])


def benchmark(case_key: str = "streamlined", U: float = 11.69, dt: float = 1e-3,
              lengths=LENGTHS, budget: float = 300.0, repeat: int = 5,
              peer_steps: int = 10**6, stream_steps: int = 10**7,
              convergence_t_end: float = 0.5, progress: Progress | None = None,
              blas_repeat: int = 15) -> dict:
    """Run every measurement and return the results as a JSON-ready dict.

    Parameters are those of the command line (see :func:`add_arguments`).
    """
    import numpy as np

    from .._support import checks as _checks
    from ..cases import presets
    from ..analysis.history import simulate_history
    from ..analysis.response import simulate, stream

    if case_key not in presets.CASES:
        raise ValueError(f"--case must be one of {', '.join(presets.CASES)}; got {case_key!r}")
    U = _checks.positive("U", U)
    dt = _checks.positive("dt", dt)
    budget = _checks.positive("budget", budget)
    if repeat < 1:
        raise ValueError(f"--repeat must be >= 1, got {repeat!r}")
    for name, v in (("peer-steps", peer_steps), ("stream-steps", stream_steps)):
        if v < 10:
            raise ValueError(f"--{name} must be >= 10, got {v!r}")
    convergence_t_end = _checks.positive("convergence-t-end", convergence_t_end)
    case = presets.CASES[case_key]
    sec, model, rho = case.section, case.model, presets.RHO
    x0 = (0.0, 0.01, 0.0, 0.0)
    dts = [dt * 2.0 ** (1 - k) for k in range(6)]
    schemes = (("rk4", None), ("newmark", 1.0 / 6.0), ("newmark", 0.25))
    progress = progress or Progress(1, enabled=False)
    progress.total = 4 * len(lengths) + 3 + len(dts) * len(schemes)

    def recursive(n):
        return simulate(sec, model, U, rho, n * dt, dt, x0)

    def streamed(n, speed=U):
        peak = 0.0
        for piece in stream(sec, model, speed, rho, n * dt, dt, x0, chunk=1 << 13):
            peak = max(peak, float(np.abs(piece.alpha).max()))
        return peak

    def history(n):
        return simulate_history(sec, model, U, rho, n * dt, dt, x0)

    recursive(100)  # warm up imports and caches
    history(100)

    rows, spent, last = [], 0.0, None
    for n in lengths:
        t_rec, reps_rec, r = _median_time(lambda: recursive(n), repeat)
        progress.step(f"recursive n={n}")
        mem_rec = _peak_memory(lambda: recursive(n))
        mem_stream = _peak_memory(lambda: streamed(n))
        progress.step(f"memory n={n}")
        predicted = None if last is None else last[1] * (n / last[0]) ** 2
        row = {
            "steps": n, "recursive_time": t_rec, "recursive_repeats": reps_rec,
            "recursive_peak_bytes": mem_rec, "recursive_stream_peak_bytes": mem_stream,
            "history_time": None, "history_repeats": 0, "history_peak_bytes": None,
            "speedup": None, "max_difference": None, "history_skipped": None,
        }
        if predicted is not None and spent + 2.0 * predicted > budget:
            row["history_skipped"] = (f"predicted {predicted:.3g} s (time ~ n^2 from "
                                      f"n={last[0]}) would exceed the {budget:g} s budget")
            progress.step(f"history n={n} skipped", 2)
        else:
            t_hist, reps, h = _median_time(lambda: history(n), repeat, max_single=1.0)
            spent += t_hist * reps
            progress.step(f"history n={n} ({t_hist:.3g} s)")
            last = (n, t_hist)
            if spent + 3.0 * t_hist <= budget:  # tracing slows the loop down
                t0 = time.perf_counter()
                row["history_peak_bytes"] = _peak_memory(lambda: history(n))
                spent += time.perf_counter() - t0
            progress.step(f"history memory n={n}")
            scale = max(np.abs(r.alpha).max(), 1e-300)
            row.update(history_time=t_hist, history_repeats=reps, speedup=t_hist / t_rec,
                       max_difference=float(np.abs(h.alpha - r.alpha).max() / scale))
        rows.append(row)

    ns = [r["steps"] for r in rows]
    big = [r for r in rows if r["steps"] >= 10000]
    fits = {
        "history_time": fit_exponent(ns, [r["history_time"] for r in rows]),
        "history_time_n_ge_1e4": fit_exponent([r["steps"] for r in big],
                                              [r["history_time"] for r in big]),
        "recursive_time": fit_exponent(ns, [r["recursive_time"] for r in rows]),
        "recursive_time_n_ge_1e4": fit_exponent([r["steps"] for r in big],
                                                [r["recursive_time"] for r in big]),
        "history_time_last_two": fit_exponent(
            [r["steps"] for r in rows if r["history_time"]][-2:],
            [r["history_time"] for r in rows if r["history_time"]][-2:], min_points=2),
        "history_memory": fit_exponent(ns, [r["history_peak_bytes"] for r in rows]),
        "recursive_memory": fit_exponent(ns, [r["recursive_peak_bytes"] for r in rows]),
        "recursive_stream_memory": fit_exponent(ns, [r["recursive_stream_peak_bytes"]
                                                     for r in rows]),
    }

    timed = [(r["steps"], r["history_time"]) for r in rows if r["history_time"]]
    if len(timed) >= MIN_FIT_POINTS:
        # time = a n + c n^2: per-step overhead and the convolution's quadratic cost
        nn = np.array([p[0] for p in timed], dtype=float)
        tt = np.array([p[1] for p in timed])
        (a, c), *_ = np.linalg.lstsq(np.c_[nn, nn * nn] / tt[:, None], np.ones(nn.size),
                                     rcond=None)  # relative least squares
        fits["history_time_model"] = {"per_step": float(a), "per_step_squared": float(c),
                                      "quadratic_share_at_largest": float(
                                          c * nn[-1] ** 2 / (a * nn[-1] + c * nn[-1] ** 2))}
    else:
        fits["history_time_model"] = None

    peer = _peer(sec, model, U, rho, dt, peer_steps)
    progress.step(f"control.forced_response n={peer_steps}")

    # The long streamed run is made at the flutter onset: a free response that neither
    # decays into subnormal numbers (slow arithmetic) nor overflows over 10^7 steps.
    from ..analysis.flutter import flutter_onset

    onset = flutter_onset(sec, model, rho)
    U_neutral = onset.U if onset.found else U
    t0 = time.perf_counter()
    mem = _peak_memory(lambda: streamed(stream_steps, U_neutral))
    t_stream_traced = time.perf_counter() - t0
    t_stream, _, _ = _median_time(lambda: streamed(stream_steps, U_neutral), 1)
    progress.step(f"streamed n={stream_steps}")
    n_states = 4 + model.as_load_model().n_states
    # The floor: the plain recursion's n^2 multiply-adds per step, done in one BLAS
    # product of the same size (no recursion at all), on one chunk of 2^16 steps.
    rng = np.random.default_rng(0)
    Xf, Pf = rng.standard_normal((1 << 16, n_states)), rng.standard_normal((n_states, n_states))
    from .._support import threads as _threads

    with _threads.limited():  # the library's BLAS setting, as the engine it is compared to
        t_floor, _, _ = _median_time(lambda: Xf @ Pf, 5)
    streaming = {
        "steps": stream_steps, "U": U_neutral, "chunk": 1 << 13,
        "time": t_stream, "time_traced": t_stream_traced,
        "peak_bytes": mem, "ns_per_step": 1e9 * t_stream / stream_steps,
        "n_states": n_states,
        "plain_recursion_multiply_adds_per_step": n_states * n_states,
        "floor_ns_per_step": 1e9 * t_floor / (1 << 16),
    }

    convergence = []
    ref_cache = {}
    for integrator, beta in schemes:
        prev = None
        for d in dts:
            if d not in ref_cache:
                ref_cache[d] = simulate(sec, model, U, rho, convergence_t_end, d, x0)
            r = ref_cache[d]
            h = simulate_history(sec, model, U, rho, convergence_t_end, d, x0,
                                 integrator=integrator, beta=beta)
            err = float(np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max())
            convergence.append({
                "integrator": integrator, "beta": beta, "dt": d, "steps": r.t.size - 1,
                "max_difference": err,
                "ratio_to_previous": None if prev is None else prev / err,
            })
            prev = err
            progress.step(f"convergence {integrator} dt={d:g}")

    import control
    import scipy

    blas = blas_comparison(blas_repeat, min(stream_steps, 10**6)) if blas_repeat > 0 else None
    return {
        "config": {
            "case": case_key, "description": case.description, "U": U, "dt": dt, "rho": rho,
            "x0": list(x0), "history": "RK4, full-history rectangular-rule convolutions",
            "recursive": "exact discretisation (expm), blocked recurrence",
            "difference": "max |alpha_history - alpha_recursive| / max |alpha_recursive|",
            "budget": budget, "repeat": repeat,
            "blas_threads_env": os.environ.get("OPENBLAS_NUM_THREADS"),
            "numpy": np.__version__, "scipy": scipy.__version__,
            "control": control.__version__, "python": platform.python_version(),
            "machine": platform.machine(), "cpu_count": os.cpu_count(),
        },
        "lengths": rows,
        "exponents": fits,
        "peer": peer,
        "streaming": streaming,
        "convergence": convergence,
        "blas_threads": blas,
    }


def _peer(sec, model, U, rho, dt, n) -> dict:
    """``control.forced_response`` vs the recursive engine on ``n`` steps of random forces."""
    import control
    import numpy as np

    from ..analysis.response import simulate
    from ..analysis.statespace import state_space

    rng = np.random.default_rng(20060601)
    forces = rng.standard_normal((2, n + 1)) * np.array([[1.0], [0.05]])
    t = np.arange(n + 1) * dt
    x0 = np.zeros(4)
    sys_ = state_space(sec, model, U, rho)
    X0 = np.zeros(sys_.nstates)
    t0 = time.perf_counter()
    ref = control.forced_response(sys_, t, forces, X0)
    t_control = time.perf_counter() - t0
    t_rec, reps, r = _median_time(
        lambda: simulate(sec, model, U, rho, n * dt, dt, x0, forces=forces), 3)
    out = np.asarray(ref.outputs)
    ours = np.vstack([r.y, r.alpha, r.lift, r.moment])
    diff = np.abs(ours - out).max(axis=1) / np.abs(out).max(axis=1)
    return {
        "steps": n, "control_time": t_control, "recursive_time": t_rec,
        "speedup": t_control / t_rec,
        "max_relative_difference": {k: float(v) for k, v in
                                    zip(("y", "alpha", "lift", "moment"), diff)},
        "inputs": "seeded N(0,1) lift [N/m] and N(0, 0.05^2) moment [N m/m], first-order hold",
    }


#: the snippet timed in a fresh process per BLAS setting (the environment decides the
#: pools' threads at import); prints JSON
_BLAS_SNIPPET = r"""
import json, statistics, sys, time
from indicial import presets
from indicial._support import threads as _threads
from indicial.analysis.response import simulate, stream
repeat, steps = int(sys.argv[1]), int(sys.argv[2])
sec, model = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL
x0 = (0.0, 0.01, 0.0, 0.0)
def med(fn):
    fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter(); fn(); ts.append(time.perf_counter() - t0)
    return statistics.median(ts)
def sim():
    simulate(sec, model, 11.69, 1.25, 20.0, 1e-3, x0)
def streamed():
    for piece in stream(sec, model, 15.25, 1.25, steps * 1e-3, 1e-3, x0, chunk=1 << 13):
        pass
out = {"pools": [p["num_threads"] for p in _threads.info()]}
out["simulate_20s"] = med(sim)
out["stream"] = med(streamed)
_threads.set_blas_threads(None)
out["simulate_20s_uncontrolled"] = med(sim)
out["stream_uncontrolled"] = med(streamed)
print(json.dumps(out))
"""


def blas_comparison(repeat: int = 15, stream_steps: int = 10**6) -> dict:
    """The 20 s streamlined simulation (and a stream) under both BLAS settings.

    Each setting runs in a fresh process: ``single`` with ``OPENBLAS_NUM_THREADS=1``
    (and OMP/MKL), ``default`` with those variables removed (the pools' default
    threads, what a user gets). In each, the library's own thread control (the
    default) and, for reference, with it switched off (``set_blas_threads(None)``).
    """
    import json as _json
    import subprocess

    out = {}
    for name in ("default", "single"):
        env = {k: v for k, v in os.environ.items()
               if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                            "INDICIAL_BLAS_THREADS")}
        if name == "single":
            env.update(OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
        proc = subprocess.run([sys.executable, "-c", _BLAS_SNIPPET, str(repeat),
                               str(stream_steps)], env=env, capture_output=True, text=True,
                              check=True)
        out[name] = _json.loads(proc.stdout.strip().splitlines()[-1])
    d, s1 = out["default"], out["single"]
    out["simulate_ratio_default_over_single"] = d["simulate_20s"] / s1["simulate_20s"]
    out["stream_ratio_default_over_single"] = d["stream"] / s1["stream"]
    out["simulate_ratio_uncontrolled_over_single"] = \
        d["simulate_20s_uncontrolled"] / s1["simulate_20s"]
    out["stream_steps"] = stream_steps
    out["repeat"] = repeat
    return out


def _table(res: dict) -> str:
    def fmt(v, spec):
        if v is None:
            width = "".join(ch for ch in spec.split(".")[0] if ch.isdigit())
            return "-".rjust(int(width) if width else 1)
        return format(v, spec)

    lines = [
        f"indicial bench: {res['config']['description']}, U = {res['config']['U']:g} m/s, "
        f"dt = {res['config']['dt']:g} s",
        "",
        f"{'steps':>8} {'history s':>10} {'recursive s':>12} {'speedup':>9} "
        f"{'hist MB':>8} {'rec MB':>7} {'stream MB':>9} {'max diff':>9}",
    ]
    for r in res["lengths"]:
        lines.append(
            f"{r['steps']:>8} {fmt(r['history_time'], '10.4g')} {r['recursive_time']:>12.4g} "
            f"{fmt(r['speedup'], '9.4g')} "
            f"{fmt(None if r['history_peak_bytes'] is None else r['history_peak_bytes'] / 1e6, '8.3g')} "
            f"{r['recursive_peak_bytes'] / 1e6:>7.3g} {r['recursive_stream_peak_bytes'] / 1e6:>9.3g} "
            f"{fmt(r['max_difference'], '9.3g')}"
        )
    for r in res["lengths"]:
        if r["history_skipped"]:
            lines.append(f"  history skipped at {r['steps']} steps: {r['history_skipped']}")
    e = res["exponents"]
    n_lengths = len(res["lengths"])
    if n_lengths < MIN_FIT_POINTS:
        lines += ["", f"growth exponents: too few lengths to fit ({n_lengths}; give at least "
                      f"{MIN_FIT_POINTS} with --lengths)"]
    else:
        lines += [
            "",
            "growth exponents p (value ~ steps^p): "
            f"history time {fmt(e['history_time'], '.3g')} (n >= 1e4: "
            f"{fmt(e['history_time_n_ge_1e4'], '.3g')}), recursive time "
            f"{fmt(e['recursive_time'], '.3g')} (n >= 1e4: {fmt(e['recursive_time_n_ge_1e4'], '.3g')}), "
            f"history memory {fmt(e['history_memory'], '.3g')}, recursive memory "
            f"{fmt(e['recursive_memory'], '.3g')}, streamed {fmt(e['recursive_stream_memory'], '.3g')}; "
            f"history between the two largest lengths {fmt(e['history_time_last_two'], '.3g')}",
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
    p = res["peer"]
    d = p["max_relative_difference"]
    lines += [
        "",
        f"peer, {p['steps']} steps of random forces: control.forced_response "
        f"{p['control_time']:.4g} s, recursive {p['recursive_time']:.4g} s, "
        f"speedup {p['speedup']:.3g}; max relative difference "
        + ", ".join(f"{k} {v:.2g}" for k, v in d.items()),
    ]
    s = res["streaming"]
    lines += [
        f"streamed {s['steps']} steps at U = {s['U']:.4g} m/s (onset): {s['time']:.4g} s ({s['ns_per_step']:.3g} ns/step, "
        f"{s['n_states']} states), peak memory {s['peak_bytes'] / 1e6:.3g} MB; floor "
        f"{s['floor_ns_per_step']:.3g} ns/step ({s['plain_recursion_multiply_adds_per_step']} "
        f"multiply-adds per step in one BLAS product)",
        "",
        "history vs recursive against dt (first order: ratio ~2 per halving)",
        f"{'integrator':>16} {'dt':>10} {'steps':>7} {'max diff':>10} {'ratio':>6}",
    ]
    for c in res["convergence"]:
        name = c["integrator"] + ("" if c["beta"] is None else f" b={c['beta']:.3g}")
        lines.append(f"{name:>16} {c['dt']:>10.4g} {c['steps']:>7} {c['max_difference']:>10.3g} "
                     f"{fmt(c['ratio_to_previous'], '6.3g')}")
    b = res.get("blas_threads")
    if b:
        d, s1 = b["default"], b["single"]
        lines += [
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
    return "\n".join(lines)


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
    if args.json:
        sys.stdout.write(_files.dumps_json(res))
    else:
        print(_table(res))
        if args.out is not None:
            print(f"\nwritten: {os.path.join(args.out, RESULT_FILE)}")
    return 0
