"""The paper's full-history solver against the recursive engine (``indicial bench``).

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

All heavy imports happen inside the functions, so that ``indicial bench`` can still set
``--blas-threads`` in the environment before NumPy is loaded (by default it leaves
the environment alone: the library limits its own kernels to one thread, so a user's
default setting is what is measured).
"""

from __future__ import annotations

import os
import platform
import sys
import time

#: Default simulation lengths [steps]: the history solver's range 10^3 .. 10^5, then two
#: lengths where only the recursive engine runs (the budget skips the history one),
#: so that its growth exponent is not set by its fixed setup cost alone.
LENGTHS = (1000, 3000, 10000, 30000, 60000, 100000, 300000, 1000000)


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

    Parameters are those of the command line (see
    :func:`indicial.cli.bench.add_arguments`).
    """
    from ..cases import presets

    if case_key not in presets.CASES:
        raise ValueError(f"--case must be one of {', '.join(presets.CASES)}; got {case_key!r}")
    U, dt, budget, convergence_t_end = _checked(U, dt, budget, repeat, peer_steps,
                                                stream_steps, convergence_t_end)
    case = presets.CASES[case_key]
    runs = _Runs(case.section, case.model, U, presets.RHO, dt)
    dts = [dt * 2.0 ** (1 - k) for k in range(6)]
    progress = progress or Progress(1, enabled=False)
    progress.total = 4 * len(lengths) + 3 + len(dts) * len(_SCHEMES)

    runs.recursive(100)  # warm up imports and caches
    runs.history(100)
    rows = _length_rows(runs, lengths, repeat, budget, progress)
    fits = _exponents(rows)
    peer = _peer(runs.sec, runs.model, U, runs.rho, dt, peer_steps)
    progress.step(f"control.forced_response n={peer_steps}")
    streaming = _streaming(runs, stream_steps, progress)
    convergence = _convergence(runs, dts, convergence_t_end, progress)
    blas = blas_comparison(blas_repeat, min(stream_steps, 10**6)) if blas_repeat > 0 else None
    return {
        "config": _config(case_key, case, runs, budget, repeat),
        "lengths": rows,
        "exponents": fits,
        "peer": peer,
        "streaming": streaming,
        "convergence": convergence,
        "blas_threads": blas,
    }


def _config(case_key, case, runs, budget, repeat) -> dict:
    """What was measured, and on what versions and machine."""
    import control
    import numpy as np
    import scipy

    U, dt = runs.U, runs.dt
    return {
        "case": case_key, "description": case.description, "U": U, "dt": dt,
        "rho": runs.rho, "x0": list(runs.x0),
        "history": "RK4, full-history rectangular-rule convolutions",
        "recursive": "exact discretisation (expm), blocked recurrence",
        "difference": "max |alpha_history - alpha_recursive| / max |alpha_recursive|",
        "budget": budget, "repeat": repeat,
        "blas_threads_env": os.environ.get("OPENBLAS_NUM_THREADS"),
        "numpy": np.__version__, "scipy": scipy.__version__,
        "control": control.__version__, "python": platform.python_version(),
        "machine": platform.machine(), "cpu_count": os.cpu_count(),
    }


#: the history solver's integrators of the convergence table: (integrator, Newmark beta)
_SCHEMES = (("rk4", None), ("newmark", 1.0 / 6.0), ("newmark", 0.25))


def _checked(U, dt, budget, repeat, peer_steps, stream_steps, convergence_t_end):
    """The checked ``U``, ``dt``, ``budget`` and ``convergence_t_end``."""
    from .._support import checks as _checks

    U = _checks.positive("U", U)
    dt = _checks.positive("dt", dt)
    budget = _checks.positive("budget", budget)
    if repeat < 1:
        raise ValueError(f"--repeat must be >= 1, got {repeat!r}")
    for name, v in (("peer-steps", peer_steps), ("stream-steps", stream_steps)):
        if v < 10:
            raise ValueError(f"--{name} must be >= 10, got {v!r}")
    return U, dt, budget, _checks.positive("convergence-t-end", convergence_t_end)


class _Runs:
    """The benchmark's case released twisted: each solver on ``n`` steps of ``dt``."""

    x0 = (0.0, 0.01, 0.0, 0.0)

    def __init__(self, sec, model, U, rho, dt):
        self.sec, self.model, self.U, self.rho, self.dt = sec, model, U, rho, dt

    def recursive(self, n):
        from ..analysis.response import simulate

        return simulate(self.sec, self.model, self.U, self.rho, n * self.dt, self.dt, self.x0)

    def streamed(self, n, speed=None):
        """The largest |alpha| of a streamed run (chunks reduced on the fly)."""
        import numpy as np

        from ..analysis.response import stream

        peak = 0.0
        for piece in stream(self.sec, self.model, self.U if speed is None else speed, self.rho,
                            n * self.dt, self.dt, self.x0, chunk=1 << 13):
            peak = max(peak, float(np.abs(piece.alpha).max()))
        return peak

    def history(self, n):
        from ..analysis.history import simulate_history

        return simulate_history(self.sec, self.model, self.U, self.rho, n * self.dt, self.dt,
                                self.x0)


def _length_rows(runs, lengths, repeat, budget, progress) -> list[dict]:
    """Per length: times, peak memory and difference of both solvers.

    The history solver is skipped where its time, predicted from the last length as
    ``n^2``, would take it over ``budget``.
    """
    import numpy as np

    rows, spent, last = [], 0.0, None
    for n in lengths:
        t_rec, reps_rec, r = _median_time(lambda: runs.recursive(n), repeat)
        progress.step(f"recursive n={n}")
        mem_rec = _peak_memory(lambda: runs.recursive(n))
        mem_stream = _peak_memory(lambda: runs.streamed(n))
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
            t_hist, reps, h = _median_time(lambda: runs.history(n), repeat, max_single=1.0)
            spent += t_hist * reps
            progress.step(f"history n={n} ({t_hist:.3g} s)")
            last = (n, t_hist)
            if spent + 3.0 * t_hist <= budget:  # tracing slows the loop down
                t0 = time.perf_counter()
                row["history_peak_bytes"] = _peak_memory(lambda: runs.history(n))
                spent += time.perf_counter() - t0
            progress.step(f"history memory n={n}")
            scale = max(np.abs(r.alpha).max(), 1e-300)
            row.update(history_time=t_hist, history_repeats=reps, speedup=t_hist / t_rec,
                       max_difference=float(np.abs(h.alpha - r.alpha).max() / scale))
        rows.append(row)
    return rows


def _exponents(rows) -> dict:
    """The growth exponents of time and memory, and the history time's ``a n + c n^2``."""
    import numpy as np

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
    return fits


def _streaming(runs, stream_steps, progress) -> dict:
    """A long streamed run and the floor of its cost.

    The run is made at the flutter onset: a free response that neither decays into
    subnormal numbers (slow arithmetic) nor overflows over 10^7 steps. The floor is the
    plain recursion's n^2 multiply-adds per step, done in one BLAS product of the same
    size (no recursion at all), on one chunk of 2^16 steps.
    """
    import numpy as np

    from .._support import threads as _threads
    from ..analysis.flutter import flutter_onset

    onset = flutter_onset(runs.sec, runs.model, runs.rho)
    U_neutral = onset.U if onset.found else runs.U
    t0 = time.perf_counter()
    mem = _peak_memory(lambda: runs.streamed(stream_steps, U_neutral))
    t_stream_traced = time.perf_counter() - t0
    t_stream, _, _ = _median_time(lambda: runs.streamed(stream_steps, U_neutral), 1)
    progress.step(f"streamed n={stream_steps}")
    n_states = 4 + runs.model.as_load_model().n_states
    rng = np.random.default_rng(0)
    Xf, Pf = rng.standard_normal((1 << 16, n_states)), rng.standard_normal((n_states, n_states))
    with _threads.limited():  # the library's BLAS setting, as the engine it is compared to
        t_floor, _, _ = _median_time(lambda: Xf @ Pf, 5)
    return {
        "steps": stream_steps, "U": U_neutral, "chunk": 1 << 13,
        "time": t_stream, "time_traced": t_stream_traced,
        "peak_bytes": mem, "ns_per_step": 1e9 * t_stream / stream_steps,
        "n_states": n_states,
        "plain_recursion_multiply_adds_per_step": n_states * n_states,
        "floor_ns_per_step": 1e9 * t_floor / (1 << 16),
    }


def _convergence(runs, dts, t_end, progress) -> list[dict]:
    """History against recursive at halving ``dt``, per integrator of :data:`_SCHEMES`."""
    import numpy as np

    from ..analysis.history import simulate_history
    from ..analysis.response import simulate

    convergence, ref_cache = [], {}
    for integrator, beta in _SCHEMES:
        prev = None
        for d in dts:
            if d not in ref_cache:
                ref_cache[d] = simulate(runs.sec, runs.model, runs.U, runs.rho, t_end, d,
                                        runs.x0)
            r = ref_cache[d]
            h = simulate_history(runs.sec, runs.model, runs.U, runs.rho, t_end, d, runs.x0,
                                 integrator=integrator, beta=beta)
            err = float(np.abs(h.alpha - r.alpha).max() / np.abs(r.alpha).max())
            convergence.append({
                "integrator": integrator, "beta": beta, "dt": d, "steps": r.t.size - 1,
                "max_difference": err,
                "ratio_to_previous": None if prev is None else prev / err,
            })
            prev = err
            progress.step(f"convergence {integrator} dt={d:g}")
    return convergence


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
