"""``indicial bench``: the measurements are all there and consistent (no timing asserted).

Speed itself is measured by running the benchmark, never in a test; these tests run
it on tiny lengths and check what it reports against independent facts (the history
and recursive responses agree to first order, the peer agrees to 1e-9).
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from indicial import cli
from indicial.workflows.benchmark import Progress, benchmark, fit_exponent

TINY = dict(lengths=(200, 400, 800), budget=30.0, repeat=2, peer_steps=3000,
            stream_steps=20000, convergence_t_end=0.05, blas_repeat=1)


@pytest.fixture(scope="module")
def result():
    return benchmark("streamlined", 11.69, 1e-3, **TINY)


def test_rows_hold_every_measurement(result):
    rows = result["lengths"]
    assert [r["steps"] for r in rows] == [200, 400, 800]
    for r in rows:
        assert r["history_time"] > 0 and r["recursive_time"] > 0
        assert r["speedup"] == pytest.approx(r["history_time"] / r["recursive_time"])
        assert r["history_peak_bytes"] > 0 and r["recursive_peak_bytes"] > 0
        assert r["recursive_stream_peak_bytes"] > 0
        # the paper's dt = 1 ms: first-order error of a few % over < 1 s
        assert 1e-4 < r["max_difference"] < 0.2
    assert set(result["exponents"]) >= {"history_time", "recursive_time", "history_memory",
                                        "recursive_memory", "recursive_stream_memory"}
    json.dumps(result)  # JSON-ready


def test_peer_is_identical_to_1e_9(result):
    peer = result["peer"]
    assert peer["steps"] == 3000
    assert max(peer["max_relative_difference"].values()) < 1e-9


def test_convergence_table_is_first_order(result):
    for integrator, beta in (("rk4", None), ("newmark", 1 / 6), ("newmark", 0.25)):
        rows = [c for c in result["convergence"]
                if c["integrator"] == integrator and c["beta"] == beta]
        assert len(rows) == 6
        ratios = [c["ratio_to_previous"] for c in rows[1:]]
        assert all(1.6 < q < 2.4 for q in ratios), ratios
        assert [c["dt"] for c in rows] == pytest.approx([2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5])


def test_streaming_record(result):
    s = result["streaming"]
    assert s["steps"] == 20000 and s["peak_bytes"] > 0 and s["n_states"] == 8
    assert s["plain_recursion_multiply_adds_per_step"] == 64


def test_both_blas_settings_are_reported(result):
    b = result["blas_threads"]
    assert b["single"]["pools"] and set(b["single"]["pools"]) == {1}
    for setting in ("default", "single"):
        for key in ("simulate_20s", "stream", "simulate_20s_uncontrolled"):
            assert b[setting][key] > 0
    assert b["simulate_ratio_default_over_single"] == pytest.approx(
        b["default"]["simulate_20s"] / b["single"]["simulate_20s"])
    from indicial.cli.bench import _table

    assert "OPENBLAS_NUM_THREADS=1" in _table(result)


def test_budget_skips_the_history_solver_with_a_reason():
    res = benchmark("bluff-1", 5.0, 1e-3, lengths=(100, 20000), budget=1e-3, repeat=1,
                    peer_steps=100, stream_steps=100, convergence_t_end=0.01, blas_repeat=0)
    first, second = res["lengths"]
    assert first["history_time"] is not None
    assert second["history_time"] is None and "budget" in second["history_skipped"]
    assert second["recursive_time"] > 0


def test_fit_exponent():
    n = np.array([1e3, 1e4, 1e5])
    assert fit_exponent(n, 3e-9 * n**2) == pytest.approx(2.0)
    assert fit_exponent(n, [1.0, None, 10.0], min_points=2) == pytest.approx(0.5)
    assert fit_exponent(n, [1.0, None, 10.0]) is None  # two points: no fit by default
    assert fit_exponent(n, [None, None, 1.0], min_points=1) is None


def test_progress_bar_writes_to_its_stream():
    buf = io.StringIO()
    p = Progress(3, stream=buf)
    for k in range(3):
        p.step(f"step {k}")
    lines = buf.getvalue().splitlines()
    assert lines[-1].startswith("[" + "#" * 30 + "] 3/3")


def test_cli_writes_json(tmp_path, capsys):
    argv = ["bench", "--lengths", "100,200", "--repeat", "1", "--peer-steps", "200",
            "--stream-steps", "200", "--convergence-t-end", "0.01", "--budget", "10",
            "--json", "--out", str(tmp_path), "--no-progress", "--blas-repeat", "0"]
    assert cli.main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "bench_time_domain.json").read_text())
    assert printed["lengths"][0]["steps"] == written["lengths"][0]["steps"] == 100
    assert written["config"]["case"] == "streamlined"


def test_cli_table(capsys):
    """Two lengths fit any growth law exactly: the table says so instead of an exponent."""
    argv = ["bench", "--lengths", "100,200", "--repeat", "1", "--peer-steps", "100",
            "--stream-steps", "100", "--convergence-t-end", "0.01", "--no-progress",
            "--blas-repeat", "0"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "growth exponents: too few lengths to fit (2; give at least 3" in out
    assert "control.forced_response" in out and "history time =" not in out


def test_table_flags_a_negative_cost_coefficient(result):
    from indicial.cli.bench import _table

    assert "steps^p" in _table(result)
    h = dict(result["exponents"]["history_time_model"], per_step_squared=-1e-9)
    bad = dict(result, exponents=dict(result["exponents"], history_time_model=h))
    assert "a negative coefficient" in _table(bad) and "% at the largest" not in _table(bad)


@pytest.mark.parametrize("extra, match", [
    (["--lengths", "ten"], "--lengths must be comma-separated integers"),
    (["--lengths", "5"], "--lengths must list integers >= 10"),
    (["--case", "flat"], "--case must be one of"),
    (["--repeat", "0"], "--repeat must be >= 1"),
    (["--budget", "-1"], "budget must be > 0"),
])
def test_cli_bad_input_exits_2(extra, match, capsys):
    assert cli.main(["bench", "--no-progress", *extra]) == 2
    assert match in capsys.readouterr().err


def test_cli_checks_out_before_any_timing(tmp_path, capsys, monkeypatch):
    """An unusable --out is reported at once, not after the whole (minutes-long) run."""
    import indicial.cli.bench

    def must_not_run(*args, **kwargs):
        raise AssertionError("benchmark ran before --out was checked")

    monkeypatch.setattr(indicial.cli.bench, "benchmark", must_not_run)
    (tmp_path / "afile").write_text("")
    assert cli.main(["bench", "--no-progress", "--out", str(tmp_path / "afile" / "sub")]) == 2
    assert "cannot be created" in capsys.readouterr().err
