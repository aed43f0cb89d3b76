"""The closed-loop runner: physics at physics_hz, control at control_hz with zero-order hold.

The plant and the controller meet only here, through plain arrays. Each control step records the true
state, the reference, task errors, commands and QP diagnostics. Divergence (non-finite state or command,
tilt beyond 80 deg, |p_B| > 100 m, joint rate beyond 1e3 rad/s) or a controller error stops the run with
its time and cause.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from aeroarm.control.wbc import Command, WholeBodyController
from aeroarm.conventions import E3, rot_z
from aeroarm.errors import InputError, SimulationError
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.check import static_hover_command
from aeroarm.model.inverse_kinematics import closest_configuration
from aeroarm.plant.mujoco_plant import MujocoPlant, PlantState
from aeroarm.reference.tasks import TaskReference
from aeroarm.robot.description import RobotDescription
from aeroarm.robot.loader import load_robot
from aeroarm.robot.perturbation import perturb
from aeroarm.sim.scenario import Scenario, initial_joints
from aeroarm.sim.sensing import SensingLoop
from aeroarm.state import RobotState

MAX_TILT_RAD = np.deg2rad(80.0)
MAX_POSITION_M = 100.0
MAX_RATE = 1e3
REACH_TOLERANCE_M = 1e-4


@dataclass
class RunLog:
    """Per-control-step records (arrays after :meth:`finish`). Frames as in :mod:`aeroarm.conventions`."""

    columns: dict[str, list] = field(default_factory=dict)
    status: str = "ok"
    cause: str = ""
    wall_time_s: float = 0.0
    control_step_us: list[float] = field(default_factory=list)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    attrs: dict[str, str] = field(default_factory=dict)
    """Constant descriptions of logged columns (e.g. the QP's inequality row names)."""

    def add(self, **values) -> None:
        for key, value in values.items():
            self.columns.setdefault(key, []).append(value)

    def finish(self) -> dict[str, np.ndarray]:
        self.arrays = {k: np.asarray(v) for k, v in self.columns.items()}
        return self.arrays


def divergence(truth: PlantState) -> str | None:
    robot = truth.robot
    if not robot.is_finite():
        return "non-finite state"
    tilt = float(np.arccos(np.clip((robot.rotation @ E3)[2], -1.0, 1.0)))
    if tilt > MAX_TILT_RAD:
        return f"tilt {np.rad2deg(tilt):.1f} deg beyond 80 deg"
    if np.linalg.norm(robot.position) > MAX_POSITION_M:
        return f"|p_B| = {np.linalg.norm(robot.position):.1f} m beyond 100 m"
    if np.abs(robot.nu).max() > MAX_RATE:
        return "velocity blow-up"
    return None


def build(scenario: Scenario) -> tuple[RobotDescription, RobotDescription, TaskReference, RobotState]:
    """True description, controller-model description, reference and initial state of a scenario."""
    truth = load_robot(scenario.robot)
    overrides = scenario.actuators
    airframe = truth.airframe
    if overrides.thrust_range is not None:
        low, high = overrides.thrust_range
        if not 0.0 <= low < high:
            raise InputError(f"actuators.thrust_range: expected [min, max] with 0 <= min < max, got [{low}, {high}]")
        airframe = dataclasses.replace(airframe, thrust_min=low, thrust_max=high)
    if overrides.motor_time_constant is not None:
        airframe = dataclasses.replace(airframe, motor_time_constant=overrides.motor_time_constant)
    truth = dataclasses.replace(truth, airframe=airframe)
    u = scenario.uncertainty
    model = (
        perturb(truth, u.links, u.mass_scale, u.inertia_scale, u.drop_products_of_inertia) if u.enabled else truth
    )
    q0 = initial_joints(scenario, truth.airframe.home_posture)
    if q0.shape != (truth.n_joints,) or np.any(q0 < truth.q_min) or np.any(q0 > truth.q_max):
        raise InputError(f"initial.joints: expected {truth.n_joints} angles [rad] inside the joint limits "
                         f"{np.round(truth.q_min, 3).tolist()} .. {np.round(truth.q_max, 3).tolist()}, got {q0.tolist()}")
    arm = ControllerModel(truth)
    ee_home, _, _ = arm.arm_kinematics(truth.airframe.home_posture, np.zeros(truth.n_joints))
    check_reachable(scenario, truth, arm, ee_home)
    reference = scenario.reference.build(ee_home)
    state = RobotState(
        np.array(scenario.initial.base_position), rot_z(scenario.initial.yaw), np.zeros(6 + truth.n_joints), q0
    )
    return truth, model, reference, state


def check_reachable(scenario: Scenario, robot: RobotDescription, arm: ControllerModel, ee_home: np.ndarray) -> None:
    """Every end-effector waypoint must be reachable with the joints inside their limits less the controller's
    margin (the true arm's kinematics); otherwise an :class:`InputError` names the waypoint."""
    margin = scenario.controller.joint_limits.margin_rad
    q_min, q_max = robot.q_min + margin, robot.q_max - margin
    if np.any(q_min >= q_max):
        joint = robot.joint_names[int(np.argmax(q_min >= q_max))]
        raise InputError(f"controller.joint_limits.margin_rad = {margin} rad leaves no range for joint '{joint}'")
    starts = [robot.airframe.home_posture]
    for name, point in scenario.reference.end_effector.waypoints(ee_home):
        solution = closest_configuration(arm, point, q_min, q_max, starts)
        if solution.distance_m > REACH_TOLERANCE_M:
            raise InputError(
                f"{name} = {np.round(point, 4).tolist()} m (base frame) is not reachable inside the joint limits "
                f"less {margin:.4f} rad (closest {1e3 * solution.distance_m:.1f} mm away)"
            )
        starts.append(solution.q)


def run(scenario: Scenario, progress: Callable[[float], None] | None = None) -> RunLog:
    truth_description, model_description, reference, state = build(scenario)
    plant = MujocoPlant(truth_description, timestep=1.0 / scenario.rates.physics_hz, integrator=scenario.integrator)
    controller = WholeBodyController(ControllerModel(model_description), scenario.controller, scenario.control_period)
    # At rest means hovering before t = 0: the held command (and the rotor-lag state) balance the true gravity.
    truth = plant.reset(state, *static_hover_command(ControllerModel(truth_description), state))
    sensing = SensingLoop(scenario.sensing, scenario.seed, scenario.control_period) if scenario.sensing.enabled else None
    feed_estimate = sensing is not None and scenario.sensing.controller_input == "estimate"
    control_every = scenario.ticks_per(scenario.rates.control_hz)
    imu_every = scenario.ticks_per(scenario.sensing.imu.rate_hz) if sensing is not None else 0
    log = RunLog()
    n_ticks = int(round(scenario.duration_s * scenario.tick_hz))
    per_tick = scenario.physics_steps_per_tick
    start = time.perf_counter()
    for k in range(n_ticks + 1):
        t = k / scenario.tick_hz
        if sensing is not None and k % imu_every == 0:
            sensing.imu_tick(plant, truth.robot)
        if k % control_every == 0:
            estimate = None
            if sensing is not None:
                sensing.encoder_tick(truth.robot.q)
                estimate = sensing.estimate()
                if not estimate.is_finite():
                    log.status, log.cause = "diverged", f"t = {t:.3f} s: non-finite state estimate"
                    break
            seen = estimate if feed_estimate else truth.robot
            if k == 0:
                controller.reset(seen)
            ref = reference.at(t)
            tick = time.perf_counter()
            try:
                command = controller.step(seen, ref)
            except SimulationError as exc:
                log.status, log.cause = "failed", f"t = {t:.3f} s: {exc}"
                break
            log.control_step_us.append((time.perf_counter() - tick) * 1e6)
            record(log, t, truth, ref, command)
            if sensing is not None:
                record_estimate(log, sensing, estimate)
            if not (np.all(np.isfinite(command.thrusts)) and np.all(np.isfinite(command.joint_torques))):
                log.status, log.cause = "diverged", f"t = {t:.3f} s: non-finite command"
                break
        if k == n_ticks:
            break
        truth = plant.step(command.thrusts, command.joint_torques, per_tick)
        cause = divergence(truth)
        if cause is not None:
            log.status, log.cause = "diverged", f"t = {truth.time:.3f} s: {cause}"
            break
        if progress is not None:
            progress(truth.time)
    log.wall_time_s = time.perf_counter() - start
    log.finish()
    return log


def record_estimate(log: RunLog, sensing: SensingLoop, estimate: RobotState) -> None:
    """The state the estimators produced at this control step (the controller's input when fed back)."""
    log.add(
        est_position=estimate.position,
        est_rotation=estimate.rotation,
        est_nu=estimate.nu,
        est_q=estimate.q,
        est_gyro_bias=sensing.navigation.gyro_bias,
    )


def record(log: RunLog, t: float, truth: PlantState, ref, command: Command) -> None:
    robot = truth.robot
    log.add(
        time=t,
        base_position=robot.position,
        rotation=robot.rotation,
        nu=robot.nu,
        q=robot.q,
        ee_position_base=truth.ee_position_base,
        ref_base_position=np.asarray(ref.base_pos),
        ref_yaw=float(ref.yaw),
        ref_ee_position_base=np.asarray(ref.ee_pos),
        thrusts=command.thrusts,
        joint_torques=command.joint_torques,
        generalised_force=command.generalised_force,
        integral_velocity_error=command.integral_velocity_error,
        qp_iterations=command.qp_iterations,
        qp_solve_time_us=command.qp_solve_time_us,
        qp_status=command.qp_status,
        qp_ok=command.fallback == 0,
        qp_fallback=command.fallback,
        qp_active=command.active_set,
        active_thrust=command.active_count("thrust"),
        active_joint_torque=command.active_count("joint_torque"),
        active_joint_position=command.active_count("joint_position"),
        integral_saturated=command.integral_saturated,
        **{f"task_error_{task.name}": task.error for task in command.tasks},
    )
    if "qp_active_rows" not in log.attrs:  # constant over the run: once
        log.attrs["qp_active_rows"] = ",".join(command.row_names)
