"""Studies: grids and Monte Carlo samples, failing samples recorded, local without Dask."""

from __future__ import annotations

import builtins
import json

import pytest

from indicial import studies
from indicial import cli
from indicial.cases.sections import read_case
from indicial.workflows.flutter import flutter_case, result_dict as _result_dict


def square(sample):
    if sample["x"] < 0:
        raise ValueError(f"x must be >= 0, got {sample['x']}")
    return {"y": sample["x"] ** 2}


def test_grid_and_monte_carlo():
    g = studies.grid(rho=[1.2, 1.25], damping=[0.003, 0.005])
    assert g == [{"rho": 1.2, "damping": 0.003}, {"rho": 1.2, "damping": 0.005},
                 {"rho": 1.25, "damping": 0.003}, {"rho": 1.25, "damping": 0.005}]
    a = studies.monte_carlo(50, 7, damping=("uniform", 0.002, 0.006), rho=("normal", 1.25, 0.01))
    assert a == studies.monte_carlo(50, 7, damping=("uniform", 0.002, 0.006),
                                    rho=("normal", 1.25, 0.01))
    assert all(0.002 <= s["damping"] <= 0.006 for s in a) and len(a) == 50
    with pytest.raises(ValueError, match="distribution must be one of"):
        studies.monte_carlo(3, damping=("beta", 1, 2))


@pytest.mark.parametrize("scheduler", ["loop", "threads", "sync"])
def test_a_failing_sample_is_recorded_and_the_others_run(scheduler):
    if scheduler != "loop":
        pytest.importorskip("dask")
    seen = []
    res = studies.study(square, studies.grid(x=[1.0, -2.0, 3.0]), scheduler=scheduler,
                        batch_size=1, progress=lambda done, total: seen.append((done, total)))
    assert [r["sample"] for r in res.rows] == [0, 1, 2]
    assert res.column("y") == [1.0, None, 9.0]
    assert res.rows[1]["x"] == -2.0 and res.rows[1]["error"].startswith("ValueError: x must")
    assert len(res.failed) == 1 and "Traceback" in res.tracebacks[1]
    assert seen[-1] == (3, 3)
    assert res.to_csv().splitlines()[0] == "sample,x,y,error"
    json.dumps(res.to_dict())


def test_without_dask_the_study_runs_locally(monkeypatch):
    real_import = builtins.__import__

    def no_dask(name, *args, **kwargs):
        if name == "dask" or name.startswith(("dask.", "distributed")):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    for mod in [m for m in list(__import__("sys").modules) if m == "dask" or
                m.startswith(("dask.", "distributed"))]:
        monkeypatch.delitem(__import__("sys").modules, mod)
    assert not studies.dask_available()
    res = studies.study(square, studies.grid(x=[2.0, -1.0]))
    assert res.scheduler == "loop" and res.column("y") == [4.0, None]
    with pytest.raises(ValueError, match=r"needs Dask: pip install 'indicial\[dask\]'"):
        studies.study(square, [{"x": 1.0}], scheduler="threads")
    with pytest.raises(ValueError, match="needs 'distributed'"):
        studies.study(square, [{"x": 1.0}], scheduler="tcp://127.0.0.1:1")


def test_unknown_scheduler_is_refused():
    with pytest.raises(ValueError, match="scheduler must be"):
        studies.study(square, [{"x": 1.0}], scheduler="gpu")


def test_flutter_study_equals_indicial_flutter_per_sample():
    case = read_case("streamlined")
    samples = studies.grid(rho=[1.2], damping=[0.003, 0.005])
    res = studies.study(studies.flutter_analysis(case), samples, scheduler="loop")
    for row, s in zip(res.rows, samples):
        want = _result_dict(flutter_case(case, rho=s["rho"], damping=s["damping"])[0])
        assert row["U"] == want["U"] and row["f"] == want["f"] and row["branch"] == want["branch"]
        assert row["rho"] == s["rho"] and row["error"] is None


def test_cli_study_json_and_files(tmp_path, capsys):
    argv = ["study", "streamlined", "--vary", "rho=1.2,1.25", "--vary", "damping=0.003,-0.1",
            "--scheduler", "loop", "--json", "--no-progress", "--out", str(tmp_path)]
    assert cli.main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    rows = data["results"]
    assert [(r["rho"], r["damping"]) for r in rows] == [(1.2, 0.003), (1.2, -0.1),
                                                         (1.25, 0.003), (1.25, -0.1)]
    assert rows[0]["U"] == pytest.approx(15.5708, rel=1e-4) and rows[0]["error"] is None
    assert rows[1]["U"] is None and "damping" in rows[1]["error"]
    assert data["n_failed"] == 2
    assert (tmp_path / "study.csv").read_text().startswith("sample,rho,damping,")
    assert json.loads((tmp_path / "study.json").read_text())["n_samples"] == 4


@pytest.mark.parametrize("argv, match", [
    (["--vary", "rho"], "must be NAME=V1,V2"),
    (["--vary", "rho=a,b"], "values must be numbers"),
    (["--sample", "rho=beta:1:2"], "must be NAME=uniform"),
])
def test_cli_bad_options_exit_2(argv, match, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["study", "streamlined", *argv])
    assert exit_.value.code == 2 and match in capsys.readouterr().err


def test_cli_needs_something_to_vary(capsys):
    assert cli.main(["study", "streamlined"]) == 2
    assert "give at least one --vary" in capsys.readouterr().err


def test_a_dask_distributed_cluster_by_client_and_by_address():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            res = studies.study(square, studies.grid(x=[1.0, -1.0, 2.0]), scheduler=client)
        assert res.scheduler == "distributed" and res.column("y") == [1.0, None, 4.0]
        res = studies.study(square, studies.grid(x=[3.0]), scheduler=cluster.scheduler_address)
        assert res.scheduler.startswith("distributed ") and res.column("y") == [9.0]
