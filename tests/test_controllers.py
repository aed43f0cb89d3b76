"""Pluggable controllers: tasks and limits as lists, the unconstrained ablation, the controller type in the scenario."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from aeroarm.control.config import ControllerConfig
from aeroarm.control.controller import ActuatorLimits
from aeroarm.control.factory import integral_action, make_controller, wbc_limits, wbc_tasks
from aeroarm.control.qp import make_solver
from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks import RowTask, TaskRows
from aeroarm.control.wbc import WholeBodyController
from aeroarm.conventions import JOINTS, Matrix, Vector, selector
from aeroarm.model import ControllerModel
from aeroarm.reference.quintic import QuinticTrajectory
from aeroarm.reference.tasks import TaskReference, YawTrajectory
from aeroarm.robot.loader import load_robot
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario
from aeroarm.state import RobotState

DT = 0.005


@pytest.fixture(scope="module")
def robot():
    return load_robot("default")


def hover_state(robot) -> RobotState:
    return RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints), robot.airframe.home_posture)


def hold_reference(robot) -> TaskReference:
    ee_home = ControllerModel(robot).arm_kinematics(robot.airframe.home_posture, np.zeros(robot.n_joints))[0]
    return TaskReference(QuinticTrajectory([0.0, 0.0, 1.0]), YawTrajectory(0.0), QuinticTrajectory(ee_home))


@dataclass(frozen=True)
class TurretAcceleration(RowTask):
    """A task of one's own, written outside aeroarm: the first joint's acceleration towards ``target``."""

    target: float
    weight: float
    name: str = "turret_acceleration"

    def rows(self, inputs: StepInputs) -> TaskRows:
        jacobian = selector(inputs.state.nu.size, JOINTS)[:1]
        return TaskRows(self.name, jacobian, np.zeros(1), np.array([self.target]), np.array([self.weight]),
                        np.array([self.target - inputs.state.dq[0]]))


@dataclass(frozen=True)
class TurretAccelerationBound:
    """A limit of one's own: the first joint's acceleration at most ``bound`` [rad/s^2]."""

    bound: float
    name: str = "turret_bound"
    equality: bool = False
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        return selector(inputs.state.nu.size, JOINTS)[:1], np.array([self.bound])


def controller_with(robot, extra_tasks=(), extra_limits=()) -> WholeBodyController:
    config = ControllerConfig()
    actuators = ActuatorLimits.of(robot)
    return WholeBodyController("custom", ControllerModel(robot), [*wbc_tasks(config, robot), *extra_tasks],
                               [*wbc_limits(config, robot, DT), *extra_limits], make_solver("daqp"),
                               integral_action(config, actuators), actuators, DT)


def test_a_task_of_ones_own_enters_the_objective_without_touching_the_assembly(robot) -> None:
    state, reference = hover_state(robot), hold_reference(robot).at(0.0)
    plain = controller_with(robot)
    plain.reset(state)
    added = controller_with(robot, [TurretAcceleration(target=5.0, weight=1e4)])
    added.reset(state)
    before = plain.build_problem(state, reference)
    after = added.build_problem(state, reference)
    x_before = make_solver("daqp").solve(before.problem).x
    x_after = make_solver("daqp").solve(after.problem).x
    assert abs(x_before[6]) < 0.5  # holding still, the turret is not accelerated
    assert x_after[6] == pytest.approx(5.0, abs=0.1)  # weighted 1e4, the task wins over the regulariser
    command = added.step(state, reference)
    assert command.diagnostics["task_error_turret_acceleration"] == pytest.approx([5.0])


def test_a_limit_of_ones_own_bounds_the_solution_and_reports_its_rows(robot) -> None:
    state, reference = hover_state(robot), hold_reference(robot).at(0.0)
    controller = controller_with(robot, [TurretAcceleration(target=5.0, weight=1e4)], [TurretAccelerationBound(2.0)])
    controller.reset(state)
    built = controller.build_problem(state, reference)
    x = make_solver("daqp").solve(built.problem).x
    assert x[6] <= 2.0 + 1e-9 and x[6] == pytest.approx(2.0, abs=1e-6)
    command = controller.step(state, reference)
    assert command.diagnostics["active_turret_bound"] == 1
    assert "turret_bound" in controller.attrs["qp_active_rows"].split(",")


def test_the_unconstrained_ablation_keeps_only_the_underactuation_rows_and_clips(robot) -> None:
    """Thrust limit lowered to 6 N with a climb demanded: the QP meets it exactly (no clipping), the ablation's
    command exceeds it and is clipped to it; both keep the body x, y force at zero."""
    low = dataclasses.replace(robot, airframe=dataclasses.replace(robot.airframe, thrust_max=6.0))
    state = hover_state(low)
    ee_home = ControllerModel(low).arm_kinematics(low.airframe.home_posture, np.zeros(low.n_joints))[0]
    reference = TaskReference(QuinticTrajectory([0.5, 0.0, 2.0]), YawTrajectory(0.0), QuinticTrajectory(ee_home)).at(0.0)
    commands = {}
    for kind in ("wbc-qp", "wbc-unconstrained"):
        controller = make_controller(ControllerConfig(type=kind), ControllerModel(low), DT)
        controller.reset(state)
        commands[kind] = controller.step(state, reference)
        assert controller.name == f"{kind} (paper)"
    qp, ablation = commands["wbc-qp"], commands["wbc-unconstrained"]
    assert qp.thrusts.max() <= 6.0 + 1e-6 and not qp.diagnostics["clipped_thrust"]
    assert qp.diagnostics["active_thrust"] > 0
    assert ablation.diagnostics["clipped_thrust"] and ablation.thrusts.max() == 6.0
    assert "active_thrust" not in ablation.diagnostics and ablation.diagnostics["qp_active"].size == 0
    for command in (qp, ablation):  # u is what the rotors apply, along body z only
        wrench = ActuatorLimits.of(low).allocation.wrench(command.thrusts)
        np.testing.assert_allclose(command.generalised_force[0:3], wrench[0] * state.rotation[:, 2], atol=1e-9)


def test_a_scenario_runs_the_controller_its_type_names() -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=1", "controller.type=wbc-unconstrained"])
    setup = build(scenario)
    log = run(scenario, setup=setup)
    assert log.status == "ok" and log.controller == "wbc-unconstrained (paper)"
    assert log.attrs["controller"] == "wbc-unconstrained (paper)"
    assert "active_thrust" not in log.arrays and "clipped_thrust" in log.arrays


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True, timeout=300,
                          cwd=cwd)


@pytest.mark.parametrize(("override", "field", "words"), [
    ("controller.type=pid", "controller.type", "unknown type 'pid' (expected one of wbc-qp, wbc-unconstrained, wbc-hqp, geometric)"),
    ("controller.gains.kp_base=[1, 1, 1]", "controller.gains", "type geometric does not take it"),
])
def test_a_wrong_controller_type_or_field_is_one_line_naming_it(override: str, field: str, words: str,
                                                                tmp_path: Path) -> None:
    result = run_cli("run", "s1-setpoint", "--set", "controller.type=geometric", "--set", override, "--out",
                     str(tmp_path / "run"))
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert f"{field}: " in result.stderr and words in result.stderr
    assert not (tmp_path / "run").exists()


def test_metrics_name_the_controller(tmp_path: Path) -> None:
    result = run_cli("run", "s1-setpoint", "--set", "duration_s=1", "--out", str(tmp_path / "run"), "--json")
    assert result.returncode == 0, result.stderr
    metrics = json.loads(result.stdout.strip().splitlines()[-1])
    assert metrics["controller"] == {"type": "wbc-qp", "name": "wbc-qp (paper)", "integral": True}
    assert metrics["clipped_steps"] == {"thrust": 0, "joint_torque": 0}
