"""Scenario files: YAML validated by pydantic (unknown keys rejected), with ``--set a.b=c`` overrides."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from aeroarm.control.config import ControllerConfig
from aeroarm.errors import InputError, describe_validation_error

BUNDLED = ("s1-setpoint", "s2-tracking")


class Uncertainty(BaseModel):
    """The controller model's mismatch (the plant is the true description). Default: the paper's."""

    model_config = ConfigDict(extra="forbid")
    enabled: bool = True
    links: list[str] | None = None
    mass_scale: float = Field(0.9, gt=0.0)
    inertia_scale: float = Field(0.9, gt=0.0)
    drop_products_of_inertia: bool = True


class ActuatorOverrides(BaseModel):
    """Changes to the robot's airframe for this scenario (plant and model alike); null keeps the robot's."""

    model_config = ConfigDict(extra="forbid")
    thrust_range: tuple[float, float] | None = None
    motor_time_constant: float | None = Field(None, gt=0.0)


class Rates(BaseModel):
    model_config = ConfigDict(extra="forbid")
    physics_hz: float = Field(1000.0, gt=0.0)
    control_hz: float = Field(200.0, gt=0.0)


class InitialState(BaseModel):
    """At rest; base position [m] (world), yaw [rad]; joints at the robot's home posture unless given."""

    model_config = ConfigDict(extra="forbid")
    base_position: tuple[float, float, float] = (0.0, 0.0, 1.0)
    yaw: float = 0.0
    joints: list[float] | None = None


class Scenario(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    robot: str = "default"
    reference: Literal["hover", "s1-setpoint", "s2-tracking"]
    duration_s: float = Field(gt=0.0)
    seed: int = 0
    integrator: Literal["rk4", "euler", "implicitfast"] = "rk4"
    initial: InitialState = InitialState()
    uncertainty: Uncertainty = Uncertainty()
    actuators: ActuatorOverrides = ActuatorOverrides()
    rates: Rates = Rates()
    controller: ControllerConfig = ControllerConfig()

    @property
    def control_period(self) -> float:
        return 1.0 / self.rates.control_hz

    @property
    def physics_steps_per_control(self) -> int:
        return int(round(self.rates.physics_hz / self.rates.control_hz))


def _set(tree: dict[str, Any], dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = tree
    for key in keys[:-1]:
        child = node.setdefault(key, {})
        if not isinstance(child, dict):
            raise InputError(f"--set {dotted}: '{key}' is not a section")
        node = child
    node[keys[-1]] = value


def load_scenario(name_or_path: str, overrides: list[str] = ()) -> Scenario:
    """A bundled scenario name or a YAML path, with ``key.sub=value`` overrides (values parsed as YAML)."""
    if name_or_path in BUNDLED:
        path = Path(str(resources.files("aeroarm") / "scenarios" / f"{name_or_path}.yaml"))
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise InputError(f"{name_or_path}: no such scenario file (bundled: {', '.join(BUNDLED)})")
    try:
        raw = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from exc
    if not isinstance(raw, dict):
        raise InputError(f"{path}: expected a mapping of scenario fields")
    for item in overrides:
        if "=" not in item:
            raise InputError(f"--set {item}: expected key=value")
        key, text = item.split("=", 1)
        _set(raw, key.strip(), yaml.safe_load(text))
    try:
        scenario = Scenario.model_validate(raw)
    except ValidationError as exc:
        raise InputError(describe_validation_error(str(path), exc)) from exc
    ratio = scenario.rates.physics_hz / scenario.rates.control_hz
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise InputError(f"{path}: rates: physics_hz must be an integer multiple of control_hz")
    return scenario


def scenario_yaml(scenario: Scenario) -> str:
    return yaml.safe_dump(scenario.model_dump(mode="json"), sort_keys=False)


def initial_joints(scenario: Scenario, home: np.ndarray) -> np.ndarray:
    return home.copy() if scenario.initial.joints is None else np.asarray(scenario.initial.joints, dtype=float)
