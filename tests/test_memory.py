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


# ----------------------------------------------- buffeting time method, study (issue 21 item 13)


@pytest.fixture
def tiny_budget(monkeypatch):
    """A budget of 64 MiB: the checks' answers without runs of gigabytes."""
    monkeypatch.setattr(_memory, "budget", lambda: 64 * 2**20)


def _section_buffeting():
    from indicial.cases.buffeting import read_buffeting_case

    return read_buffeting_case("iabse-1.1a").buffeting


def test_time_buffeting_just_below_the_onset_is_refused_before_allocating(tiny_budget):
    """Just below the onset the start-up thrown away (five decay times of the slowest
    mode) is many records long: 3.67 GiB were allocated before; now refused at once."""
    buf = _section_buffeting()
    with pytest.raises(_memory.MemoryBudgetError,
                       match=r"U = 76\.91 m/s .* times the record .* about .* MiB, above the "
                             r"budget of 64 MiB: dt = .* s would fit.*a lower wind speed"):
        buf.time(76.91, duration=3600.0)
    buf.check_time(15.0, duration=60.0)  # a short record fits


def test_time_buffeting_memory_counts_the_wind_field_and_the_response():
    # the wind field: 48 bytes per sample and point; the response: 96 per step and mode
    need = _memory.buffeting_time_bytes(1000, 3000, 10, 4)
    assert need == 48 * 1000 * 10 + 96 * 3000 * 4 + _memory.RECURSIVE_CHUNK_BYTES


def test_buffeting_command_names_its_own_options_and_makes_no_folder(tiny_budget, tmp_path,
                                                                     capsys):
    from indicial.cli.entry import main

    out = tmp_path / "o"
    status = main(["buffeting", "iabse-1.1a", "--U", "15", "76.91", "--method",
                   "spectral,time", "--no-plot", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    assert "U = 76.91 m/s" in err and "--dt " in err and "--method spectral,covariance" in err
    assert not out.exists()  # refused before the folder is made and the first speed runs


def test_study_of_3e8_samples_is_refused_before_drawing_them(tmp_path, capsys):
    from indicial.cli.entry import main

    out = tmp_path / "o"
    t0 = time.perf_counter()
    status = main(["study", "iabse-1.1a", "--sample", "rho=uniform:1.1:1.3", "--samples",
                   "300000000", "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and time.perf_counter() - t0 < 30  # (not drawn: 2.4 GB and more)
    assert "--samples 300000000 = 3e+08 samples" in err and "run fewer --samples" in err
    assert not out.exists()


def test_study_grid_and_draws_are_counted_together(tiny_budget, tmp_path, capsys):
    from indicial.cli.entry import main

    status = main(["study", "iabse-1.1a", "--vary", "rho=1.1,1.2,1.3", "--sample",
                   "damping=uniform:0.002:0.004", "--samples", "20000", "--out",
                   str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert status == 2
    assert "3 values of rho x --samples 20000 = 6e+04 samples" in err
    assert "fewer --samples or fewer --vary values" in err


def test_monte_carlo_refuses_a_table_too_large(tiny_budget):
    from indicial.workflows.studies import monte_carlo

    with pytest.raises(_memory.MemoryBudgetError, match=r"n = 1e\+06 samples"):
        monte_carlo(10**6, 1, rho=("uniform", 1.1, 1.3))


def test_out_of_memory_message_names_the_commands_own_options(monkeypatch, tmp_path, capsys):
    from indicial.cli import study as study_cli
    from indicial.cli.entry import main

    def exhausted(args):
        raise MemoryError

    monkeypatch.setattr(study_cli, "study_samples", exhausted)
    assert main(["study", "iabse-1.1a", "--vary", "rho=1.2", "--out",
                 str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "out of memory" in err and "--samples" in err and "--keep-every" not in err
