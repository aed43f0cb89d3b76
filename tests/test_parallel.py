"""Runs in worker processes: a worker killed from outside (out of memory, a signal) loses no run — its jobs run
again in a new pool and give the metrics an undisturbed pool gives."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import psutil
import pytest

from aeroarm.experiments.parallel import Job, run_jobs
from aeroarm.sim.runner import build
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


def _jobs(folder: Path) -> list[Job]:
    jobs = []
    for k, seed in enumerate((0, 1, 2)):
        scenario = load_scenario("s1-setpoint", ["duration_s=0.5", f"seed={seed}"])
        jobs.append(Job(f"run{k}", folder / f"run{k}", scenario, build(scenario)))
    return jobs


def test_a_killed_worker_loses_no_run(tmp_path: Path) -> None:
    expected = run_jobs(_jobs(tmp_path / "whole"), workers=1)

    def kill_the_worker(key: str, metrics: dict) -> None:
        if key == "run0":
            for child in psutil.Process().children(recursive=True):
                if "spawn_main" in " ".join(child.cmdline()):
                    os.kill(child.pid, signal.SIGKILL)

    got = run_jobs(_jobs(tmp_path / "killed"), workers=1, done=kill_the_worker)
    assert list(got) == ["run0", "run1", "run2"]
    for key in got:
        assert got[key]["rmse_base_m"] == expected[key]["rmse_base_m"] and got[key]["status"] == "ok"
        assert (tmp_path / "killed" / key / "metrics.json").is_file()


def test_a_worker_that_dies_every_time_is_an_error_naming_its_runs(tmp_path: Path, monkeypatch) -> None:
    import pytest

    from aeroarm.errors import SimulationError
    from aeroarm.experiments import parallel

    monkeypatch.setattr(parallel, "ATTEMPTS", 1)  # no second pool: the kill below must surface, not hang

    def kill_the_worker(key: str, metrics: dict) -> None:
        for child in psutil.Process().children(recursive=True):
            if "spawn_main" in " ".join(child.cmdline()):
                os.kill(child.pid, signal.SIGKILL)

    with pytest.raises(SimulationError, match="worker process died while running run1"):
        run_jobs(_jobs(tmp_path), workers=1, done=kill_the_worker)
