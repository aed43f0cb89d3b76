"""Campaigns on a local Dask cluster: rows streamed to Parquet, an interrupted campaign resumed without rerunning
what finished, a run that raises recorded as failed, the same seed giving the same rows."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

from aeroarm.experiments.campaign import WALL_CLOCK_COLUMNS, read_results, run_campaign
from aeroarm.experiments.campaign_spec import load_campaign

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

SPEC = {
    "name": "short",
    "base": "s1-setpoint",
    "overrides": ["duration_s=0.5"],
    "runs": 3,
    "seed": 5,
    "grid": {"controller.profile": ["paper", "tuned"]},
    "parameters": {"uncertainty.mass_scale": {"uniform": [0.8, 1.2]}},
}


def _spec(tmp_path: Path, spec: dict) -> tuple:
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(spec))
    return load_campaign(path)


def _comparable(table) -> dict[int, dict]:
    return {row["run"]: {k: v for k, v in row.items() if k not in WALL_CLOCK_COLUMNS}
            for row in table.to_pylist()}


def test_an_interrupted_campaign_resumes_and_reruns_nothing(tmp_path: Path) -> None:
    spec, folder = _spec(tmp_path, SPEC)
    whole = run_campaign(spec, folder, tmp_path / "whole", workers=2)
    assert whole["ran"] == 6
    expected = _comparable(read_results(tmp_path / "whole"))
    assert sorted(expected) == list(range(6)) and all(r["status"] == "ok" for r in expected.values())

    class Stop(Exception):
        pass

    def stop_after_two(row: dict, done: int, total: int) -> None:
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        run_campaign(spec, folder, tmp_path / "cut", workers=2, on_row=stop_after_two)
    first = read_results(tmp_path / "cut")
    assert 2 <= first.num_rows <= 3
    again = run_campaign(spec, folder, tmp_path / "cut", workers=2)
    assert again["before"] == first.num_rows and again["ran"] == 6 - first.num_rows
    resumed = read_results(tmp_path / "cut")
    assert resumed.num_rows == 6 and _comparable(resumed) == expected
    timings = [json.loads(line) for line in (tmp_path / "cut" / "timings.jsonl").read_text().splitlines()]
    assert [t["ran"] for t in timings] == [first.num_rows, 6 - first.num_rows]  # each invocation's own runs


def test_a_run_that_raises_is_a_failed_row_with_its_error(tmp_path: Path) -> None:
    # An unknown solver, given to the worker directly (a campaign's own check would refuse it before any run).
    spec, folder = _spec(tmp_path, {**SPEC, "grid": {}, "runs": 2, "parameters": {}})
    from aeroarm.experiments.campaign import execute_run
    from aeroarm.experiments.campaign_spec import campaign_runs

    run = campaign_runs(spec)[0]._replace(overrides=["duration_s=0.5", "controller.solver=nope"])
    row = execute_run("s1-setpoint", run)
    assert row["status"] == "failed" and "solver" in row["cause"] and row["error"]


def test_the_command_runs_refuses_another_specs_folder_and_names_a_bad_field(tmp_path: Path, capsys) -> None:
    from aeroarm.cli import main

    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump({**SPEC, "grid": {}, "runs": 2}))
    out = tmp_path / "out"
    assert main(["campaign", str(path), "--workers", "2", "--out", str(out), "--json", "--quiet"]) == 0
    outcome = json.loads(capsys.readouterr().out)
    assert outcome["runs"] == 2 and outcome["statuses"] == {"ok": 2} and read_results(out).num_rows == 2
    summary = (out / "summary.md").read_text()
    assert "runs in" in summary and "parallel efficiency" in summary
    links = re.findall(r"\]\((figures/[^)]+)\)", summary)
    assert links and all((out / link).is_file() for link in links)
    from test_report import assert_links_resolve

    assert assert_links_resolve(out) == 1  # report.html shows the summary and its figures
    reruns = re.findall(r"`aeroarm run (\S+/reruns/run-(\d+)\.yaml)`", summary)
    assert len(reruns) == 2
    from aeroarm.experiments.campaign_spec import campaign_runs
    from aeroarm.sim.scenario import load_scenario

    runs = campaign_runs(load_campaign(path)[0])
    for file, index in reruns:  # each worst run's scenario file is that run's scenario, under a name of its own
        rerun = load_scenario(file)
        assert rerun.name == f"{SPEC['name']}-run-{index}"
        assert rerun == load_scenario("s1-setpoint", [*runs[int(index)].overrides, f"name={rerun.name}"])
    path.write_text(yaml.safe_dump({**SPEC, "grid": {}, "runs": 2, "seed": 6}))
    assert main(["campaign", str(path), "--out", str(out), "--quiet"]) == 2
    assert "another campaign spec" in capsys.readouterr().err
    path.write_text(yaml.safe_dump({**SPEC, "parameters": {"uncertainty.mass": {"uniform": [0.8, 1.2]}}}))
    assert main(["campaign", str(path), "--out", str(tmp_path / "other"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "run 0" in err and "uncertainty.mass" in err
    assert not (tmp_path / "other").exists()


def test_metrics_flatten_to_one_number_per_column() -> None:
    from aeroarm.sim.records import flat_columns

    metrics = {"status": "ok", "rmse_base_m": [1.0, 2.0, 3.0], "qp": {"iterations_mean": 1.5, "solver": "daqp"},
               "extremes": {"joint_torque_abs_max_Nm": [0.1, 0.2]}, "final_base_error_m": float("nan"),
               "disturbances": [{"index": 0, "type": "wind", "peak_base_error_m": 0.02, "recovered": True}],
               "warnings": ["w"]}
    assert flat_columns(metrics) == {
        "metric.rmse_base_m_x": 1.0, "metric.rmse_base_m_y": 2.0, "metric.rmse_base_m_z": 3.0,
        "metric.qp.iterations_mean": 1.5, "metric.extremes.joint_torque_abs_max_Nm_0": 0.1,
        "metric.extremes.joint_torque_abs_max_Nm_1": 0.2, "metric.final_base_error_m": None,
        "metric.disturbances.0.index": 0.0, "metric.disturbances.0.peak_base_error_m": 0.02,
        "metric.disturbances.0.recovered": 1.0}
