"""Memory estimated before a run (indicial._support.memory; issue 13 item 9).

The reproducers: ``simulate(..., t_end=1e5, dt=1e-3, method="history")`` reached
7.5 GB in 58 s before the O(n^2) loop that would never end; ``recursive`` accepted
1e10 steps (MemoryError at 1e9). Each must now be refused at once, before anything
is allocated, naming the option that would fit. The per-sample costs are the
module's measured constants; ``test_recursive_estimate_bounds_the_measured_peak``
measures them again on a short run.
"""

from __future__ import annotations

import time
import tracemalloc

import pytest

from indicial import presets, simulate
from indicial._support import memory as _memory
from indicial.analysis.history import simulate_history

S, M, RHO = presets.STREAMLINED_SECTION, presets.STREAMLINED_MODEL, presets.RHO


def _refused_fast(call, match):
    t0 = time.perf_counter()
    with pytest.raises(_memory.MemoryBudgetError, match=match):
        call()
    return time.perf_counter() - t0


def test_history_run_of_1e8_steps_is_refused_at_once():
    elapsed = _refused_fast(
        lambda: simulate(S, M, 10.0, RHO, 1e5, 1e-3, method="history"),
        r"1e\+08 steps of the full-history solver would take about .* GiB, above the "
        r"budget .*method='recursive'")
    assert elapsed < 1.0  # nothing was allocated (the reproducer ran 58 s)


def test_history_refused_on_work_names_a_window():
    with pytest.raises(_memory.MemoryBudgetError, match=r"give window <= 500 s"):
        simulate_history(S, M, 10.0, RHO, 2e3, 1e-3)
    _memory.check_history(2e3, 1e-3, window=400.0)  # that window fits


@pytest.mark.parametrize("t_end", [1e6, 1e7])  # 1e9 and 1e10 steps of 1 ms
def test_recursive_run_too_long_to_keep_names_keep_every_and_stream(t_end):
    _refused_fast(lambda: simulate(S, M, 10.0, RHO, t_end, 1e-3),
                  r"would keep .* samples, about .* GiB, above the budget .* "
                  r"keep_every=\d+ would fit, or indicial.stream")


def test_suggested_keep_every_fits():
    limit = 2**30
    with pytest.raises(_memory.MemoryBudgetError, match=r"keep_every=(\d+)") as err:
        _memory.check_simulate(1e5, 1e-3, limit=limit)
    k = int(err.value.args[0].split("keep_every=")[1].split()[0])
    _memory.check_simulate(1e5, 1e-3, keep_every=k, limit=limit)
    with pytest.raises(_memory.MemoryBudgetError):
        _memory.check_simulate(1e5, 1e-3, keep_every=k - 1, limit=limit)


def test_invalid_arguments_are_left_to_the_callers_checks():
    for bad in [("x", 1e-3), (-1.0, 1e-3), (1.0, 0.0), (float("nan"), 1e-3), (True, 1e-3)]:
        _memory.check_simulate(*bad)
        _memory.check_history(*bad)
    _memory.check_simulate(1e5, 1e-3, keep_every="2")
    with pytest.raises(ValueError, match=r"t_end must be > 0"):
        simulate(S, M, 10.0, RHO, -1.0, 1e-3)


def test_budget_is_at_most_the_cap_and_half_the_machine():
    ram = _memory.physical_memory()
    assert _memory.budget() <= _memory.BUDGET_CAP
    if ram:
        assert _memory.budget() <= ram // 2


def test_recursive_estimate_bounds_the_measured_peak():
    """The estimate is an upper bound of tracemalloc's peak for a 2e5-step run."""
    n = 200_000
    tracemalloc.start()
    try:
        simulate(S, M, 10.0, RHO, n * 1e-3, 1e-3, x0=(0.0, 0.01, 0.0, 0.0))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= _memory.recursive_bytes(n)


def test_flutter_grid_cap():
    _memory.check_flutter(20_000)
    with pytest.raises(_memory.MemoryBudgetError, match=r"n_grid = 3e\+08 wind speeds"):
        _memory.check_flutter(3e8)
