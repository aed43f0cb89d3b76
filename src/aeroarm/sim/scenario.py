"""Scenario files: YAML validated by pydantic (unknown keys rejected), with ``--set a.b=c`` overrides."""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from aeroarm.control.config import ContactControl, ControllerConfig
from aeroarm.control.spec import ControllerSpec
from aeroarm.errors import InputError, validation_field, validation_message
from aeroarm.estimation import check_gain_stability
from aeroarm.reference.contact_plan import ContactPlan
from aeroarm.reference.quintic import QuinticTrajectory
from aeroarm.reference.tasks import TaskReference, YawTrajectory
from aeroarm.robot.loader import BUNDLED_ROBOTS
from aeroarm.schema import Count, Flag, PlainName, Real, Vec3
from aeroarm.sensors.config import check_rates, is_integer_ratio
from aeroarm.sim.health import HealthConfig
from aeroarm.sim.sensing import SensingConfig
from aeroarm.tree import deep_merge, parse_yaml, set_dotted
from aeroarm.world.disturbances import Disturbance
from aeroarm.world.surfaces import Surface

BUNDLED = ("s1-setpoint", "s2-tracking", "s3-sensing", "s4-limits", "s5-wind", "s6-rotor-fault", "s7-payload",
           "s8-gnss-outage", "s9-hex-rotor-loss", "s10-saturation", "s11-wall-push")



class _Move(BaseModel):
    """One quintic move to ``target`` over [t_start, t_end] s (zero velocity and acceleration at both ends)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    t_start: Real = Field(ge=0.0)
    t_end: Real = Field(gt=0.0)

    @model_validator(mode="after")
    def _ordered(self):
        if not self.t_end > self.t_start:
            raise ValueError(f"t_end ({self.t_end} s) must be after t_start ({self.t_start} s)")
        return self


class BaseMove(_Move):
    target: Vec3


class YawMove(_Move):
    target: Real


class EndEffectorMove(_Move):
    target: Vec3 | Literal["home"]


class _Track(BaseModel):
    """A start value, then time-ordered, non-overlapping quintic moves (``segments``)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    @model_validator(mode="after")
    def _sequence(self):
        moves = self.segments
        for k in range(1, len(moves)):
            if moves[k].t_start < moves[k - 1].t_end:
                raise ValueError(f"segment {k} starts at {moves[k].t_start} s, before segment {k - 1} ends")
        return self


class BaseTrack(_Track):
    """Desired base position p_B,d, world frame [m]."""

    start: Vec3 = (0.0, 0.0, 1.0)
    segments: list[BaseMove] = []


class YawTrack(_Track):
    """Desired yaw psi_d [rad] about world z (continuous, not wrapped)."""

    start: Real = 0.0
    segments: list[YawMove] = []


class EndEffectorTrack(_Track):
    """Desired end-effector position p_E,d^B, base frame [m]; ``home`` is its position at q_home."""

    start: Vec3 | Literal["home"] = "home"
    segments: list[EndEffectorMove] = []

    def waypoints(self, ee_home: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """(field name, point [m]) of the start and of every target, ``home`` resolved."""
        points = [("reference.end_effector.start", self.start)]
        points += [(f"reference.end_effector.segments.{k}.target", m.target) for k, m in enumerate(self.segments)]
        return [(name, ee_home.copy() if p == "home" else np.array(p, dtype=float)) for name, p in points]


class ReferenceSpec(BaseModel):
    """The outer loop's task references (paper Section 4): base position, yaw, end effector."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    base: BaseTrack = BaseTrack()
    yaw: YawTrack = YawTrack()
    end_effector: EndEffectorTrack = EndEffectorTrack()

    def build(self, ee_home: np.ndarray) -> TaskReference:
        """The quintic references; ``ee_home`` [m, base frame] resolves ``home``."""
        ee_start, *ee_targets = (p for _, p in self.end_effector.waypoints(ee_home))
        ee_moves = [(p, m.t_start, m.t_end) for p, m in zip(ee_targets, self.end_effector.segments)]
        return TaskReference(
            base=QuinticTrajectory(self.base.start, [(m.target, m.t_start, m.t_end) for m in self.base.segments]),
            yaw=YawTrajectory(self.yaw.start, [(m.target, m.t_start, m.t_end) for m in self.yaw.segments]),
            ee=QuinticTrajectory(ee_start, ee_moves),
        )


class Uncertainty(BaseModel):
    """The controller model's mismatch (the plant is the true description). Default: the paper's."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    enabled: Flag = True
    links: list[str] | None = None
    mass_scale: Real = Field(0.9, gt=0.0)
    inertia_scale: Real = Field(0.9, gt=0.0)
    drop_products_of_inertia: Flag = True
    com_offsets: dict[str, Vec3] = {}
    """Link name -> offset [m, link frame] of the model's centre of mass from the true one (the base link too)."""


class ActuatorOverrides(BaseModel):
    """Changes to the robot's airframe for this scenario (plant and model alike); null keeps the robot's."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    thrust_range: tuple[Real, Real] | None = None
    motor_time_constant: Real | None = Field(None, gt=0.0)


MAX_PHYSICS_STEPS_PER_TICK = 100
"""Physics steps per loop tick are bounded: beyond this a step is far below anything the plant resolves."""
BARRIER_GAIN_TIMES_PERIOD = 0.1
"""The exponential joint-limit barrier holds its limits for gain * control period up to this."""
OBSERVER_GAIN_TIMES_PERIOD = 0.5
"""The joint-torque observer's discrete loop is stable for gain * control period < 1; half of it keeps it well damped
(measured on the bumps campaign: 0.5 best, 1.0 unstable)."""


class Rates(BaseModel):
    """Physics step rate and control rate [Hz]."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    physics_hz: Real = Field(1000.0, ge=1.0, le=1e6)
    control_hz: Real = Field(200.0, ge=1.0, le=1e4)


class InitialState(BaseModel):
    """At rest; base position [m] (world), yaw [rad]; joints at the robot's home posture unless given."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    base_position: tuple[Real, Real, Real] = (0.0, 0.0, 1.0)
    yaw: Real = 0.0
    joints: list[Real] | None = None


class Scenario(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    name: PlainName = Field(max_length=100)
    """A plain name (letters, digits, '.', '_', '-'): the default output folder is runs/NAME."""
    robot: str = "default"
    reference: ReferenceSpec = ReferenceSpec()
    duration_s: Real = Field(gt=0.0)
    seed: Count = Field(0, ge=0, lt=2**63)
    integrator: Literal["rk4", "euler", "implicitfast"] = "rk4"
    initial: InitialState = InitialState()
    uncertainty: Uncertainty = Uncertainty()
    actuators: ActuatorOverrides = ActuatorOverrides()
    rates: Rates = Rates()
    controller: ControllerSpec = ControllerConfig()
    """The controller, by its ``type`` (wbc-qp by default; :mod:`aeroarm.control.factory`)."""
    sensing: SensingConfig = SensingConfig()
    health: HealthConfig = HealthConfig()
    disturbances: list[Disturbance] = []
    """Wind, rotor faults, payloads, pushes and sensor faults, each with its window (:mod:`aeroarm.world`)."""
    surfaces: list[Surface] = Field([], max_length=100)
    """Planes and boxes the tool may touch (:mod:`aeroarm.world.surfaces`); none: free flight, contacts off."""
    contact: ContactPlan | None = None
    """When and how the tool touches one of the ``surfaces`` (:mod:`aeroarm.reference.contact_plan`)."""

    @model_validator(mode="after")
    def _contact_needs_its_surface_and_controller(self):
        if self.contact is None:
            return self
        if self.contact.surface >= len(self.surfaces):
            raise ValidationError.from_exception_data("contact", [InitErrorDetails(
                type=PydanticCustomError("no_surface", "there is no surface {k} (surfaces has {n})",
                                         {"k": self.contact.surface, "n": len(self.surfaces)}),
                loc=("contact", "surface"), input=self.contact.surface)])
        if not isinstance(self.controller, ControllerConfig):
            raise ValidationError.from_exception_data("contact", [InitErrorDetails(
                type=PydanticCustomError("no_contact_mode", "{type} has no contact mode yet (wbc-qp, wbc-hqp "
                                         "and wbc-unconstrained have)", {"type": self.controller.type}),
                loc=("controller", "type"), input=self.controller.type)])
        if self.controller.contact is None:
            self.controller = self.controller.model_copy(update={"contact": ContactControl()})
        return self

    @property
    def control_period(self) -> float:
        return 1.0 / self.rates.control_hz

    @property
    def tick_hz(self) -> float:
        """The loop's tick: the fastest of the control rate, the IMU's when sensing and the F/T sensor's with
        surfaces."""
        imu = self.sensing.imu.rate_hz if self.sensing.enabled else 0.0
        force_torque = self.sensing.force_torque.rate_hz if self.surfaces else 0.0
        return max(self.rates.control_hz, imu, force_torque)

    def ticks_per(self, rate_hz: float) -> int:
        """Loop ticks per period of ``rate_hz`` (a divisor of the tick rate)."""
        return int(round(self.tick_hz / rate_hz))

    @property
    def physics_steps_per_tick(self) -> int:
        return int(round(self.rates.physics_hz / self.tick_hz))


def _scenario_path(name_or_path: str, relative_to: Path | None = None) -> Path:
    if name_or_path in BUNDLED:
        return Path(str(resources.files("aeroarm") / "scenarios" / f"{name_or_path}.yaml"))
    path = Path(name_or_path)
    if relative_to is not None and not path.is_absolute():
        path = relative_to / path
    if not path.is_file():
        raise InputError(f"{name_or_path}: no such scenario file (bundled: {', '.join(BUNDLED)})")
    return path


def _anchor_robot(raw: dict[str, Any], folder: Path) -> None:
    """A relative ``robot`` path is relative to ``folder`` (the scenario file's, or the current one for --set):
    made absolute, so that the saved config.yaml names the same robot from anywhere."""
    robot = raw.get("robot")
    if isinstance(robot, str) and robot not in BUNDLED_ROBOTS and not Path(robot).is_absolute():
        raw["robot"] = str((folder / robot).resolve())


def _read_tree(path: Path, seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The YAML mapping of ``path``, on top of its ``extends:`` parent (a bundled name or a relative path)."""
    if path.resolve() in seen:
        raise InputError(f"{path}: extends: circular chain of scenario files")
    try:
        raw = parse_yaml(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot be read as UTF-8 text ({exc.__class__.__name__})") from exc
    if not isinstance(raw, dict):
        raise InputError(f"{path}: expected a mapping of scenario fields")
    _anchor_robot(raw, path.parent)
    parent = raw.pop("extends", None)
    if parent is None:
        return raw
    if not isinstance(parent, str):
        raise InputError(f"{path}: extends: expected a bundled scenario name or a YAML path")
    try:
        parent_path = _scenario_path(parent, path.parent)
    except InputError as exc:
        raise InputError(f"{path}: extends: {exc}") from exc
    return deep_merge(_read_tree(parent_path, (*seen, path.resolve())), raw)


def scenario_tree(name_or_path: str) -> dict[str, Any]:
    """The YAML mapping of a bundled name or a scenario file, its ``extends`` chain merged, before validation."""
    return _read_tree(_scenario_path(name_or_path))


def load_scenario(name_or_path: str, overrides: list[str] = ()) -> Scenario:
    """A bundled scenario name or a YAML path, with ``key.sub=value`` overrides (values parsed as YAML).

    A file may start from another with ``extends: NAME_OR_PATH``: its own fields merge on top (mappings key
    by key; lists, such as waypoint segments, are replaced whole).
    """
    try:
        return _load_scenario(name_or_path, overrides)
    except RecursionError as exc:  # a 'extends' chain or a value nested thousands deep
        raise InputError(f"{name_or_path}: nested too deeply (an extends chain or a value)") from exc


def _load_scenario(name_or_path: str, overrides: list[str]) -> Scenario:
    path = _scenario_path(name_or_path)
    raw = _read_tree(path)
    for item in overrides:
        if "=" not in item:
            raise InputError(f"{item}: expected key=value", option="--set")
        key, text = item.split("=", 1)
        try:
            value = parse_yaml(text)
        except yaml.YAMLError as exc:
            raise InputError(f"{item}: the value is not valid YAML", option="--set") from exc
        set_dotted(raw, key.strip(), value)
        if key.strip() == "robot":
            _anchor_robot(raw, Path.cwd())
    try:
        scenario = Scenario.model_validate(raw)
    except ValidationError as exc:
        raise _blame(path, overrides, validation_field(exc), validation_message(exc)) from exc
    _check_schedule(scenario, lambda field, message: _blame(path, overrides, field, message))
    return scenario


def _blame(path: Path, overrides: list[str], field: str, message: str) -> InputError:
    """The error of a bad ``field``, naming where it came from: the last override that wrote it or a section
    holding it (``--set`` on the command line), else the file."""
    for item in reversed(overrides):
        key = item.split("=", 1)[0].strip()
        if field == key or field.startswith(f"{key}.") or key.startswith(f"{field}."):
            return InputError(f"{item}: {message}", option="--set")
    return InputError(f"{path}: {message}")


def _check_schedule(scenario: Scenario, blame: Callable[[str, str], InputError]) -> None:
    """At least one control period; rates must nest: physics on the loop tick, control/IMU/GNSS on integer ratios;
    estimator gains stable. ``blame(field, message)`` is the error naming where a field came from."""
    rates, sensing = scenario.rates, scenario.sensing
    if scenario.duration_s < scenario.control_period:
        raise blame("duration_s", f"duration_s ({scenario.duration_s} s) is shorter than one control period "
                                  f"({scenario.control_period:g} s)")
    if sensing.enabled:
        try:
            check_rates(sensing.imu, sensing.gnss, rates.control_hz)
        except ValueError as exc:
            raise blame("sensing", f"sensing.{exc}") from exc
        try:
            check_gain_stability(sensing.estimator, sensing.gnss.rate_hz)
        except ValueError as exc:
            raise blame("sensing.estimator", f"sensing.estimator.{exc}") from exc
    nested = [rates.control_hz, sensing.force_torque.rate_hz] + ([sensing.imu.rate_hz] if sensing.enabled else [])
    if scenario.surfaces and not all(is_integer_ratio(scenario.tick_hz, rate) for rate in nested):
        raise blame("sensing.force_torque.rate_hz",
                    f"sensing.force_torque.rate_hz ({sensing.force_torque.rate_hz} Hz) must divide, or be a multiple "
                    f"of, the control rate ({rates.control_hz} Hz)"
                    f"{f' and sensing.imu.rate_hz ({sensing.imu.rate_hz} Hz)' if sensing.enabled else ''}: every "
                    f"rate an integer divisor of the fastest")
    what = ", ".join(["control_hz", *(["sensing.imu.rate_hz"] if sensing.enabled else []),
                      *(["sensing.force_torque.rate_hz"] if scenario.surfaces else [])])
    if not is_integer_ratio(rates.physics_hz, scenario.tick_hz):
        raise blame("rates", f"rates.physics_hz ({rates.physics_hz} Hz) must be an integer multiple of {what}")
    if scenario.physics_steps_per_tick > MAX_PHYSICS_STEPS_PER_TICK:
        raise blame("rates", f"rates.physics_hz ({rates.physics_hz} Hz) is more than {MAX_PHYSICS_STEPS_PER_TICK} "
                             f"physics steps per tick of {what} ({scenario.tick_hz} Hz)")
    gain = scenario.controller.joint_limits.barrier_gain if isinstance(scenario.controller, ControllerConfig) else None
    if gain is not None and gain * scenario.control_period > BARRIER_GAIN_TIMES_PERIOD:
        raise blame("controller.joint_limits.barrier_gain",
                    f"controller.joint_limits.barrier_gain ({gain} 1/s) times the control period must be at most "
                    f"{BARRIER_GAIN_TIMES_PERIOD} (the barrier is exact only in continuous time): at most "
                    f"{BARRIER_GAIN_TIMES_PERIOD / scenario.control_period:g} 1/s here")
    for k, surface in enumerate(scenario.surfaces):
        if surface.solref[0] < 2.0 / rates.physics_hz:
            raise blame(f"surfaces.{k}.solref", f"surfaces.{k}.solref: time constant {surface.solref[0]} s must be at "
                                                 f"least twice the physics step ({1.0 / rates.physics_hz:g} s), or "
                                                 "contacts jitter")
    gain = scenario.controller.joint_observer_gain if isinstance(scenario.controller, ControllerConfig) else None
    if gain is not None and gain * scenario.control_period > OBSERVER_GAIN_TIMES_PERIOD:
        raise blame("controller.joint_observer_gain",
                    f"controller.joint_observer_gain ({gain} 1/s) times the control period must be at most "
                    f"{OBSERVER_GAIN_TIMES_PERIOD} (the observer's discrete loop): at most "
                    f"{OBSERVER_GAIN_TIMES_PERIOD / scenario.control_period:g} 1/s here")


def scenario_yaml(scenario: Scenario) -> str:
    return yaml.safe_dump(scenario.model_dump(mode="json"), sort_keys=False)


def initial_joints(scenario: Scenario, home: np.ndarray) -> np.ndarray:
    return home.copy() if scenario.initial.joints is None else np.asarray(scenario.initial.joints, dtype=float)


def disturbance_windows(scenario: Scenario) -> list[tuple[str, float, float | None]]:
    """(label, t_start, t_end) [s] of each disturbance entry, for figures (t_end None: open-ended)."""
    return [(f"{k}: {entry.type}", float(entry.t_start), entry.finite_end) for k, entry in enumerate(scenario.disturbances)]
