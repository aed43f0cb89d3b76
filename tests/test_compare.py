"""`aeroarm compare` and the Python API, as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aeroarm.experiments.compare import controller_types, scenarios_per_controller

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True, timeout=600)


def test_compare_s4_limits_the_constraints_bind_and_the_ablation_needs_clipping(tmp_path: Path) -> None:
    out = tmp_path / "compare"
    result = run_cli("compare", "s4-limits", "--out", str(out), "--json", "--quiet")
    report = json.loads(result.stdout.strip().splitlines()[-1])
    runs = report["runs"]
    assert list(runs) == ["wbc-qp", "wbc-unconstrained", "wbc-hqp", "geometric"]
    assert all(m["status"] in ("ok", "lost", "diverged", "failed") for m in runs.values())
    assert result.returncode == (0 if all(m["status"] == "ok" for m in runs.values()) else 1)
    qp = runs["wbc-qp"]
    assert qp["status"] == "ok", qp["cause"]
    assert qp["violations"] == {"thrust": 0, "joint_torque": 0, "joint_position": 0}
    assert qp["clipped_steps"] == {"thrust": 0, "joint_torque": 0}
    assert qp["qp"]["active_fraction"]["thrust"] >= 0.03  # 4.6 % of the steps: the tilt limit keeps it from 9 %
    assert qp["qp"]["active_fraction"]["joint_position"] > 0.0
    ablation = runs["wbc-unconstrained"]
    steps = ablation["duration_s"] * 200 + 1
    assert ablation["clipped_steps"]["thrust"] >= 0.01 * steps
    table = (out / "table.md").read_text()
    for m in runs.values():
        assert m["controller"]["name"] in table
    for name in ("base_position", "yaw", "end_effector", "rotor_thrusts", "joint_angles"):
        assert (out / "figures" / f"compare_{name}.png").stat().st_size > 10_000
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(runs)


def test_compare_rejects_unknown_controllers_and_a_controller_type_set(tmp_path: Path) -> None:
    for args, words in ((("--controllers", "wbc-qp,pid"), "--controllers wbc-qp,pid: expected distinct names"),
                        (("--set", "controller.type=geometric"), "compare sets the controller type itself")):
        result = run_cli("compare", "s1-setpoint", *args, "--out", str(tmp_path / "c"))
        assert result.returncode == 2 and words in result.stderr, result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "c").exists()


def test_the_api_example_runs(tmp_path: Path) -> None:
    result = subprocess.run([sys.executable, str(ROOT / "examples" / "api_quickstart.py"), str(tmp_path / "run")],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("wbc-qp, tuned") and " ok " in lines[0]
    assert lines[1].startswith("geometric") and " ok " in lines[1]
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["controller"]["name"] == "wbc-qp (tuned)" and metrics["duration_s"] == 6.0



def test_a_contact_scenario_compares_the_controllers_with_a_contact_mode() -> None:
    # by default every type; with a contact plan the whole-body ones (the geometric baseline has no contact mode),
    # which then run the scenario as it is
    assert "geometric" in controller_types(None) and "geometric" not in controller_types(None, contact=True)
    scenarios = scenarios_per_controller("s11-wall-push", controller_types(None, contact=True), [])
    assert set(scenarios) == {"wbc-qp", "wbc-unconstrained", "wbc-hqp"}
    assert all(s.controller.contact is not None and s.controller.label == "paper" for s in scenarios.values())
