"""The `aeroarm` command through a real subprocess: exit codes, JSON, one-line errors."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from aeroarm.robot.loader import robot_path

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True, timeout=300)


def test_model_check_default_robot_json() -> None:
    result = run_cli("model", "check", "--json", "--states", "20")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["ok"] is True
    assert report["total_mass_kg"] == pytest.approx(2.01)
    assert sum(report["hover_thrusts_N"]) == pytest.approx(2.01 * 9.81)
    assert report["thrust_to_weight"] == pytest.approx(60.0 / (2.01 * 9.81))


@pytest.fixture()
def robot_copy(tmp_path: Path) -> Path:
    source = robot_path(None).parent
    for name in ("airframe.yaml", "robot.urdf"):
        shutil.copy(source / name, tmp_path / name)
    return tmp_path


def test_user_robot_directory_is_accepted(robot_copy: Path) -> None:
    result = run_cli("model", "check", str(robot_copy), "--states", "5")
    assert result.returncode == 0, result.stderr
    assert "agreement: ok" in result.stdout


def test_run_writes_outputs_and_json(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = run_cli("run", "s1-setpoint", "--set", "duration_s=1", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "ok" and metrics["scenario"] == "s1-setpoint"
    for key in ("rmse_base_m", "rmse_ee_base_m", "mean_abs_yaw_error_rad", "final_base_error_m", "qp", "violations",
                "extremes", "wall_time_s", "real_time_factor", "control_step_us"):
        assert key in metrics
    assert sorted(p.name for p in out.iterdir()) == [".aeroarm.json", "config.yaml", "figures", "log.h5",
                                                      "metrics.json", "report.html"]
    manifest = json.loads((out / ".aeroarm.json").read_text())
    assert manifest["kind"] == "run" and manifest["entries"] == ["config.yaml", "figures", "log.h5", "metrics.json",
                                                                  "report.html"]
    assert manifest["files"] == sorted(str(p.relative_to(out)) for p in out.rglob("*")
                                       if p.is_file() and p.name != ".aeroarm.json")
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert figures == ["base_position.png", "end_effector.png", "joint_angles.png", "joint_torques.png",
                       "rotor_thrusts.png", "yaw.png"]
    for png in (out / "figures").iterdir():
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert json.loads((out / "metrics.json").read_text()) == metrics


def test_same_seed_same_log_and_csv_export(tmp_path: Path) -> None:
    import h5py
    import numpy as np

    runs = []
    for name in ("a", "b"):
        out = tmp_path / name
        result = run_cli("run", "s1-setpoint", "--set", "duration_s=0.5", "--seed", "3", "--out", str(out), "--json")
        assert result.returncode == 0, result.stderr
        runs.append(out)
    metrics = [json.loads((run / "metrics.json").read_text()) for run in runs]
    for m in metrics:  # wall-clock measurements differ between runs by nature
        for key in ("wall_time_s", "real_time_factor", "control_step_us"):
            m.pop(key)
        m["qp"].pop("solve_time_us_median")
    assert metrics[0] == metrics[1]
    with h5py.File(runs[0] / "log.h5") as a, h5py.File(runs[1] / "log.h5") as b:
        assert set(a) == set(b)
        for key in a:
            if not key.endswith("_us"):  # wall-clock timings are measurements, not simulation output
                np.testing.assert_array_equal(a[key][()], b[key][()])
        assert a.attrs["seed"] == 3
    result = run_cli("export", str(runs[0]), "--csv")
    assert result.returncode == 0, result.stderr
    thrusts = np.loadtxt(runs[0] / "csv" / "thrusts.csv", delimiter=",", skiprows=1)
    with h5py.File(runs[0] / "log.h5") as a:
        np.testing.assert_allclose(thrusts[:, 1:], a["thrusts"][()])
        np.testing.assert_allclose(thrusts[:, 0], a["time"][()])


def test_reproduce_writes_table_runs_and_overlays(tmp_path: Path) -> None:
    out = tmp_path / "reproduce"
    result = run_cli("reproduce", "--out", str(out), "--set", "duration_s=0.5", "--json", "--quiet")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    runs = report["runs"]
    assert len(runs) == 10 and all(m["status"] == "ok" and m["duration_s"] == 0.5 for m in runs.values())
    table = (out / "table.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| s")]
    assert len(rows) == 10 + 2 + 2  # ours, the paper's two reported s2 rows, the two s3 estimation rows
    assert "| s2-tracking | paper (reported) | on | — | 3.80, 1.70, 11.80 |" in table
    for key, metrics in runs.items():
        assert json.loads((out / "runs" / key / "metrics.json").read_text()) == metrics
        assert f"{1e3 * metrics['rmse_base_m'][2]:.2f}" in table
    for prefix in ("s1-setpoint-paper", "s1-setpoint-tuned", "s2-tracking-paper", "s2-tracking-tuned", "s3-sensing"):
        for name in ("base_position", "yaw", "end_effector"):
            assert (out / "figures" / f"{prefix}_{name}.png").stat().st_size > 10_000


def test_reproduce_bad_override_exit_2_and_nothing_written(tmp_path: Path) -> None:
    out = tmp_path / "reproduce"
    result = run_cli("reproduce", "--out", str(out), "--set", "uncertainty.mass_scale=-1")
    assert result.returncode == 2 and "uncertainty.mass_scale" in result.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_robot_with_a_continuous_joint_runs(robot_copy: Path, tmp_path: Path) -> None:
    urdf = robot_copy / "robot.urdf"
    text = urdf.read_text()
    turret = text.index('<joint name="turret" type="revolute">')
    limit_start = text.index("<limit", turret)
    limit_end = text.index("/>", limit_start) + 2
    text = (text[:turret] + '<joint name="turret" type="continuous">' + text[turret + 38:limit_start]
            + '<limit effort="1.6" velocity="10"/>' + text[limit_end:])
    urdf.write_text(text)
    out = tmp_path / "run"
    result = run_cli("run", "s1-setpoint", "--set", f"robot={robot_copy}", "--set", "duration_s=0.3", "--out", str(out),
                     "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.strip().splitlines()[-1])["status"] == "ok"


def test_out_never_replaces_a_foreign_directory(tmp_path: Path) -> None:
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    for out in (str(foreign), str(tmp_path / "mine" / "..")):
        result = run_cli("run", "s1-setpoint", "--set", "duration_s=0.1", "--out", out)
        assert result.returncode == 2 and "--out" in result.stderr
    assert (foreign / "thesis.tex").read_text() == "precious"
    run_dir = tmp_path / "run"
    for _ in range(2):  # an aeroarm run directory is replaced
        assert run_cli("run", "s1-setpoint", "--set", "duration_s=0.1", "--out", str(run_dir)).returncode == 0
    assert (run_dir / "metrics.json").is_file()


def test_controller_failure_at_the_first_step_is_reported(tmp_path: Path) -> None:
    out = tmp_path / "run"
    # 0.3 m above the reference: the PD asks for -2.7 m/s^2, leaving |pddot* + g e3| = 7.1 m/s^2, below the 9 allowed
    result = run_cli("run", "s1-setpoint", "--set", "controller.thrust_direction_min_norm=9", "--set",
                     "initial.base_position=[0, 0, 1.3]", "--out", str(out), "--json")
    assert result.returncode == 1 and "desired thrust direction undefined" in result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "failed" and metrics["rmse_base_m"] is None
    assert json.loads((out / "metrics.json").read_text()) == metrics
