"""Runs on Dask workers (:mod:`aeroarm.experiments.execution`): a worker killed from outside (out of memory, a
signal) loses no run — its run is given to a worker again and gives the metrics an undisturbed cluster gives —
and a run whose worker dies every time is an error naming it, the other runs done."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import psutil
import pytest

from aeroarm.errors import SimulationError
from aeroarm.experiments.execution import checked_jobs, run_jobs
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


def _scenarios(duration_s: float = 0.5) -> dict:
    return {f"run{k}": load_scenario("s1-setpoint", [f"duration_s={duration_s}", f"seed={seed}"])
            for k, seed in enumerate((0, 1, 2))}


def _kill_workers() -> None:
    """SIGKILL every worker process of this process's local cluster: the children of its fork server."""
    for server in psutil.Process().children():
        if "forkserver" in " ".join(server.cmdline()):
            for worker in server.children():
                os.kill(worker.pid, signal.SIGKILL)


def test_a_killed_worker_loses_no_run(tmp_path: Path) -> None:
    _, expected = run_jobs(lambda: checked_jobs(tmp_path / "whole", _scenarios()), workers=1)
    killed = []

    def kill_the_worker(key: str, metrics: dict) -> None:
        if not killed:
            killed.append(key)
            _kill_workers()

    _, got = run_jobs(lambda: checked_jobs(tmp_path / "killed", _scenarios()), workers=1, done=kill_the_worker)
    assert killed and list(got) == ["run0", "run1", "run2"]
    for key in got:
        assert got[key]["rmse_base_m"] == expected[key]["rmse_base_m"] and got[key]["status"] == "ok"
        assert (tmp_path / "killed" / "runs" / key / "metrics.json").is_file()
        assert (tmp_path / "killed" / "runs" / key / "log.h5").is_file()


def test_a_worker_that_dies_every_time_is_an_error_naming_its_runs(tmp_path: Path) -> None:
    def kill_the_worker(key: str, metrics: dict) -> None:
        for _ in range(100):  # each new worker, as its nanny starts it, while the next run is on it
            _kill_workers()
            time.sleep(0.05)

    with pytest.raises(SimulationError, match="a worker process died while running run"):
        run_jobs(lambda: checked_jobs(tmp_path, _scenarios(3.0)), workers=1, done=kill_the_worker)


def test_compare_and_reproduce_run_on_a_scheduler_of_ones_own(tmp_path: Path) -> None:
    """The same runs through ``--scheduler``: a cluster started elsewhere (here, in this process); the run
    folders come back from the workers whole."""
    from distributed import LocalCluster

    from aeroarm.cli import main

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        out = tmp_path / "compare"
        assert main(["compare", "s1-setpoint", "--set", "duration_s=0.3", "--controllers", "wbc-qp,geometric",
                     "--scheduler", cluster.scheduler_address, "--out", str(out), "--quiet"]) == 0
    for kind in ("wbc-qp", "geometric"):
        assert {"log.h5", "metrics.json", "config.yaml"} <= {p.name for p in (out / "runs" / kind).iterdir()}
