"""Memory (and work) estimated before a run, and runs refused that would not fit.

A time history is held in memory whole unless it is streamed: the recursive engine
keeps ``n / keep_every`` samples of seven signals, the paper's full-history solver
(:mod:`indicial.analysis.history`) keeps every step's state, inputs and memory integrals and
does ``n x lags`` multiply-adds of convolution. A run of ``t_end = 1e5 s`` at
``dt = 1 ms`` would need about 11 GB (recursive) or 50 GB (history) and was found
only when the machine ran out; here it is refused before anything is allocated, with
the option that would fit: :func:`indicial.stream` or ``keep_every`` for the
recursive engine, ``window`` (the fading memory) or the recursive engine for the
history solver.

The budget is :func:`budget`: the smaller of :data:`BUDGET_CAP` (4 GiB) and half the
machine's physical memory. The costs per sample were measured with
:mod:`tracemalloc` (``benchmarks/adversarial.py`` checks them again):

* recursive: 112 bytes per kept sample (seven float64 signals, held twice while the
  chunks are joined) plus one chunk of working memory;
* history: about 500 bytes per step (states as Python tuples, the history of the
  convolution inputs, the memory integrals, the kept signals) plus the kernel,
  ``2 x lags x n_in`` floats; and about 20 ns per step and lag of work;
* buffeting, time method (:func:`check_buffeting_time`): the wind field, some 48
  bytes per sample and load point (its Fourier amplitudes and series; 43-64
  measured on IABSE 2a), and the response, some 96 bytes per simulated step and
  modal coordinate (the forces repeated over the start-up, the recursive engine's
  signals; 84 measured on IABSE 1.1a);
* studies (:func:`check_study`): some 2 KiB per sample (its inputs, its row of
  results, its lines of ``study.csv`` and ``study.json``; 1.94 KiB measured with the
  flutter analysis's outputs and two inputs) and 200 bytes per further input.
"""

from __future__ import annotations

import math
import os

#: Upper limit of the memory a single run may take [bytes].
BUDGET_CAP = 4 * 2**30
#: Recursive engine: bytes per kept sample (7 signals x 8 bytes, twice while joined).
RECURSIVE_BYTES_PER_SAMPLE = 112
#: Recursive engine: working memory of one chunk of :func:`indicial.stream` [bytes].
RECURSIVE_CHUNK_BYTES = 32 * 2**20
#: History solver: bytes per step besides its kernel (measured: 497-505).
HISTORY_BYTES_PER_STEP = 520
#: History solver: the most ``steps x lags`` products of convolution a run may do
#: (about 20 ns each on the machine it was measured on: 1e12 is some 6 hours).
HISTORY_WORK_CAP = 1e12
#: Buffeting, time method: bytes of the wind field per sample and load point.
WIND_BYTES_PER_SAMPLE = 48
#: Buffeting, time method: bytes of the response per simulated step and coordinate.
BUFFETING_BYTES_PER_STEP = 96
#: Studies: bytes per sample (inputs, results, its CSV and JSON lines) ...
STUDY_BYTES_PER_SAMPLE = 2048
#: ... and per input of a sample beyond two.
STUDY_BYTES_PER_INPUT = 200
#: Flutter sweeps: bytes per wind speed and per state squared (eigenvectors, complex)
FLUTTER_BYTES_PER_STATE2 = 48
#: Flutter sweeps: the most wind speeds a sweep may have.
FLUTTER_GRID_CAP = 10**6


class MemoryBudgetError(ValueError):
    """A run that would need more memory (or work) than the budget; one line."""


def physical_memory() -> int | None:
    """The machine's physical memory [bytes], or ``None`` where it cannot be read."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def budget() -> int:
    """The memory a run may take [bytes]: ``min(BUDGET_CAP, physical memory / 2)``."""
    ram = physical_memory()
    return BUDGET_CAP if not ram else min(BUDGET_CAP, ram // 2)


def gib(n: float) -> str:
    """A byte count as ``'1.2 GiB'`` (or MiB below one GiB)."""
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


def _steps(t_end, dt) -> int | None:
    """``floor(t_end / dt)`` as :func:`indicial.analysis.response.time_grid`; None if not numbers."""
    try:
        t_end, dt = float(t_end), float(dt)
    except (TypeError, ValueError):
        return None
    if isinstance(t_end, bool) or not (math.isfinite(t_end) and math.isfinite(dt)) \
            or t_end <= 0 or dt <= 0 or dt > t_end:
        return None
    return int(math.floor(t_end / dt + 1e-6))


def recursive_bytes(n_steps: int, keep_every: int = 1) -> int:
    """Memory of a recursive run of ``n_steps`` steps keeping every ``keep_every``-th."""
    return (n_steps // keep_every + 1) * RECURSIVE_BYTES_PER_SAMPLE + RECURSIVE_CHUNK_BYTES


def history_bytes(n_steps: int, lags: int, n_in: int = 3) -> int:
    """Memory of a history run: per-step records plus the ``2 x lags x n_in`` kernel."""
    return (n_steps + 1) * HISTORY_BYTES_PER_STEP + 2 * lags * n_in * 8 + (n_steps + 1) * n_in * 8


def check_simulate(t_end, dt, method="recursive", *, keep_every=1, window=None,
                   limit: int | None = None) -> None:
    """Refuse a run of :func:`indicial.simulate` that would not fit in memory.

    Arguments that are not valid are let through: the caller's own checks report
    them. Nothing is allocated.

    Raises
    ------
    MemoryBudgetError
        (a :class:`ValueError`) naming the estimate, the budget and the option that
        would fit.

    Examples
    --------
    >>> from indicial._support.memory import check_simulate
    >>> check_simulate(10.0, 1e-3)  # 10^4 steps: fits
    >>> check_simulate(1e5, 1e-3, limit=2**30)
    Traceback (most recent call last):
    ...
    indicial._support.memory.MemoryBudgetError: t_end / dt = 1e+08 steps would keep 1e+08 samples, about 10.5 GiB, above the budget of 1 GiB: keep_every=11 would fit, or indicial.stream(...) holds one chunk at a time
    """
    if method == "history":
        check_history(t_end, dt, window, limit=limit)
        return
    n = _steps(t_end, dt)
    if n is None or isinstance(keep_every, bool) or not isinstance(keep_every, int) \
            or keep_every < 1:
        return
    limit = budget() if limit is None else limit
    need = recursive_bytes(n, keep_every)
    if need <= limit:
        return
    room = max(limit - RECURSIVE_CHUNK_BYTES, RECURSIVE_BYTES_PER_SAMPLE)
    fit = math.ceil((n + 1) * RECURSIVE_BYTES_PER_SAMPLE / room)
    kept = n // keep_every + 1
    raise MemoryBudgetError(
        f"t_end / dt = {n:.3g} steps would keep {kept:.3g} samples, about {gib(need)}, "
        f"above the budget of {gib(limit)}: keep_every={max(fit, keep_every + 1)} would "
        f"fit, or indicial.stream(...) holds one chunk at a time"
    )


def check_history(t_end, dt, window=None, *, n_in: int = 3, limit: int | None = None,
                  work_cap: float = HISTORY_WORK_CAP) -> None:
    """Refuse a run of :func:`indicial.simulate_history` above the memory or work budget.

    Raises
    ------
    MemoryBudgetError
        Naming the estimate and what would fit: a ``window`` (cost ``n x window/dt``)
        or ``method="recursive"`` (memory O(1) per step with :func:`indicial.stream`).

    Examples
    --------
    >>> from indicial._support.memory import check_history
    >>> check_history(10.0, 1e-3)
    >>> check_history(2e3, 1e-3)
    Traceback (most recent call last):
    ...
    indicial._support.memory.MemoryBudgetError: t_end / dt = 2e+06 steps of the full-history solver would do 4e+12 steps x lags of convolution (some 22 h at 20 ns each; the budget is 1e+12): give window <= 500 s (the fading memory), or use method='recursive', which is exact and linear in the length
    """
    n = _steps(t_end, dt)
    if n is None:
        return
    lags = n
    if window is not None:
        try:
            w = float(window)
        except (TypeError, ValueError):
            return
        if isinstance(window, bool) or not math.isfinite(w) or w < float(dt):
            return
        lags = min(n, int(round(w / float(dt))))
    lags = max(lags, 1)
    limit = budget() if limit is None else limit
    need = history_bytes(n, lags, n_in)
    if need > limit:
        fit = (limit - 2 * lags * n_in * 8) / (HISTORY_BYTES_PER_STEP + n_in * 8)
        raise MemoryBudgetError(
            f"t_end / dt = {n:.3g} steps of the full-history solver would take about "
            f"{gib(need)}, above the budget of {gib(limit)}: at most {max(fit, 0):.3g} "
            f"steps fit (t_end <= {max(fit, 0) * float(dt):.3g} s); use method='recursive' "
            f"with keep_every or indicial.stream(...) for longer runs"
        )
    work = float(n) * lags
    if work > work_cap:
        window_fit = work_cap / n * float(dt)
        raise MemoryBudgetError(
            f"t_end / dt = {n:.3g} steps of the full-history solver would do "
            f"{work:.3g} steps x lags of convolution (some {work * 20e-9 / 3600:.2g} h at "
            f"20 ns each; the budget is {work_cap:.3g}): "
            f"give window <= {window_fit:.3g} s (the fading memory), or use "
            f"method='recursive', which is exact and linear in the length"
        )


def check_flutter(n_grid, n_states: int = 12, *, limit: int | None = None,
                  grid_cap: int = FLUTTER_GRID_CAP, name: str = "n_grid") -> None:
    """Refuse a flutter sweep over more wind speeds than fit (memory and time).

    Examples
    --------
    >>> from indicial._support.memory import check_flutter
    >>> check_flutter(200)
    >>> check_flutter(3e8, name="--n-grid")
    Traceback (most recent call last):
    ...
    indicial._support.memory.MemoryBudgetError: --n-grid = 3e+08 wind speeds is more than a sweep may have (1e+06; about 1.95e+03 GiB of eigenvalues and vectors): a few hundred resolve the damping curves, and the onset is refined between them anyway
    """
    try:
        n = float(n_grid)
    except (TypeError, ValueError):
        return
    if isinstance(n_grid, bool) or not math.isfinite(n):
        return
    limit = budget() if limit is None else limit
    need = n * (n_states**2 * FLUTTER_BYTES_PER_STATE2 + 64)
    if n > grid_cap or need > limit:
        raise MemoryBudgetError(
            f"{name} = {n:.3g} wind speeds is more than a sweep may have ({grid_cap:.3g}; "
            f"about {gib(need)} of eigenvalues and vectors): a few hundred resolve the "
            f"damping curves, and the onset is refined between them anyway"
        )


def buffeting_time_bytes(n_t: int, n_steps: int, n_points: int, n_coordinates: int) -> int:
    """Memory of a time-method buffeting run: a wind record of ``n_t`` samples at
    ``n_points`` load points, ``n_steps`` simulated steps (the record and the start-up)
    of ``n_coordinates`` modal coordinates."""
    return (WIND_BYTES_PER_SAMPLE * n_t * n_points
            + BUFFETING_BYTES_PER_STEP * n_steps * n_coordinates + RECURSIVE_CHUNK_BYTES)


def check_buffeting_time(U: float, duration: float, dt: float, discard: float,
                         n_points: int, n_coordinates: int, *, limit: int | None = None,
                         names: dict | None = None) -> None:
    """Refuse a time-method buffeting run (:meth:`indicial.wind.buffeting.Buffeting.time`)
    whose wind field and response would not fit in memory; nothing is allocated.

    The run simulates the record (``duration / dt`` samples) repeated over the start-up
    that is thrown away (``discard``, by default five decay times of the slowest
    mode, which grows without bound towards the flutter onset). ``names`` gives how
    ``duration``, ``dt``, ``discard``, ``method`` and ``points`` (fewer load points)
    are set, for the message (the command line's options; ``None`` for one the caller
    has no way to set); the defaults are the arguments of ``Buffeting``.

    Examples
    --------
    >>> from indicial._support.memory import check_buffeting_time
    >>> check_buffeting_time(15.0, 600.0, 0.05, 200.0, 1, 2)
    >>> check_buffeting_time(15.0, 600.0, 0.05, 6e5, 1, 2, limit=2**27, names={
    ...     "duration": "--duration ", "dt": "--dt ", "discard": None, "points": None,
    ...     "method": "--method spectral or covariance"})
    Traceback (most recent call last):
    ...
    indicial._support.memory.MemoryBudgetError: the time method at U = 15 m/s would simulate 1.2e+07 steps (1001 times the record of --duration 600 s at --dt 0.05 s, to discard a start-up of 6e+05 s, by default five decay times of the slowest mode, long near the flutter onset) of 2 modal coordinates with a wind field at 1 load points, about 2.18 GiB, above the budget of 128 MiB: --dt 1.15 s would fit (it must still resolve the modes), or a lower wind speed, or --method spectral or covariance, which need no start-up
    """
    names = {"duration": "duration = ", "dt": "dt = ", "discard": "discard",
             "method": "the spectral or covariance method",
             "points": "fewer points of the load integral (Buffeting(gauss=2, subdivide=1))", **(names or {})}
    n_t = int(math.floor(duration / dt + 1e-6)) + 1
    reps = int(math.ceil(discard / duration)) + 1
    n_steps = n_t * reps
    limit = budget() if limit is None else limit
    need = buffeting_time_bytes(n_t, n_steps, n_points, n_coordinates)
    if need <= limit:
        return
    room = max(limit - RECURSIVE_CHUNK_BYTES, 1)  # the memory goes as 1 / dt
    dt_fit = dt * (need - RECURSIVE_CHUNK_BYTES) / room
    ways = [f"{names['dt']}{dt_fit:.3g} s would fit (it must still resolve the modes)"
            if names["dt"] else None]
    wind = WIND_BYTES_PER_SAMPLE * n_t * n_points
    if reps > 2:  # the start-up is the most of it
        ways += [f"a shorter {names['discard']}" if names["discard"] else None,
                 "a lower wind speed",
                 f"{names['method']}, which need no start-up" if names["method"] else None]
    else:
        ways.append(f"a shorter record ({names['duration'].strip(' =')})"
                    if names["duration"] else None)
    if wind > need / 2 and names["points"]:
        ways.append(names["points"])
    dt_text = f"{names['dt'] or 'a step of '}{dt:.3g} s"
    why = (", by default five decay times of the slowest mode, long near the flutter onset"
           if reps > 2 else "")
    raise MemoryBudgetError(
        f"the time method at U = {U:g} m/s would simulate {n_steps:.3g} steps ({reps} "
        f"times the record of {names['duration'] or ''}{duration:g} s at {dt_text}, to "
        f"discard a start-up of {discard:.3g} s{why}) of {n_coordinates} modal "
        f"coordinates with a wind field at {n_points} load points, about {gib(need)}, "
        f"above the budget of {gib(limit)}: " + ", or ".join(w for w in ways if w)
    )


def study_bytes(n_samples: int, n_inputs: int = 1) -> int:
    """Memory of a study's sample table of ``n_samples`` samples of ``n_inputs`` inputs."""
    return n_samples * (STUDY_BYTES_PER_SAMPLE + STUDY_BYTES_PER_INPUT * max(n_inputs - 2, 0))


def check_study(n_samples, n_inputs: int = 1, *, limit: int | None = None,
                what: str = "n", fewer: str = "fewer samples") -> None:
    """Refuse a study whose sample table (inputs, results, CSV and JSON) would not fit.

    ``what`` says where the number of samples comes from and ``fewer`` how to have
    fewer (the command line's options), for the message; nothing is allocated.

    Examples
    --------
    >>> from indicial._support.memory import check_study
    >>> check_study(1000, 2)
    >>> check_study(300000000, 1, limit=2**32, what="--samples 300000000",
    ...             fewer="run fewer --samples")
    Traceback (most recent call last):
    ...
    indicial._support.memory.MemoryBudgetError: --samples 300000000 = 3e+08 samples would take about 572 GiB for the table of samples and results (with study.csv and study.json), above the budget of 4 GiB: at most 2.1e+06 samples fit; run fewer --samples, or split the study into runs of that size
    """
    try:
        n = int(n_samples)
    except (TypeError, ValueError, OverflowError):
        return
    limit = budget() if limit is None else limit
    need = study_bytes(n, n_inputs)
    if need <= limit:
        return
    fit = limit // study_bytes(1, n_inputs)
    raise MemoryBudgetError(
        f"{what} = {n:.3g} samples would take about {gib(need)} for the table of samples "
        f"and results (with study.csv and study.json), above the budget of {gib(limit)}: "
        f"at most {fit:.3g} samples fit; {fewer}, or split the study into runs of that size"
    )
