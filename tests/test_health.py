"""Run statuses that mean something: lost, diverged (MuJoCo-reported instability, non-physical jumps), run
warnings, pre-flight feasibility, and the yaw task's escape from its antipodal point."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aeroarm.control.tasks.yaw_vector import MAX_PULL_RAD, pulled_target
from aeroarm.conventions import wrap_angle
from aeroarm.errors import InputError
from aeroarm.io.log import read_log
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.inverse_kinematics import closest_configuration
from aeroarm.plant.mujoco_plant import MujocoPlant, warnings_reported
from aeroarm.reference.tasks import yaw_vector
from aeroarm.robot.loader import robot_path
from aeroarm.sim.health import HealthConfig, TrackingMonitor, error_warning, saturation_warning
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import build, divergence, run
from aeroarm.sim.scenario import load_scenario
from aeroarm.state import RobotState


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd)


# --- lost -------------------------------------------------------------------------------------------------------


def test_tracking_monitor_needs_the_error_above_threshold_for_the_whole_window() -> None:
    monitor = TrackingMonitor(HealthConfig(lost_base_error_m=0.5, lost_after_s=1.0))
    dt = 0.005
    times = np.arange(0.0, 3.0, dt)
    # above for 0.9 s, one step below, then above for good from t = 1.0 s
    base = np.where((times < 0.9) | (times >= 1.0), 0.6, 0.4)
    causes = [(t, monitor.update(t, (b, 0.0, 0.0))) for t, b in zip(times, base)]
    first = next((t, c) for t, c in causes if c is not None)
    assert first[0] == pytest.approx(2.0, abs=dt / 2)
    assert "base position error above 0.5 m for 1.0 s since t = 1.000 s" in first[1]
    quiet = TrackingMonitor(HealthConfig())
    assert all(quiet.update(t, (0.0, 0.1, 0.9)) is None for t in times)  # below 0.15 m and 1 rad
    assert quiet.finish() is None
    yaw = TrackingMonitor(HealthConfig())
    assert "yaw error above 1.0 rad" in next(c for c in (yaw.update(t, (0.0, 0.0, 1.2)) for t in times) if c)


def test_an_error_above_threshold_at_the_end_is_lost() -> None:
    """Cut short by the end of the run, the window cannot elapse: the end itself is judged."""
    monitor = TrackingMonitor(HealthConfig())
    for t in np.arange(0.0, 1.6, 0.005):
        assert monitor.update(t, (1.9 if t > 1.2 else 0.0, 0.0, 0.0)) is None
    assert monitor.finish().startswith("tracking lost: base position error above 0.5 m at the end of the run")
    # 4 m in 1 s, ending with the run: feasible (67 deg of tilt, 50 of the 54 N available), but too fast to follow
    scenario = load_scenario("s1-setpoint", ["duration_s=1.6",
                                             "reference.base.segments=[{target: [4, 0, 1], t_start: 0.6, t_end: 1.6}]"])
    log = run(scenario)
    assert log.status == "lost" and "at the end of the run" in log.cause and log.cause.startswith("t = 1.600 s")


@pytest.mark.slow
def test_a_vehicle_that_never_turns_is_lost() -> None:
    """Yaw gains near zero: the base and the arm are fine, but the vehicle never turns to its 3 rad reference."""
    scenario = load_scenario("s1-setpoint", ["reference.yaw.segments.0.target=3.0", "duration_s=8",
                                             "controller.gains.kp_yaw=[1e-6, 1e-6, 1e-6]",
                                             "controller.gains.kv_yaw=[1e-6, 1e-6, 1e-6]"])
    log = run(scenario)
    assert log.status == "lost" and "yaw error above 1.0 rad for 1.0 s" in log.cause


@pytest.mark.slow
def test_strong_unmodelled_load_ends_lost_with_exit_1(tmp_path: Path) -> None:
    """The controller model believes the base weighs 0.3 kg (it weighs 1.5 kg): 11.8 N of gravity are unmodelled,
    more than the integral's 30 % saturation (9 N) can supply, so the vehicle sinks."""
    out = tmp_path / "run"
    result = run_cli("run", "s1-setpoint", "--set", "uncertainty.links=[base_link]", "--set",
                     "uncertainty.mass_scale=0.2", "--set", "duration_s=10", "--out", str(out), "--json")
    assert result.returncode == 1, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "lost"
    assert "base position error above 0.5 m for 1.0 s" in metrics["cause"]
    assert metrics["duration_s"] < 5.0  # stopped when lost, not at the end
    assert json.loads((out / "metrics.json").read_text()) == metrics
    assert result.stderr.strip().splitlines() == [f"aeroarm: simulation lost: {metrics['cause']}"]


# --- diverged -----------------------------------------------------------------------------------------------------


def test_mujoco_instability_is_detected_not_reset(robot) -> None:
    """A state MuJoCo calls unstable (|qvel| > 1e10) is reported through its warning counters; the state is left
    as it is (no silent auto-reset to the origin)."""
    plant = MujocoPlant(robot)
    state = RobotState(np.array([1.0, 2.0, 3.0]), np.eye(3), np.zeros(11), robot.airframe.home_posture)
    plant.reset(state)
    assert plant.instability() is None
    plant.data.qvel[7] = 1e12
    with warnings_reported():  # as a run does: MuJoCo neither prints it nor writes MUJOCO_LOG.TXT
        after = plant.step(np.full(4, 5.0), np.zeros(5))
    assert "DOF" in plant.instability()  # MuJoCo's own message, e.g. "Nan, Inf or huge value in QVEL at DOF 7"
    assert not np.allclose(np.nan_to_num(after.robot.position), 0.0)  # not reset to the origin


@pytest.mark.slow
def test_physics_instability_ends_diverged_and_leaves_no_mujoco_log(tmp_path: Path) -> None:
    """A joint damping far beyond what the arm's inertia and the 1 ms step can take: MuJoCo reports it, the run is
    diverged (exit 1) with the time and MuJoCo's message, and no MUJOCO_LOG.TXT appears in the current folder."""
    folder = tmp_path / "robot"
    shutil.copytree(robot_path(None).parent, folder)
    airframe = folder / "airframe.yaml"
    airframe.write_text(airframe.read_text().replace("joint_damping: 5.0e-4", "joint_damping: 1.0e+6"))
    result = run_cli("run", "s1-setpoint", "--set", f"robot={folder}", "--set", "duration_s=1", "--out",
                     str(tmp_path / "run"), "--json", cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "diverged" and "MuJoCo:" in metrics["cause"] and metrics["cause"].startswith("t = ")
    assert not list(tmp_path.rglob("MUJOCO_LOG.TXT"))


def test_non_physical_jump_is_divergence(robot) -> None:
    plant = MujocoPlant(robot)
    state = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(11), robot.airframe.home_posture)
    before = plant.reset(state)
    after = plant.step(np.full(4, 5.0), np.zeros(5), 5)
    assert divergence(plant, before, after) is None  # a real step is explained by its velocity
    plant.set_state(RobotState(after.robot.position + np.array([0.3, 0.0, 0.0]), after.robot.rotation,
                               after.robot.nu, after.robot.q))
    teleported = plant.observe()
    assert "non-physical jump" in divergence(plant, before, teleported)


# --- warnings -----------------------------------------------------------------------------------------------------


def test_error_and_saturation_warnings_say_what_and_when() -> None:
    time = 0.005 * np.arange(2000)
    error = np.full(time.size, 0.01)
    error[800:1000] = 0.2  # 4.0 s to 5.0 s
    error[900] = 0.3
    warning = error_warning("base position", time, error, 0.15, "m")
    assert warning.startswith("base position error peaked at 0.300 m at t = 4.50 s")
    assert "above 0.15 m for 1.00 s in all, first at t = 4.00 s" in warning
    assert error_warning("base position", time, error, 0.5, "m") is None
    thrusts = np.full((time.size, 4), 5.0)
    thrusts[400:600, 1] = 15.0  # 2.0 s to 3.0 s
    warning = saturation_warning(time, thrusts, 0.0, 15.0, 0.05)
    assert warning == "rotor thrust at a bound on 10.0 % of control steps (longest 1.00 s from t = 2.00 s)"
    assert saturation_warning(time, thrusts, 0.0, 15.0, 0.2) is None


@pytest.mark.slow
def test_large_bounded_errors_are_warned_on_a_finished_run() -> None:
    """S1 without the integral ends 45 mm off in z: no warning at the defaults, one with a 20 mm threshold."""
    scenario = load_scenario("s1-setpoint", ["controller.integral=false", "duration_s=6",
                                             "health.warn_base_error_m=0.02"])
    metrics = compute_metrics(scenario, build(scenario).truth, run(scenario))
    assert metrics["status"] == "ok"
    [warning] = [w for w in metrics["warnings"] if w.startswith("base position error peaked")]
    assert "above 0.02 m" in warning


# --- pre-flight ---------------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_thrust_range_below_hover_is_rejected_before_the_run(tmp_path: Path) -> None:
    """The two front rotors need 5.81 N to hover with the arm at home: a 5 N cap (and a 6 N cap, inside the 10 %
    margin) is rejected, exit 2, nothing written."""
    for cap in (5.0, 6.0):
        out = tmp_path / f"run{cap}"
        result = run_cli("run", "s1-setpoint", "--set", f"actuators.thrust_range=[0, {cap}]", "--out", str(out))
        assert result.returncode == 2, result.stderr
        [line] = result.stderr.strip().splitlines()
        assert "actuators.thrust_range" in line and "cannot hover at the start posture" in line
        assert not out.exists()


def test_hover_is_checked_at_the_waypoint_postures() -> None:
    """6.0 N hovers the home posture without margin (5.81 N) but not S2's first waypoint (6.004 N)."""
    scenario = load_scenario("s2-tracking", ["actuators.thrust_range=[0, 6.0]", "health.hover_margin=0"])
    with pytest.raises(InputError, match=r"cannot hover at reference\.end_effector\.segments\.0"):
        build(scenario)


@pytest.mark.slow
def test_end_effector_path_outside_reach_between_reachable_waypoints(tmp_path: Path) -> None:
    """Both waypoints are reachable, but the straight path between them cuts through the hole below the base the
    arm cannot fold into: rejected before the run with where it leaves and how far out it gets."""
    segments = ("reference.end_effector.segments=[{target: [0.25, 0.05, -0.33], t_start: 0, t_end: 3}, "
                "{target: [-0.25, 0.05, -0.33], t_start: 4, t_end: 7}]")
    out = tmp_path / "run"
    setup = build(load_scenario("s1-setpoint"))
    arm = ControllerModel(setup.truth)
    q_min, q_max = setup.truth.q_min + 0.0262, setup.truth.q_max - 0.0262
    for target in ([0.25, 0.05, -0.33], [-0.25, 0.05, -0.33]):  # each waypoint alone is reachable
        solution = closest_configuration(arm, np.array(target), q_min, q_max, [setup.truth.airframe.home_posture])
        assert solution.distance_m < 1e-6
    result = run_cli("run", "s1-setpoint", "--set", segments, "--set", "duration_s=8", "--out", str(out))
    assert result.returncode == 2
    [line] = result.stderr.strip().splitlines()
    assert "reference.end_effector.segments.1: the end-effector path leaves the arm's reach" in line
    distance_mm = float(line.split(" and is ")[1].split(" mm")[0])
    assert distance_mm > 50.0
    assert not out.exists()


def test_waypoints_after_the_end_of_the_run_are_not_required() -> None:
    far = "reference.end_effector.segments.3.target=[0.5, 0.0, -0.1]"  # unreachable; segment 3 starts at 34 s
    with pytest.raises(InputError, match="segments.3.target"):
        build(load_scenario("s2-tracking", [far]))
    build(load_scenario("s2-tracking", [far, "duration_s=30"]))


# --- yaw antipodal point --------------------------------------------------------------------------------------


def test_pulled_yaw_target_is_the_paper_law_up_to_90_degrees_and_never_vanishes_beyond() -> None:
    x = yaw_vector(0.3, 0.0, 0.0)[0]
    for error in np.linspace(-np.pi, np.pi, 73):
        x_d = yaw_vector(0.3 + error, 0.0, 0.0)[0]
        pulled = pulled_target(x, x_d)
        pull = np.cross(x, pulled)[2]  # the part of Kp (X_d - X) that S(X) can realise: sin of the angle
        if abs(error) <= MAX_PULL_RAD:
            np.testing.assert_array_equal(pulled, x_d)
        else:
            assert abs(pull) == pytest.approx(1.0, abs=1e-12)
            assert np.linalg.norm(pulled) == pytest.approx(1.0) and pulled[2] == 0.0
        if abs(error) > 1e-9 and abs(abs(error) - np.pi) > 1e-9:  # turns the short way (minus: X = R^T e1)
            assert np.sign(pull) == -np.sign(error)


@pytest.mark.slow
def test_a_yaw_step_of_pi_converges(tmp_path: Path) -> None:
    """Reference yaw pi from the start, the vehicle at yaw 0 (a deliberate step: the lost threshold is raised, or
    the start check refuses it): the paper's pull is zero there; with the pull held at its 90-degree value beyond,
    the vehicle turns and settles, the base held."""
    out = tmp_path / "run"
    result = run_cli("run", "s1-setpoint", "--set", "reference.yaw.start=3.141592653589793", "--set",
                     "reference.yaw.segments=[]", "--set", "duration_s=12", "--set", "health.lost_yaw_error_rad=3.2",
                     "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["status"] == "ok"
    assert metrics["final_yaw_error_rad"] < 0.01
    assert metrics["final_base_error_m"] < 0.01
    rotation = read_log(out / "log.h5", ["rotation"])["rotation"]
    yaw = np.arctan2(rotation[:, 1, 0], rotation[:, 0, 0])
    assert abs(yaw[0]) < 1e-9 and abs(wrap_angle(np.pi - yaw[len(yaw) // 4])) < np.pi - 0.5  # turned early on


def test_a_run_may_not_start_lost() -> None:
    """A start 2 m from the base reference (or with the arm 0.34 m from its reference) would count as lost from
    t = 0: rejected, naming the field and the threshold that allows it."""
    with pytest.raises(InputError, match=r"initial.base_position: the run starts 2.000 m .* health.lost_base_error_m"):
        build(load_scenario("s1-setpoint", ["initial.base_position=[2, 0, 1]"]))
    build(load_scenario("s1-setpoint", ["initial.base_position=[2, 0, 1]", "health.lost_base_error_m=2.5"]))
    with pytest.raises(InputError, match=r"initial.joints: .* health.lost_ee_error_m"):
        build(load_scenario("s1-setpoint", ["initial.joints=[0, 0, 0, 0, 0]"]))
    with pytest.raises(InputError, match=r"initial.yaw: the run starts 3.142 rad .* health.lost_yaw_error_rad"):
        build(load_scenario("s1-setpoint", ["reference.yaw.start=3.141592653589793"]))

