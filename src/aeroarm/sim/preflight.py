"""Pre-flight: what can be known to fail is rejected before anything is simulated or written.

Feasibility (:func:`check_feasibility`, on what :class:`FeasibilityInputs` holds of a scenario and nothing else):

- Reach: every end-effector waypoint, and the whole quintic path between consecutive waypoints (sampled
  ``PATH_STEP_M`` apart along it), must be reachable by the true arm with its joints
  inside their limits less the controller's margin (bounded inverse kinematics, continued along the path).
- Start: the initial base position, end effector and yaw within the ``health`` lost thresholds of the reference
  at t = 0 (a run must not start lost).
- Hover: at the start posture and at the posture found for every waypoint and path sample, the true robot's
  static-hover rotor thrusts must lie inside the thrust range shrunk by ``health.hover_margin`` of its width at
  each end, and the static joint torques inside (1 - hover_margin) of their limits.
- Base reference: the thrust it needs has a direction, tilts less than 80 deg and fits the rotors' range
  (sampled ``SEGMENT_SAMPLES`` times per segment: the cost does not grow with ``duration_s``).

Resources (:class:`Footprint`): the memory a run needs (:func:`check_memory`, against MemAvailable) and the disk
its files need (:func:`check_disk`, against the free space of the output folder's filesystem), from its number
of steps and the bytes a logged step takes.

Each failure is an :class:`~aeroarm.errors.InputError` naming the field.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aeroarm.conventions import E3, GRAVITY, wrap_angle
from aeroarm.errors import InputError
from aeroarm.io.log import log_file_bytes
from aeroarm.model.hover import static_hover_command
from aeroarm.model.dynamics import ControllerModel
from aeroarm.model.inverse_kinematics import closest_configuration, continue_configuration
from aeroarm.reference.quintic import QuinticTrajectory, minimum_jerk
from aeroarm.reference.tasks import TaskReference
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.health import TRACKED, HealthConfig
from aeroarm.sim.scenario import InitialState, ReferenceSpec, Scenario
from aeroarm.state import RobotState
from aeroarm.world.wind import Wind

MAX_TILT_DEG = 80.0
"""The tilt beyond which a run counts as diverged (the runner's limit)."""
REACH_TOLERANCE_M = 1e-4
PATH_STEP_M = 5e-3
PATH_BLOCK = 1024
"""Path samples evaluated at a time (a path is followed until it leaves the reach, however long it is)."""
OUT_OF_REACH_SAMPLES = 12
SEGMENT_SAMPLES = 1024
"""Uniform samples of the normalised time of each base-reference segment. Along a segment the acceleration is
one shape, 60 tau (1 - tau)(1 - 2 tau), times the move over its duration squared, whatever the duration: the
specific force runs along a line, its largest norm and tilt are at the shape's extremes (sampled exactly), and
between samples the acceleration changes by at most 60/1024 of the move over the duration squared (1 % of its
peak), which bounds how far the smallest norm can be missed."""
QUINTIC_ACCELERATION_EXTREMES = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)
"""Normalised times of the extremes of a quintic's acceleration."""

FIXED_MEMORY_BYTES = 128 * 2**20
"""What a run still allocates whatever its length, once built: imports to come (matplotlib, scipy.signal), the
log's buffers of CHUNK_STEPS rows, the figures (measured: 30 to 60 MB)."""
COLUMN_READ_SHARE = 0.6
"""Memory per control step of the metrics and the figures, as a share of a logged row: they read whole columns
(measured: 0.37 to 0.46 on s1, s3, s5 and s9)."""
TIMING_BYTES = 8
"""Per control step: the controller's timing [µs]."""
WIND_SAMPLE_BYTES = 224
"""Per physics step and wind entry: the wind series and, with turbulence, its filter states while it is drawn
(measured: 192 bytes)."""
RUN_FILES_BYTES = 16 * 2**20
"""A run folder beside its log: figures, metrics, configuration, report (measured: under 2 MB)."""


@dataclass(frozen=True)
class FeasibilityInputs:
    """What the feasibility checks read of a scenario (beside its true robot), and nothing else: scenarios with the
    same inputs on the same robot get the same verdict (a campaign checks each distinct one once)."""

    reference: ReferenceSpec
    initial: InitialState
    health: HealthConfig
    duration_s: float
    joint_margin_rad: float
    joint_margin_field: str
    """Where the controller's joint margin is set (named in errors)."""
    thrust_direction_min_norm: float
    thrust_range_given: bool
    """Whether ``actuators.thrust_range`` sets the rotors' range (named in errors), or the robot does."""

    @classmethod
    def of(cls, scenario: Scenario) -> FeasibilityInputs:
        controller = scenario.controller
        return cls(scenario.reference, scenario.initial, scenario.health, scenario.duration_s,
                   controller.joint_margin_rad, controller.joint_margin_field, controller.thrust_direction_min_norm,
                   scenario.actuators.thrust_range is not None)

    def key(self) -> str:
        """The inputs as text: equal keys, equal inputs."""
        return json.dumps([self.reference.model_dump(mode="json"), self.initial.model_dump(mode="json"),
                           self.health.model_dump(mode="json"), self.duration_s, self.joint_margin_rad,
                           self.joint_margin_field, self.thrust_direction_min_norm, self.thrust_range_given])


@dataclass(frozen=True)
class Posture:
    """A joint configuration [rad] the reference asks for, and where it comes from (a field, a time)."""

    where: str
    q: np.ndarray


def check_feasibility(inputs: FeasibilityInputs, robot: RobotDescription, arm: ControllerModel, ee_home: np.ndarray,
                      reference: TaskReference, q0: np.ndarray) -> None:
    """Every feasibility check of the true ``robot`` (``arm`` its model) in turn: reach, start, hover, base
    reference. ``reference`` is ``inputs.reference`` built with the end effector's home ``ee_home`` [m, base
    frame]; ``q0`` [rad] the initial joints of ``inputs.initial`` on this robot."""
    postures = reachable_postures(inputs, robot, arm, ee_home, reference)
    check_start(inputs, arm, q0, reference)
    check_hover(inputs, robot, arm, [Posture("the start posture (initial.joints)", q0), *postures])
    check_base_reference(inputs, robot, reference)


def joint_bounds(inputs: FeasibilityInputs, robot: RobotDescription) -> tuple[np.ndarray, np.ndarray]:
    """The joint range [rad] the controller keeps to: the limits less its margin (``joint_margin_rad``)."""
    margin = inputs.joint_margin_rad
    q_min, q_max = robot.q_min + margin, robot.q_max - margin
    if np.any(q_min >= q_max):
        joint = robot.joint_names[int(np.argmax(q_min >= q_max))]
        raise InputError(f"{inputs.joint_margin_field} = {margin} rad leaves no range for joint '{joint}'")
    return q_min, q_max


def _out_of_reach(what: str, point: np.ndarray, margin: float, distance_m: float) -> InputError:
    return InputError(f"{what} = {np.round(point, 4).tolist()} m (base frame) is not reachable inside the joint "
                      f"limits less {margin:.4f} rad (closest {1e3 * distance_m:.1f} mm away)")


def reachable_postures(inputs: FeasibilityInputs, robot: RobotDescription, arm: ControllerModel, ee_home: np.ndarray,
                       reference: TaskReference) -> list[Posture]:
    """Joint configurations reaching every end-effector waypoint and every sample of the paths between them, up
    to the end of the run (``duration_s``: later waypoints are never asked for)."""
    q_min, q_max = joint_bounds(inputs, robot)
    margin = inputs.joint_margin_rad
    (start_name, start), *targets = inputs.reference.end_effector.waypoints(ee_home)
    starts = [robot.airframe.home_posture]
    postures = [_waypoint_posture(arm, start_name, start, q_min, q_max, margin, starts)]
    for k, ((name, point), segment) in enumerate(zip(targets, inputs.reference.end_effector.segments)):
        if segment.t_start >= inputs.duration_s:
            break
        reached = segment.t_end <= inputs.duration_s
        target = _waypoint_posture(arm, name, point, q_min, q_max, margin, [postures[-1].q, *starts]) if reached \
            else None
        postures += _path_postures(f"reference.end_effector.segments.{k}", segment.t_start, segment.t_end,
                                   inputs.duration_s, reference, arm, q_min, q_max, margin, postures[-1].q)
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
    """IK continued along one segment's path up to ``t_stop`` [s]: interior samples PATH_STEP_M apart along the
    straight line the quintic follows, PATH_BLOCK at a time (a path leaves the reach within a few hundred samples,
    however far its target or long its segment)."""
    start, end = reference.ee.evaluate(np.array([t_start, t_end]))[0]
    samples = max(2, int(np.ceil(np.linalg.norm(end - start) / PATH_STEP_M)))  # sample i at s = i / samples
    last = min(samples - 1, int(np.floor(minimum_jerk(min((t_stop - t_start) / (t_end - t_start), 1.0))[0] * samples)))

    def times(indices: np.ndarray) -> np.ndarray:
        return t_start + (t_end - t_start) * _normalised_time(indices / samples)

    postures, q = [], q_start
    for first in range(1, last + 1, PATH_BLOCK):
        indices = np.arange(first, min(first + PATH_BLOCK, last + 1))
        block = times(indices)
        for i, t, point in zip(indices, block, reference.ee.evaluate(block)[0]):
            solution = continue_configuration(arm, point, q, q_min, q_max)
            if solution.distance_m > REACH_TOLERANCE_M:  # the continued branch lost it: search afresh
                solution = closest_configuration(arm, point, q_min, q_max, [q, q_start])
            if solution.distance_m > REACH_TOLERANCE_M:
                rest = times(np.unique(np.linspace(i, last, OUT_OF_REACH_SAMPLES).round()))
                raise _path_out_of_reach(field, arm, rest, reference.ee.evaluate(rest)[0], q_min, q_max, margin,
                                         solution.q)
            postures.append(Posture(f"{field} at t = {t:.2f} s", solution.q))
            q = solution.q
    return postures


def _normalised_time(progress: np.ndarray) -> np.ndarray:
    """The normalised times tau in [0, 1] at which a minimum-jerk move has covered ``progress`` of its way (the
    profile is increasing: bisection to double precision)."""
    low, high = np.zeros_like(progress), np.ones_like(progress)
    for _ in range(53):
        middle = 0.5 * (low + high)
        below = minimum_jerk(middle)[0] < progress
        low, high = np.where(below, middle, low), np.where(below, high, middle)
    return 0.5 * (low + high)


def _path_out_of_reach(field: str, arm: ControllerModel, times: np.ndarray, points: np.ndarray, q_min: np.ndarray,
                       q_max: np.ndarray, margin: float, q: np.ndarray) -> InputError:
    """The error for a path that leaves the reach at ``times[0]``: where, and how far out it gets (the farthest
    of ``points``, samples of the rest of the path at ``times``, each searched afresh)."""
    distances = [closest_configuration(arm, point, q_min, q_max, [q]).distance_m for point in points]
    worst = int(np.argmax(distances))
    return InputError(f"{field}: the end-effector path leaves the arm's reach inside the joint limits less "
                      f"{margin:.4f} rad at t = {times[0]:.2f} s ({np.round(points[0], 4).tolist()} m, base frame) and "
                      f"is {1e3 * distances[worst]:.1f} mm out of reach at t = {times[worst]:.2f} s")


def check_hover(inputs: FeasibilityInputs, robot: RobotDescription, model: ControllerModel,
                postures: list[Posture]) -> None:
    """Static hover of the true robot within the actuator limits less ``health.hover_margin`` at each posture."""
    airframe = robot.airframe
    margin = inputs.health.hover_margin
    width = airframe.thrust_max - airframe.thrust_min
    low, high = airframe.thrust_min + margin * width, airframe.thrust_max - margin * width
    torque_limit = (1.0 - margin) * robot.torque_max
    source = "actuators.thrust_range" if inputs.thrust_range_given else f"{robot.source}: thrust_range"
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


def check_start(inputs: FeasibilityInputs, arm: ControllerModel, q0: np.ndarray, reference: TaskReference) -> None:
    """The run must not start lost: the initial base position, end effector (at ``q0``) and yaw within the
    ``health`` lost thresholds of the reference at t = 0."""
    health = inputs.health
    sample = reference.at(0.0)
    offsets = (np.linalg.norm(np.asarray(inputs.initial.base_position) - sample.base_pos),
               np.linalg.norm(arm.arm_kinematics(q0, np.zeros_like(q0))[0] - sample.ee_pos),
               abs(float(wrap_angle(sample.yaw - inputs.initial.yaw))))
    fields = ("initial.base_position", "initial.joints", "initial.yaw")
    for (_, key, unit), field, offset, threshold in zip(TRACKED, fields, offsets, health.lost_thresholds()):
        if offset > threshold:
            raise InputError(f"{field}: the run starts {offset:.3f} {unit} from its reference, more than "
                             f"health.lost_{key} = {threshold} {unit}, so it would count as lost from the start; "
                             f"start closer or raise health.lost_{key}")


def base_reference_times(base: QuinticTrajectory, t_stop: float) -> np.ndarray:
    """Where the base-reference check samples [s], in order: t = 0 (the holds before, between and after the
    segments have no acceleration: one sample stands for them all) and, on every segment that starts before
    ``t_stop``, SEGMENT_SAMPLES + 1 uniform normalised times and the extremes of its acceleration, up to
    ``t_stop``. A bounded number per segment, whatever the durations."""
    tau = np.union1d(np.linspace(0.0, 1.0, SEGMENT_SAMPLES + 1), QUINTIC_ACCELERATION_EXTREMES)
    times = np.concatenate([np.zeros(1), *(segment.t_start + tau * (segment.t_end - segment.t_start)
                                            for segment in base.segments if segment.t_start < t_stop)])
    return times[times <= t_stop]


def check_base_reference(inputs: FeasibilityInputs, robot: RobotDescription, reference: TaskReference) -> None:
    """The base reference must be flyable: along it (at :func:`base_reference_times`) the thrust it needs,
    m (pddot_d + g e3), must have a defined direction (norm above ``controller.thrust_direction_min_norm``
    per unit mass), tilt less than 80 degrees from vertical, and a magnitude the rotors can give inside their
    range less ``health.hover_margin``."""
    times = base_reference_times(reference.base, inputs.duration_s)
    specific = reference.base.evaluate(times)[2] + GRAVITY * E3
    norm = np.linalg.norm(specific, axis=1)
    airframe = robot.airframe
    n, width, margin = len(airframe.rotors), airframe.thrust_max - airframe.thrust_min, inputs.health.hover_margin
    total = robot.total_mass * norm
    low, high = n * (airframe.thrust_min + margin * width), n * (airframe.thrust_max - margin * width)
    tilt = np.degrees(np.arccos(np.clip(specific[:, 2] / np.maximum(norm, 1e-12), -1.0, 1.0)))
    min_norm = inputs.thrust_direction_min_norm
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


@dataclass(frozen=True)
class Footprint:
    """What a run needs that grows with its length, from its inputs: control steps at ``control_hz`` and physics
    steps at ``physics_hz`` over ``duration_s``, the bytes a logged control step takes (``row_bytes``, from the
    columns this scenario's run records), its wind series (one sample per physics step each) and whether its log
    is kept in memory (a campaign run) or streamed to a file."""

    duration_s: float
    control_hz: float
    physics_hz: float
    row_bytes: int
    wind_series: int
    log_in_memory: bool

    @classmethod
    def of(cls, scenario: Scenario, row_bytes: int, log_in_memory: bool) -> Footprint:
        winds = sum(isinstance(entry, Wind) for entry in scenario.disturbances)
        return cls(scenario.duration_s, scenario.rates.control_hz, scenario.rates.physics_hz, row_bytes, winds,
                   log_in_memory)

    @property
    def control_steps(self) -> int:
        return int(round(self.duration_s * self.control_hz)) + 1

    @property
    def physics_steps(self) -> int:
        return int(round(self.duration_s * self.physics_hz)) + 1

    @property
    def memory_bytes(self) -> int:
        """Memory [bytes] the run allocates once built: per control step its timing, the whole columns the metrics
        and figures read and, in memory, its log; per physics step its wind series; FIXED_MEMORY_BYTES."""
        per_step = TIMING_BYTES + COLUMN_READ_SHARE * self.row_bytes + (self.row_bytes if self.log_in_memory else 0)
        return int(FIXED_MEMORY_BYTES + self.control_steps * per_step
                   + self.physics_steps * self.wind_series * WIND_SAMPLE_BYTES)

    @property
    def disk_bytes(self) -> int:
        """Disk [bytes] its run folder takes: the log file (none in memory) and the rest (RUN_FILES_BYTES)."""
        return RUN_FILES_BYTES + (0 if self.log_in_memory else log_file_bytes(self.row_bytes, self.control_steps))

    def steps(self) -> str:
        """Its length in words, for errors: the fields that make it."""
        winds = (f", {self.physics_steps:,} physics steps of {self.wind_series} wind series at rates.physics_hz = "
                 f"{self.physics_hz:g} Hz" if self.wind_series else "")
        return (f"duration_s = {self.duration_s:g} s ({self.control_steps:,} control steps at rates.control_hz = "
                f"{self.control_hz:g} Hz{winds})")


def _size(n_bytes: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.1f} {unit}"
    return f"{n_bytes / 1e3:.1f} kB"


def memory_available() -> int | None:
    """MemAvailable [bytes] of /proc/meminfo (what can be allocated without swapping); None where there is none."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_memory(footprint: Footprint, available: int | None = None) -> None:
    """An InputError naming ``duration_s`` when the run needs more memory than ``available`` [bytes] (by default
    :func:`memory_available`; not checked where that is unknown)."""
    available = memory_available() if available is None else available
    needed = footprint.memory_bytes
    if available is not None and needed > available:
        what = "its log is kept in memory and its metrics read it" if footprint.log_in_memory else \
            "its metrics and figures read whole log columns"
        raise InputError(f"{footprint.steps()}: the run needs about {_size(needed)} of memory ({what}), "
                         f"{_size(available)} is available (MemAvailable); shorten the run or lower the rate")


def check_disk(footprints: Sequence[Footprint], folder: Path, free: int | None = None) -> None:
    """An InputError naming ``duration_s`` when the runs' folders (logs, figures) written into ``folder`` need more
    than ``free`` [bytes] (by default the free space of its filesystem: of its closest existing folder)."""
    if free is None:
        existing = Path(folder).absolute()
        while not existing.exists():
            existing = existing.parent
        free = shutil.disk_usage(existing).free
    needed = sum(footprint.disk_bytes for footprint in footprints)
    if needed > free:
        longest = max(footprints, key=lambda footprint: footprint.disk_bytes)
        runs = f"the logs and figures of {len(footprints)} runs need" if len(footprints) > 1 else \
            f"the run's log ({longest.row_bytes} bytes a control step) and figures need"
        raise InputError(f"{longest.steps()}: {runs} about {_size(needed)} of disk in {folder}, {_size(free)} is "
                         "free there; shorten the run or free space")
