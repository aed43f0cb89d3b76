"""The closed-loop runner: physics at physics_hz, control at control_hz with zero-order hold.

The plant and the controller (any :class:`~aeroarm.control.controller.Controller`) meet only here, through plain
arrays. Each control step appends a row (:mod:`aeroarm.sim.recording`) to the run's log (streamed to ``log.h5``
when a path is given). The run stops with its time and cause when it

- diverges: MuJoCo reports an unstable state, the state or a command is not finite, the base tilts beyond
  80 deg, |p_B| exceeds 100 m, a rate exceeds 1e3, or the base moves in a way its velocity cannot explain;
- fails: the controller or the estimator cannot produce a command, a robot shape other than the tool struck a
  surface (a rotor strike), or (judged when it ends) the run broke a
  limit: a commanded rotor thrust or joint torque, or a measured joint angle, beyond its range;
- loses tracking (``lost``): the base or end-effector error stays above the ``health`` thresholds.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroarm.control.contact_phases import ContactPhases
from aeroarm.control.controller import Conditions, Controller
from aeroarm.control.factory import make_controller
from aeroarm.conventions import Vector, rot_z
from aeroarm.errors import InputError, SimulationError
from aeroarm.io.log import StepLog
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.hover import static_hover_command
from aeroarm.plant.mujoco_plant import MujocoPlant, PlantState, warnings_reported
from aeroarm.reference.tasks import SampledReference, TaskReference, TaskSample
from aeroarm.robot.description import Inertial, RobotDescription
from aeroarm.robot.loader import load_robot
from aeroarm.robot.perturbation import perturb
from aeroarm.seeding import rng
from aeroarm.sensors import ForceTorqueSensor
from aeroarm.sim.health import LimitMonitor, TrackingMonitor
from aeroarm.sim.preflight import MAX_TILT_DEG, FeasibilityInputs, Footprint, check_feasibility, check_memory
from aeroarm.sim.recording import ESTIMATE_COLUMNS, STEP_COLUMNS, RunLog, estimate_columns, step_columns
from aeroarm.sim.scenario import Scenario, initial_joints, scenario_yaml
from aeroarm.sim.sensing import SensingLoop
from aeroarm.sim.status import RunStatus
from aeroarm.state import RobotState
from aeroarm.world.disturbances import check_disturbances
from aeroarm.world.effect import Effect, Told
from aeroarm.world.world import World

MAX_TILT_RAD = np.deg2rad(MAX_TILT_DEG)
MAX_POSITION_M = 100.0
MAX_RATE = 1e3
JUMP_TOLERANCE_M = 1e-2
JUMP_ACCELERATION = 100.0
"""A tick's base displacement may differ from its trapezoidal velocity integral by JUMP_TOLERANCE_M, plus 5 % of
the displacement, plus what an acceleration change of JUMP_ACCELERATION [m/s^2] (10 g, beyond any multirotor in
free flight) over the tick explains, 0.5 A dt^2; more is a non-physical jump."""

@dataclass(frozen=True)
class Setup:
    """What a scenario builds before it runs: true and controller-model descriptions, reference, initial state."""

    truth: RobotDescription
    model: RobotDescription
    reference: TaskReference
    initial: RobotState
    hover: tuple[Vector, Vector]
    """Rotor thrusts [N] and joint torques [N m] that hold the true robot at rest at the initial state (the
    command held before t = 0)."""
    footprint: Footprint | None = None
    """What the run needs that grows with its length (set by :func:`build` once it has measured a logged row)."""


def divergence(plant: MujocoPlant, previous: PlantState, truth: PlantState) -> str | None:
    """Why the plant state after one tick is not physical, or None."""
    warning = plant.instability()
    if warning is not None:
        return f"MuJoCo: {warning.rstrip('.')}"
    robot = truth.robot
    if not robot.is_finite():
        return "non-finite state"
    tilt = math.acos(min(max(float(robot.rotation[2, 2]), -1.0), 1.0))  # angle between R e3 and e3
    if tilt > MAX_TILT_RAD:
        return f"tilt {np.rad2deg(tilt):.1f} deg beyond 80 deg"
    position = robot.position
    if math.sqrt(position.dot(position)) > MAX_POSITION_M:
        return f"|p_B| = {np.linalg.norm(position):.1f} m beyond 100 m"
    if float(np.abs(robot.nu).max()) > MAX_RATE:
        return "velocity blow-up"
    moved = position - previous.robot.position
    dt = truth.time - previous.time
    gap_vector = moved - 0.5 * dt * (robot.linear_velocity + previous.robot.linear_velocity)
    gap, distance = math.sqrt(gap_vector.dot(gap_vector)), math.sqrt(moved.dot(moved))
    if gap > JUMP_TOLERANCE_M + 0.05 * distance + 0.5 * JUMP_ACCELERATION * dt**2:
        return f"non-physical jump: the base moved {distance:.3f} m, its velocity explains {gap:.3f} m less"
    return None


@dataclass(frozen=True)
class TrueRobot:
    """The robot a scenario flies (its airframe with the ``actuators`` overrides), accepted by MuJoCo, with the
    model pre-flight checks on and its end effector's position at home [m, base frame]."""

    description: RobotDescription
    arm: ControllerModel
    ee_home: Vector


class BuildCache:
    """What :func:`build` reuses across the scenarios it is given (a campaign's runs differ in a few values): the
    true robot by the fields it is made of, the feasibility verdict by its inputs on that robot
    (:class:`~aeroarm.sim.preflight.FeasibilityInputs`), a logged row's size by what decides the columns. For
    scenarios built in one go (a robot's files are read once)."""

    def __init__(self) -> None:
        self._robots: dict[str, TrueRobot] = {}
        self._verdicts: dict[str, str | None] = {}
        self._row_bytes: dict[str, int] = {}

    def true_robot(self, scenario: Scenario) -> TrueRobot:
        key = _robot_key(scenario)
        if key not in self._robots:
            self._robots[key] = true_robot(scenario)
        return self._robots[key]

    def check_feasibility(self, scenario: Scenario, robot: TrueRobot, reference: TaskReference,
                          q0: np.ndarray) -> None:
        inputs = FeasibilityInputs.of(scenario)
        key = json.dumps([_robot_key(scenario), inputs.key()])
        if key not in self._verdicts:
            try:
                check_feasibility(inputs, robot.description, robot.arm, robot.ee_home, reference, q0)
                self._verdicts[key] = None
            except InputError as exc:
                self._verdicts[key] = str(exc)
        if self._verdicts[key] is not None:
            raise InputError(self._verdicts[key])

    def row_bytes(self, scenario: Scenario, setup: Setup) -> int:
        key = json.dumps([_robot_key(scenario), scenario.controller.model_dump(mode="json"), scenario.sensing.enabled,
                          [entry.type for entry in scenario.disturbances]])  # the columns the world adds
        if key not in self._row_bytes:
            self._row_bytes[key] = logged_row_bytes(scenario, setup)
        return self._row_bytes[key]


def _robot_key(scenario: Scenario) -> str:
    """What the true robot is made of: the robot, the actuator overrides, the physics step and integrator."""
    return json.dumps([scenario.robot, scenario.actuators.model_dump(mode="json"), scenario.rates.physics_hz,
                       scenario.integrator])


PHASE_COLUMNS = {
    "contact_phase": "the contact plan's phase: 0 free, 1 approach, 2 contact, 3 release (docs/contact.md)",
    "contact_force_set": "the set normal force [N] (0 outside contact)",
    "contact_force_target": "the normal force the QP was told to apply after the force PI [N] (0 outside contact)",
    "contact_force_measured": "the wrist F/T sensor's normal force n . f (world) the phases saw [N]",
    "contact_force_true": "the force the surfaces apply to the tool, world [N] (MuJoCo's, the sensor's true reading)",
    "contact_force_true_normal": "its normal component n . f [N]",
}
"""Logged per control step when the scenario has a contact plan."""
CONTACT_COLUMNS = {
    "contact_wrench_tool": "the wrench the surfaces apply to the tool [force (N); torque (N m)] at the tool tip's "
                           "centre, end-effector frame (the wrist F/T sensor's true reading)",
    "contact_wrench_measured": "the wrist F/T sensor's last output of that wrench [force (N); torque (N m)], "
                               "end-effector frame (bias, noise, range, resolution, low-pass: sensing.force_torque)",
}
"""Logged per control step when the scenario has surfaces."""


def true_robot(scenario: Scenario) -> TrueRobot:
    """Load the robot, apply the actuator overrides and check that MuJoCo accepts it."""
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
    lag, step = airframe.motor_time_constant, 1.0 / scenario.rates.physics_hz
    if lag is not None and lag < step:
        where = "actuators.motor_time_constant" if overrides.motor_time_constant is not None else \
            f"{truth.source}: motor_time_constant"
        raise InputError(f"{where} = {lag} s is shorter than the physics step ({step} s), which cannot resolve it; "
                         "use null for ideal rotors")
    truth = dataclasses.replace(truth, airframe=airframe)
    MujocoPlant(truth, timestep=step, integrator=scenario.integrator, surfaces=scenario.surfaces)  # MuJoCo accepts it
    arm = ControllerModel(truth)  # the true robot's model: pre-flight checks and the hover command
    return TrueRobot(truth, arm, arm.arm_kinematics(truth.airframe.home_posture, np.zeros(truth.n_joints))[0])


def logged_row_bytes(scenario: Scenario, setup: Setup) -> int:
    """The bytes a control step of this scenario's run adds to its log: the row of a run of one control period
    (the same columns at every step), kept in memory. 0 when that run logs no step (nor will the whole run)."""
    probe = run(scenario.model_copy(update={"duration_s": scenario.control_period}), None, None, setup)
    return probe.steps.row_bytes()


def build(scenario: Scenario, log_in_memory: bool = False, cache: BuildCache | None = None) -> Setup:
    """Load, perturb and check a scenario (pre-flight, :mod:`aeroarm.sim.preflight`): its feasibility, then the
    memory its run needs (its log kept in memory when ``log_in_memory``, else streamed to a file) against what
    the machine has; raises :class:`InputError` naming the field when it cannot run. ``cache`` carries what
    scenarios built one after another share. The disk a run folder needs is checked by the command that writes
    it (:func:`~aeroarm.sim.preflight.check_disk` on ``Setup.footprint``)."""
    cache = BuildCache() if cache is None else cache
    robot = cache.true_robot(scenario)
    truth = robot.description
    try:
        check_disturbances(scenario.disturbances, truth, scenario.sensing.enabled, scenario.duration_s)
    except ValueError as exc:
        raise InputError(str(exc)) from exc
    u = scenario.uncertainty
    model = (
        perturb(truth, u.links, u.mass_scale, u.inertia_scale, u.drop_products_of_inertia, u.com_offsets)
        if u.enabled else truth
    )
    q0 = initial_joints(scenario, truth.airframe.home_posture)
    if q0.shape != (truth.n_joints,) or np.any(q0 < truth.q_min) or np.any(q0 > truth.q_max):
        raise InputError(f"initial.joints: expected {truth.n_joints} angles [rad] inside the joint limits "
                         f"{np.round(truth.q_min, 3).tolist()} .. {np.round(truth.q_max, 3).tolist()}, got {q0.tolist()}")
    reference = scenario.reference.build(robot.ee_home)
    cache.check_feasibility(scenario, robot, reference, q0)
    state = RobotState(
        np.array(scenario.initial.base_position), rot_z(scenario.initial.yaw), np.zeros(6 + truth.n_joints), q0
    )
    if scenario.surfaces:
        at_start = MujocoPlant(truth, surfaces=scenario.surfaces)
        at_start.reset(state)
        touching = at_start.touching()
        if touching is not None:
            raise InputError(f"surfaces.{touching[1]}: {touching[0]} touches it at the start (initial state); only the "
                             "tool may touch a surface")
    if scenario.contact is not None:
        check_contact_force(scenario, truth)
    setup = Setup(truth, model, reference, state, static_hover_command(robot.arm, state))
    footprint = Footprint.of(scenario, cache.row_bytes(scenario, setup), log_in_memory)
    check_memory(footprint)
    return dataclasses.replace(setup, footprint=footprint)


def run(scenario: Scenario, log_path: Path | None = None, progress: Callable[[float], None] | None = None,
        setup: Setup | None = None, controller: Controller | None = None, effects: Sequence[Effect] = ()) -> RunLog:
    """Simulate ``scenario`` (built by :func:`build` unless ``setup`` is given) with ``controller`` (by default
    the one ``scenario.controller`` configures, on the controller's model of the robot) in the world of its
    disturbances and the caller's ``effects``; the log is streamed to ``log_path`` (HDF5) or kept in memory.
    Stops early, with a status other than ``ok``, as the module says."""
    setup = build(scenario) if setup is None else setup
    world = world_of(scenario, setup, effects)
    plant = MujocoPlant(setup.truth, timestep=1.0 / scenario.rates.physics_hz, integrator=scenario.integrator,
                        payload="payload" in world.plant_features, surfaces=scenario.surfaces)
    kind = scenario.controller.type if controller is None else "custom"
    if controller is None:
        controller = make_controller(scenario.controller, ControllerModel(setup.model), scenario.control_period)
    if scenario.contact is not None and not hasattr(controller, "engage"):
        raise InputError(f"contact: the controller {controller.name!r} has no contact mode (no engage method)")
    steps = StepLog(log_path, expected_steps=int(round(scenario.duration_s * scenario.rates.control_hz)) + 1)
    steps.attrs.update(config_yaml=scenario_yaml(scenario), seed=scenario.seed, controller=controller.name)
    if scenario.surfaces:
        steps.descriptions.update(CONTACT_COLUMNS)
    if scenario.contact is not None:
        steps.descriptions.update(PHASE_COLUMNS)
    steps.descriptions.update({**STEP_COLUMNS, **getattr(controller, "columns", {}), **world.described,
                               **(ESTIMATE_COLUMNS if scenario.sensing.enabled else {})})
    log = RunLog(steps, controller.name, kind)
    phases = contact_phases(scenario, setup)
    start = time.perf_counter()
    try:
        with np.errstate(all="ignore"), warnings_reported():  # a blow-up is detected and reported, not printed
            _simulate(scenario, setup, plant, controller, log, progress, world, phases)
    finally:
        log.wall_time_s = time.perf_counter() - start
        steps.attrs.update(status=log.status.value, cause=log.cause, **controller.attrs)
        if phases is not None:  # [[time (s), phase], ...] of every change of the contact plan's phase
            steps.attrs["contact_transitions"] = json.dumps([[round(t, 6), name] for t, name in phases.transitions])
        steps.close()
    return log


def world_of(scenario: Scenario, setup: Setup, effects: Sequence[Effect] = ()) -> World:
    """The run's world: the effects of the scenario's disturbance entries, then the caller's ``effects``."""
    return World.of(scenario.disturbances, setup.truth, scenario.seed, 1.0 / scenario.rates.physics_hz,
                    scenario.duration_s, float(setup.initial.position[2]), scenario.sensing, effects)


def _conditions(told: Told) -> Conditions:
    held = None if told.payload is None else Inertial(told.payload[0], told.payload[1], np.diag(told.payload[2]))
    return Conditions(told.efficiencies, held)


def _simulate(scenario: Scenario, setup: Setup, plant: MujocoPlant, controller: Controller, log: RunLog,
              progress: Callable[[float], None] | None, world: World, phases: ContactPhases | None) -> None:
    """The multi-rate loop; sets ``log.status`` and ``log.cause`` when it stops early."""
    # At rest means hovering before t = 0: the held command (and the rotor-lag state) balance the true gravity.
    truth = plant.reset(setup.initial, *setup.hover)
    if world.on_plant:
        world.act(plant)
    known = Told(np.ones(len(setup.truth.airframe.rotors))).key()  # what the controller knows: nominal at first
    cause = plant.instability()
    if cause is not None:
        log.status, log.cause = RunStatus.DIVERGED, f"t = 0.000 s: MuJoCo: {cause}"
        return
    sensing = (SensingLoop(scenario.sensing, scenario.seed, scenario.control_period, world)
               if scenario.sensing.enabled else None)
    feed_estimate = sensing is not None and scenario.sensing.controller_input == "estimate"
    monitor = TrackingMonitor(scenario.health)
    limits = LimitMonitor(setup.truth)
    control_every = scenario.ticks_per(scenario.rates.control_hz)
    imu_every = scenario.ticks_per(scenario.sensing.imu.rate_hz) if sensing is not None else 0
    wrist = ForceTorqueSensor(scenario.sensing.force_torque, rng(scenario.seed, "force_torque")) \
        if scenario.surfaces else None
    wrist_every = scenario.ticks_per(scenario.sensing.force_torque.rate_hz) if wrist is not None else 0
    n_ticks = int(round(scenario.duration_s * scenario.tick_hz))
    per_tick = scenario.physics_steps_per_tick
    reference = SampledReference(setup.reference, scenario.tick_hz, control_every, n_ticks // control_every)
    for k in range(n_ticks + 1):
        t = k / scenario.tick_hz
        if sensing is not None and k % imu_every == 0:
            sensing.imu_tick(plant, truth.robot, t)
        if wrist is not None and k % wrist_every == 0:
            wrist.measure(plant.tool_wrench())
        if k % control_every == 0:
            estimate = None
            if sensing is not None:
                sensing.encoder_tick(truth.robot.q)
                estimate = sensing.estimate()
                if not estimate.is_finite():
                    log.status, log.cause = RunStatus.DIVERGED, f"t = {t:.3f} s: non-finite state estimate"
                    return
            seen = estimate if feed_estimate else truth.robot
            if k == 0:
                controller.reset(seen)
            ref = reference.sample(k // control_every)
            if phases is not None:
                measured = 0.0 if wrist.reading is None else float(
                    phases.normal @ (truth.ee_rotation @ wrist.reading[:3]))
                contact, ref = phases.step(t, seen, truth.ee_position, measured, ref)
                controller.engage(contact)
                stuck = contact_stuck(phases, scenario, t)
                if stuck is not None:
                    log.status, log.cause = RunStatus.LOST, f"t = {t:.3f} s: {stuck}"
                    return
            tick = time.perf_counter()
            try:
                if world.effects:
                    told = world.told(t)
                    if told.key() != known:
                        known = told.key()
                        controller.inform(_conditions(told))
                command = controller.step(seen, ref)
            except SimulationError as exc:
                log.status, log.cause = RunStatus.FAILED, f"t = {t:.3f} s: {exc}"
                return
            log.control_step_us.append((time.perf_counter() - tick) * 1e6)
            row = step_columns(t, truth, ref, command)
            if scenario.surfaces:
                row["contact_wrench_tool"], row["contact_wrench_measured"] = plant.tool_wrench(), wrist.reading
            if phases is not None:
                row |= {"contact_phase": int(phases.phase), "contact_force_set": phases.set_force,
                        "contact_force_target": phases.target_force, "contact_force_measured": measured,
                        "contact_force_true": truth.ee_rotation @ row["contact_wrench_tool"][:3]}
                row["contact_force_true_normal"] = float(phases.normal @ row["contact_force_true"])
            if sensing is not None:
                row |= estimate_columns(estimate, sensing)
            if world.effects:
                row |= world.columns()
            log.steps.add(**row)
            if not math.isfinite(float(command.thrusts.sum() + command.joint_torques.sum())):
                log.status, log.cause = RunStatus.DIVERGED, f"t = {t:.3f} s: non-finite command"
                return
            limits.update(t, command.thrusts, command.joint_torques, truth.robot.q)
            lost = monitor.update(t, tracking_errors(truth, ref))
            if lost is not None:
                log.status, log.cause = RunStatus.LOST, f"t = {t:.3f} s: {lost}"
                return
        if k == n_ticks:
            lost = monitor.finish()
            if lost is not None:
                log.status, log.cause = RunStatus.LOST, f"t = {t:.3f} s: {lost}"
            elif limits.cause() is not None:
                log.status, log.cause = RunStatus.FAILED, limits.cause()
            return
        previous, truth = truth, plant.step(command.thrusts, command.joint_torques, per_tick,
                                            world.act if world.on_plant else None)
        cause = divergence(plant, previous, truth)
        if cause is not None:
            log.status, log.cause = RunStatus.DIVERGED, f"t = {truth.time:.3f} s: {cause}"
            return
        if plant.strike is not None:
            log.status, log.cause = RunStatus.FAILED, plant.strike
            return
        if progress is not None:
            progress(truth.time)


CONTACT_TILT_SHARE = 0.75
"""Pre-flight: the tilt a contact force needs may be at most this share of ``controller.max_tilt_rad``."""


def check_contact_force(scenario: Scenario, robot: RobotDescription) -> None:
    """Pre-flight: the plan's force f on its surface (normal n) needs the thrust T = m g e3 - f n; its tilt must stay
    within CONTACT_TILT_SHARE of the controller's largest and |T| within the rotors' total thrust less the hover
    margin. An :class:`InputError` naming ``contact.force`` otherwise."""
    plan = scenario.contact
    surface = scenario.surfaces[plan.surface]
    normal = np.array(surface.normal_towards(tuple(scenario.initial.base_position)))
    thrust = robot.weight * np.array([0.0, 0.0, 1.0]) - plan.force * normal
    tilt = math.atan2(math.hypot(thrust[0], thrust[1]), thrust[2])
    allowed = CONTACT_TILT_SHARE * scenario.controller.max_tilt_rad
    if not tilt <= allowed:
        raise InputError(f"contact.force: {plan.force} N on surfaces.{plan.surface} needs a tilt of "
                         f"{math.degrees(tilt):.1f} deg; at most {math.degrees(allowed):.1f} deg "
                         f"({CONTACT_TILT_SHARE:.0%} of controller.max_tilt_rad) leaves the base room to move")
    capacity = (1.0 - scenario.health.hover_margin) * robot.airframe.thrust_max * len(robot.airframe.rotors)
    if not float(np.linalg.norm(thrust)) <= capacity:
        raise InputError(f"contact.force: {plan.force} N on surfaces.{plan.surface} needs {np.linalg.norm(thrust):.1f} "
                         f"N of thrust; the rotors give {capacity:.1f} N within the hover margin")


def contact_phases(scenario: Scenario, setup: Setup) -> ContactPhases | None:
    """The phases of the scenario's contact plan, with the surface's normal and friction as the controller believes
    them (the scenario's pose; the plan's friction or the surface's); None without a plan."""
    plan = scenario.contact
    if plan is None:
        return None
    surface = scenario.surfaces[plan.surface]
    normal = np.array(surface.normal_towards(tuple(setup.initial.position)))
    gains = scenario.controller.contact
    return ContactPhases(plan, normal, surface.friction if plan.friction is None else plan.friction,
                         scenario.control_period, gains.kp_force, gains.ki_force)


def contact_stuck(phases: ContactPhases, scenario: Scenario, t: float) -> str | None:
    """Why the contact plan cannot go on at ``t`` [s] (an approach that touches nothing, a contact lost too long), or
    None."""
    plan = scenario.contact
    if phases.approaching_for(t) > plan.approach_timeout_s:
        return (f"contact: the approach of surfaces.{plan.surface} touched nothing within {plan.approach_timeout_s} s "
                f"(since t = {t - phases.approaching_for(t):.3f} s)")
    if phases.lost_for(t) > scenario.health.contact_lost_after_s:
        return (f"contact: lost for {scenario.health.contact_lost_after_s} s since t = {phases.lost_since:.3f} s "
                f"(measured normal force below {plan.lost_n} N)")
    return None


def tracking_errors(truth: PlantState, ref: TaskSample) -> tuple[float, float, float]:
    """|base position error| [m] (world), |end-effector error| [m] (base frame), |yaw error| [rad] (wrapped):
    the errors :class:`~aeroarm.sim.health.TrackingMonitor` watches, on the true state."""
    robot = truth.robot
    base, ee = ref.base_pos - robot.position, ref.ee_pos - truth.ee_position_base
    yaw_error = float(ref.yaw) - math.atan2(float(robot.rotation[1, 0]), float(robot.rotation[0, 0]))
    return (math.sqrt(base.dot(base)), math.sqrt(ee.dot(ee)),
            abs(math.remainder(yaw_error, 2.0 * math.pi)))
