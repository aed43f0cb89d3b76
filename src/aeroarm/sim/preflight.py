"""Pre-flight feasibility: what can be known to fail is rejected before anything is simulated or written.

- Reach: every end-effector waypoint, and the whole quintic path between consecutive waypoints (sampled so that
  consecutive samples are at most ``PATH_STEP_M`` apart), must be reachable by the true arm with its joints
  inside their limits less the controller's margin (bounded inverse kinematics, continued along the path).
- Base reference: the thrust it needs has a direction, tilts less than 80 deg and fits the rotors' range.
- Start: the initial base position, end effector and yaw within the ``health`` lost thresholds of the reference
  at t = 0 (a run must not start lost).
- Hover: at the start posture and at the posture found for every waypoint and path sample, the true robot's
  static-hover rotor thrusts must lie inside the thrust range shrunk by ``health.hover_margin`` of its width at
  each end, and the static joint torques inside (1 - hover_margin) of their limits.

Each failure is an :class:`~aeroarm.errors.InputError` naming the field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.conventions import E3, GRAVITY, wrap_angle
from aeroarm.errors import InputError
from aeroarm.model.hover import static_hover_command
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.inverse_kinematics import closest_configuration, continue_configuration
from aeroarm.reference.tasks import TaskReference
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.health import TRACKED
from aeroarm.sim.scenario import Scenario
from aeroarm.state import RobotState

MAX_TILT_DEG = 80.0
"""The tilt beyond which a run counts as diverged (the runner's limit)."""
REACH_TOLERANCE_M = 1e-4
PATH_STEP_M = 5e-3
OUT_OF_REACH_SAMPLES = 12
QUINTIC_PEAK_SPEED = 1.875
"""Peak speed of a rest-to-rest quintic, in units of distance over duration."""


@dataclass(frozen=True)
class Posture:
    """A joint configuration [rad] the reference asks for, and where it comes from (a field, a time)."""

    where: str
    q: np.ndarray


def joint_bounds(scenario: Scenario, robot: RobotDescription) -> tuple[np.ndarray, np.ndarray]:
    """The joint range [rad] the controller keeps to: the limits less its margin (``joint_margin_rad``)."""
    margin = scenario.controller.joint_margin_rad
    q_min, q_max = robot.q_min + margin, robot.q_max - margin
    if np.any(q_min >= q_max):
        joint = robot.joint_names[int(np.argmax(q_min >= q_max))]
        raise InputError(f"{scenario.controller.joint_margin_field} = {margin} rad leaves no range for joint '{joint}'")
    return q_min, q_max


def _out_of_reach(what: str, point: np.ndarray, margin: float, distance_m: float) -> InputError:
    return InputError(f"{what} = {np.round(point, 4).tolist()} m (base frame) is not reachable inside the joint "
                      f"limits less {margin:.4f} rad (closest {1e3 * distance_m:.1f} mm away)")


def reachable_postures(scenario: Scenario, robot: RobotDescription, arm: ControllerModel, ee_home: np.ndarray,
                       reference: TaskReference) -> list[Posture]:
    """Joint configurations reaching every end-effector waypoint and every sample of the paths between them, up
    to the end of the run (``duration_s``: later waypoints are never asked for)."""
    q_min, q_max = joint_bounds(scenario, robot)
    margin = scenario.controller.joint_margin_rad
    (start_name, start), *targets = scenario.reference.end_effector.waypoints(ee_home)
    starts = [robot.airframe.home_posture]
    postures = [_waypoint_posture(arm, start_name, start, q_min, q_max, margin, starts)]
    for k, ((name, point), segment) in enumerate(zip(targets, scenario.reference.end_effector.segments)):
        if segment.t_start >= scenario.duration_s:
            break
        reached = segment.t_end <= scenario.duration_s
        target = _waypoint_posture(arm, name, point, q_min, q_max, margin, [postures[-1].q, *starts]) if reached \
            else None
        postures += _path_postures(f"reference.end_effector.segments.{k}", segment.t_start, segment.t_end,
                                   scenario.duration_s, reference, arm, q_min, q_max, margin, postures[-1].q)
        if target is not None:
            postures.append(target)
            starts.append(target.q)
    return postures


def _waypoint_posture(arm: ControllerModel, name: str, point: np.ndarray, q_min: np.ndarray, q_max: np.ndarray,
                      margin: float, starts: list[np.ndarray]) -> Posture:
    """The closest configuration to a waypoint (a global search from ``starts``), or an error naming it."""
    solution = closest_configuration(arm, point, q_min, q_max, starts)
    if solution.distance_m > REACH_TOLERANCE_M:
        raise _out_of_reach(name, point, margin, solution.distance_m)
    return Posture(name, solution.q)


def _path_postures(field: str, t_start: float, t_end: float, t_stop: float, reference: TaskReference,
                   arm: ControllerModel, q_min: np.ndarray, q_max: np.ndarray, margin: float,
                   q_start: np.ndarray) -> list[Posture]:
    """IK continued along one segment's path: interior samples before ``t_stop`` [s], uniform in time, at most
    PATH_STEP_M apart."""
    start, end = reference.ee.evaluate(np.array([t_start, t_end]))[0]
    n = max(2, int(np.ceil(QUINTIC_PEAK_SPEED * np.linalg.norm(end - start) / PATH_STEP_M)))
    times = np.linspace(t_start, t_end, n + 1)[1:-1]
    times = times[times <= t_stop]
    points = reference.ee.evaluate(times)[0]
    postures, q = [], q_start
    for k, (t, point) in enumerate(zip(times, points)):
        solution = continue_configuration(arm, point, q, q_min, q_max)
        if solution.distance_m > REACH_TOLERANCE_M:  # the continued branch lost it: search afresh
            solution = closest_configuration(arm, point, q_min, q_max, [q, q_start])
        if solution.distance_m > REACH_TOLERANCE_M:
            raise _path_out_of_reach(field, arm, times[k:], points[k:], q_min, q_max, margin, solution.q)
        postures.append(Posture(f"{field} at t = {t:.2f} s", solution.q))
        q = solution.q
    return postures


def _path_out_of_reach(field: str, arm: ControllerModel, times: np.ndarray, points: np.ndarray, q_min: np.ndarray,
                       q_max: np.ndarray, margin: float, q: np.ndarray) -> InputError:
    """The error for a path that leaves the reach at ``times[0]``: where, and how far out it gets (the farthest
    of up to ``OUT_OF_REACH_SAMPLES`` samples of the rest of the path, each searched afresh)."""
    picks = np.unique(np.linspace(0, len(points) - 1, OUT_OF_REACH_SAMPLES).round().astype(int))
    distances = [closest_configuration(arm, points[i], q_min, q_max, [q]).distance_m for i in picks]
    worst = int(np.argmax(distances))
    return InputError(f"{field}: the end-effector path leaves the arm's reach inside the joint limits less "
                      f"{margin:.4f} rad at t = {times[0]:.2f} s ({np.round(points[0], 4).tolist()} m, base frame) and "
                      f"is {1e3 * distances[worst]:.1f} mm out of reach at t = {times[picks[worst]]:.2f} s")


def check_hover(scenario: Scenario, robot: RobotDescription, model: ControllerModel, postures: list[Posture]) -> None:
    """Static hover of the true robot within the actuator limits less ``health.hover_margin`` at each posture."""
    airframe = robot.airframe
    margin = scenario.health.hover_margin
    width = airframe.thrust_max - airframe.thrust_min
    low, high = airframe.thrust_min + margin * width, airframe.thrust_max - margin * width
    torque_limit = (1.0 - margin) * robot.torque_max
    source = "actuators.thrust_range" if scenario.actuators.thrust_range is not None else f"{robot.source}: thrust_range"
    for posture in postures:
        state = RobotState(np.zeros(3), np.eye(3), np.zeros(6 + robot.n_joints), posture.q)
        thrusts, torques = static_hover_command(model, state)
        if np.any(thrusts > high) or np.any(thrusts < low):
            raise InputError(
                f"{source} = [{airframe.thrust_min:g}, {airframe.thrust_max:g}] N cannot hover at {posture.where}: "
                f"the rotors need {np.round(thrusts, 3).tolist()} N, outside [{low:.3f}, {high:.3f}] N (the range "
                f"less health.hover_margin = {margin:g} of it at each end)")
        over = np.abs(torques) > torque_limit
        if np.any(over):
            joint = robot.joint_names[int(np.argmax(over))]
            raise InputError(
                f"joint '{joint}' cannot hold the arm at {posture.where}: it needs {abs(torques[over][0]):.3f} N m, "
                f"above {torque_limit[over][0]:.3f} N m (its effort limit less health.hover_margin = {margin:g})")


def check_start(scenario: Scenario, arm: ControllerModel, q0: np.ndarray, reference: TaskReference) -> None:
    """The run must not start lost: the initial base position, end effector (at ``q0``) and yaw within the
    ``health`` lost thresholds of the reference at t = 0."""
    health = scenario.health
    sample = reference.at(0.0)
    offsets = (np.linalg.norm(np.asarray(scenario.initial.base_position) - sample.base_pos),
               np.linalg.norm(arm.arm_kinematics(q0, np.zeros_like(q0))[0] - sample.ee_pos),
               abs(float(wrap_angle(sample.yaw - scenario.initial.yaw))))
    fields = ("initial.base_position", "initial.joints", "initial.yaw")
    for (_, key, unit), field, offset, threshold in zip(TRACKED, fields, offsets, health.lost_thresholds()):
        if offset > threshold:
            raise InputError(f"{field}: the run starts {offset:.3f} {unit} from its reference, more than "
                             f"health.lost_{key} = {threshold} {unit}, so it would count as lost from the start; "
                             f"start closer or raise health.lost_{key}")


def check_base_reference(scenario: Scenario, robot: RobotDescription, reference: TaskReference) -> None:
    """The base reference must be flyable: along it (sampled at the control rate) the thrust it needs,
    m (pddot_d + g e3), must have a defined direction (norm above ``controller.thrust_direction_min_norm``
    per unit mass), tilt less than 80 degrees from vertical, and a magnitude the rotors can give inside their
    range less ``health.hover_margin``."""
    times = np.arange(0.0, scenario.duration_s + 0.5 / scenario.rates.control_hz, 1.0 / scenario.rates.control_hz)
    specific = reference.base.evaluate(times)[2] + GRAVITY * E3
    norm = np.linalg.norm(specific, axis=1)
    airframe = robot.airframe
    n, width, margin = len(airframe.rotors), airframe.thrust_max - airframe.thrust_min, scenario.health.hover_margin
    total = robot.total_mass * norm
    low, high = n * (airframe.thrust_min + margin * width), n * (airframe.thrust_max - margin * width)
    tilt = np.degrees(np.arccos(np.clip(specific[:, 2] / np.maximum(norm, 1e-12), -1.0, 1.0)))
    min_norm = scenario.controller.thrust_direction_min_norm
    for bad, why in ((norm <= min_norm, lambda k: f"needs |pddot_d + g e3| = {norm[k]:.3f} m/s^2, not above "
                                                  f"controller.thrust_direction_min_norm = {min_norm} m/s^2 (the "
                                                  "thrust direction is undefined)"),
                     (tilt >= MAX_TILT_DEG, lambda k: f"needs the thrust tilted {tilt[k]:.1f} deg from vertical "
                                                      f"(a multirotor flips beyond {MAX_TILT_DEG:g} deg)"),
                     ((total > high) | (total < low), lambda k: f"needs a total thrust of {total[k]:.2f} N, outside "
                                                               f"[{low:.2f}, {high:.2f}] N (the rotors' range less "
                                                               f"health.hover_margin = {margin:g})")):
        if bad.any():
            k = int(np.argmax(bad))
            raise InputError(f"reference.base: at t = {times[k]:.2f} s the base reference {why(k)}")
