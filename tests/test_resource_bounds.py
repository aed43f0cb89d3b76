"""Every command as hard as a run: pre-flight whose cost does not grow with the run's length, the memory and disk
a run needs checked from its inputs before anything is simulated or written, and a campaign's size bounded before
any run is built; the checks of a campaign's runs shared where their inputs are."""

from __future__ import annotations

import dataclasses
import io
import os
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import pytest
import yaml

from aeroarm.errors import InputError
from aeroarm.experiments.campaign import checking_lines, prepare
from aeroarm.experiments.campaign_spec import MAX_RUNS, campaign_runs, load_campaign
from aeroarm.io.log import log_file_bytes
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.preflight import COLUMN_READ_SHARE, RUN_FILES_BYTES, check_disk, check_memory
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario

HUGE = "duration_s=1e8"


def run_cli_measured(*args: str, timeout_s: float = 300.0) -> tuple[int, str, int]:
    """Exit code, stderr (one pipe's worth) and peak resident memory [bytes] of ``aeroarm ARGS`` (this child's
    alone: wait4); killed after ``timeout_s`` (a hang, not a timing)."""
    child = subprocess.Popen([sys.executable, "-m", "aeroarm", *args], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + timeout_s
    while True:
        pid, status, usage = os.wait4(child.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            child.kill()
        time.sleep(0.05)
    child.returncode = os.waitstatus_to_exitcode(status)  # reaped here: Popen must not wait again
    with child.stderr:
        return child.returncode, child.stderr.read(), usage.ru_maxrss * 1024


def assert_one_line(stderr: str, *expected: str) -> str:
    assert "Traceback" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    for text in expected:
        assert text in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("command", [("run", "s1-setpoint"), ("compare", "s1-setpoint"), ("reproduce",)])
def test_a_run_too_long_for_the_machine_is_refused_in_one_line_with_little_memory(tmp_path: Path,
                                                                                  command: tuple[str, ...]) -> None:
    code, stderr, peak = run_cli_measured(*command, "--set", HUGE, "--out", str(tmp_path / "out"))
    assert code == 2
    line = assert_one_line(stderr, "duration_s = 1e+08 s", "20,000,000,001 control steps", "of memory", "available")
    assert "TB" in line  # the numbers needed and available
    assert peak < 1.5e9
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_campaign_run_too_long_for_a_worker_names_the_run(tmp_path: Path) -> None:
    spec, folder = _campaign(tmp_path, {"overrides": [HUGE]})
    with pytest.raises(InputError, match=r"campaign t, run 0: duration_s = 1e\+08 s .*its log is kept in memory"):
        prepare(spec, folder)


def test_the_memory_check_compares_with_what_is_available() -> None:
    footprint = dataclasses.replace(build(load_scenario("s1-setpoint")).footprint, duration_s=1e5)
    check_memory(footprint, available=footprint.memory_bytes)
    with pytest.raises(InputError, match=r"^duration_s = 100000 s \(20,000,001 control steps at rates.control_hz = "
                                         r"200 Hz\): the run needs about 9\.\d GB of memory"):
        check_memory(footprint, available=footprint.memory_bytes - 1)
    in_memory = dataclasses.replace(footprint, log_in_memory=True)
    assert in_memory.memory_bytes - footprint.memory_bytes == footprint.control_steps * footprint.row_bytes


def test_a_long_run_still_finds_a_reference_infeasible_late() -> None:
    late_climb = "reference.base.segments=[{target: [0, 0, 1], t_start: 9000000, t_end: 9000000.5}]"
    with pytest.raises(InputError, match=r"reference.base: at t = 9000000\.\d\d s the base reference needs"):
        build(load_scenario("s1-setpoint", [HUGE, late_climb.replace("[0, 0, 1]", "[0, 0, 40]")]))
    late_reach = ("reference.end_effector.segments=[{target: [0.25, 0.05, -0.33], t_start: 0, t_end: 3}, "
                  "{target: [3, 0, 0], t_start: 90000000, t_end: 110000000}]")  # half way at the end of the run
    with pytest.raises(InputError, match=r"reference.end_effector.segments.1: the end-effector path leaves the arm's "
                                         r"reach .* at t = 9\d{7}\.\d\d s"):
        build(load_scenario("s1-setpoint", [HUGE, late_reach]))
    with pytest.raises(InputError, match=r"^duration_s = 1e\+08 s"):  # feasible: only its length is refused
        build(load_scenario("s1-setpoint", [HUGE, late_climb]))


def test_a_path_to_a_far_target_is_followed_only_until_it_leaves_the_reach() -> None:
    far = "reference.end_effector.segments=[{target: [1e8, 0, 0], t_start: 1, t_end: 1e9}]"  # 2e10 samples long
    with pytest.raises(InputError, match=r"segments.0: the end-effector path leaves the arm's reach"):
        build(load_scenario("s1-setpoint", [HUGE, far]))  # the end of the run is 860 km along it


def test_the_logged_row_is_measured_and_the_log_file_stays_inside_its_estimate(tmp_path: Path) -> None:
    scenario = load_scenario("s3-sensing", ["duration_s=6"])
    setup = build(scenario)
    log = run(scenario, tmp_path / "log.h5", None, setup)
    assert log.status == "ok" and log.steps.row_bytes() == setup.footprint.row_bytes > 0
    size = (tmp_path / "log.h5").stat().st_size
    estimate = log_file_bytes(setup.footprint.row_bytes, setup.footprint.control_steps)
    assert size <= estimate <= 1.5 * size + 2**21
    assert setup.footprint.disk_bytes == estimate + RUN_FILES_BYTES


def test_the_metrics_memory_stays_inside_its_estimate(tmp_path: Path) -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=10"])
    setup = build(scenario)
    log = run(scenario, tmp_path / "log.h5", None, setup)
    tracemalloc.start()
    compute_metrics(scenario, setup.truth, log)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert 0.2 * setup.footprint.row_bytes < peak / setup.footprint.control_steps
    assert peak / setup.footprint.control_steps < COLUMN_READ_SHARE * setup.footprint.row_bytes


def test_the_disk_check_refuses_what_the_free_space_cannot_take(tmp_path: Path) -> None:
    footprint = build(load_scenario("s1-setpoint")).footprint
    check_disk([footprint], tmp_path, free=footprint.disk_bytes)
    with pytest.raises(InputError, match=r"^duration_s = 20 s \(4,001 control steps at rates.control_hz = 200 Hz\): "
                                         r"the run's log \(\d+ bytes a control step\) and figures need about "
                                         r"\d+\.\d MB of disk in .*, \d+\.\d MB is free there"):
        check_disk([footprint], tmp_path, free=footprint.disk_bytes - 1)
    with pytest.raises(InputError, match="the logs and figures of 2 runs need"):  # runs into one folder add up
        check_disk([footprint, footprint], tmp_path, free=footprint.disk_bytes + 1)
    forever = dataclasses.replace(footprint, duration_s=1e9)  # against the real free space of a folder to come
    with pytest.raises(InputError, match=r"^duration_s = 1e\+09 s .* TB of disk in .*/not/yet, .* is free there"):
        check_disk([forever], tmp_path / "not" / "yet")
    check_disk([footprint], tmp_path / "not" / "yet")


def _campaign(tmp_path: Path, change: dict) -> tuple:
    spec = {"name": "t", "base": "s1-setpoint", "overrides": ["duration_s=2"], "runs": 4, "seed": 1,
            "parameters": {"uncertainty.mass_scale": {"uniform": [0.8, 1.2]}}, **change}
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(spec))
    return load_campaign(path)


def test_a_huge_campaign_is_refused_before_any_run_is_built(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text(yaml.safe_dump({"name": "huge", "base": "s1-setpoint", "runs": 1_000_000_000,
                                    "grid": {"controller.profile": ["paper", "tuned"]}}))
    code, stderr, _ = run_cli_measured("campaign", str(path), "--out", str(tmp_path / "out"))
    assert code == 2
    assert_one_line(stderr, "huge.yaml: runs: 1,000,000,000 runs at each of 2 grid points make 2,000,000,000, more than",
                    f"{MAX_RUNS:,}")
    assert not (tmp_path / "out").exists()
    with pytest.raises(InputError, match=r"campaign.yaml: grid: 1,000,000 grid points"):
        _campaign(tmp_path, {"runs": 1, "grid": {f"g{k}": list(range(10)) for k in range(6)}})
    spec, _ = _campaign(tmp_path, {"runs": MAX_RUNS // 2, "grid": {"controller.profile": ["paper", "tuned"]}})
    runs = campaign_runs(spec)  # as large as allowed: counted, not built
    assert len(runs) == MAX_RUNS and runs[-1].index == MAX_RUNS - 1 and runs[-1].grid["controller.profile"] == "tuned"


def test_campaign_checks_are_shared_where_their_inputs_are_and_a_bad_run_is_named(tmp_path: Path) -> None:
    # hover_margin is read by the feasibility checks: its bad grid point is found although the draws are shared.
    spec, folder = _campaign(tmp_path, {"grid": {"health.hover_margin": [0.1, 0.49]}})
    lines = io.StringIO()
    with pytest.raises(InputError, match=r"^campaign t, run 4: .*cannot hover .*health.hover_margin = 0.49"):
        prepare(spec, folder, checked=checking_lines("t", lines))
    assert lines.getvalue().splitlines()[-1].startswith("t: 4/8 scenarios checked")
    # A run with a row is not checked again: resuming with the bad grid point's runs done passes.
    calls = []
    base, runs = prepare(spec, folder, done=set(range(4, 8)), checked=lambda count, total: calls.append((count, total)))
    assert base == "s1-setpoint" and len(runs) == 8 and calls == [(k, 4) for k in range(1, 5)]


def test_one_bad_draw_among_shared_checks_is_named_before_any_run(tmp_path: Path) -> None:
    targets = [[0.25, 0.05, -0.33]] * 5 + [[3.0, 0.0, 0.0]]
    spec, folder = _campaign(tmp_path, {"runs": 12, "seed": 3, "parameters": {  # the first bad draw: run 8
        "uncertainty.mass_scale": {"uniform": [0.8, 1.2]},
        "reference.end_effector.segments.0.target": {"choice": targets}}})
    first_bad = next(run.index for run in campaign_runs(spec)
                     if run.parameters["reference.end_effector.segments.0.target"] == [3.0, 0.0, 0.0])
    with pytest.raises(InputError, match=rf"^campaign t, run {first_bad}: reference.end_effector.segments.0"):
        prepare(spec, folder)
