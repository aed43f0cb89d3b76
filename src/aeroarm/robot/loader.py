"""Load and validate a robot: URDF (rigid bodies, joints, limits) + airframe YAML (rotors, actuators).

A robot is named by its airframe YAML, whose ``urdf`` field points to the URDF (relative to the YAML), or by
a directory holding ``airframe.yaml``. ``load_robot()`` with no argument loads the bundled default robot.
"""

from __future__ import annotations

from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from aeroarm.errors import InputError, describe_validation_error
from aeroarm.robot.allocation import Allocation
from aeroarm.robot.description import (
    DEFAULT_AIR_DENSITY,
    DEFAULT_BASE_AREA_COEFFICIENTS,
    DEFAULT_COLLISION,
    Airframe,
    Collision,
    Drag,
    RobotDescription,
    Rotor,
)
from aeroarm.robot.urdf import read_urdf
from aeroarm.schema import PositiveVec3, Real
from aeroarm.tree import parse_yaml

DEFAULT_ROBOT = "default"
BUNDLED_ROBOTS = (DEFAULT_ROBOT, "hexarotor")
"""Robots shipped in ``aeroarm/robots/NAME`` (docs/robot.md): the default quadrotor arm and its Y6 hexarotor."""


class RotorSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    position: tuple[Real, Real, Real] = Field(description="rotor centre in the base frame (FLU) [m]")
    spin: Literal["ccw", "cw"] = Field(description="propeller spin seen from above")


class DragSpec(BaseModel):
    """Quadratic drag F = ½ ρ |v_r| R diag(CdA) Rᵀ v_r (docs/robot.md#drag); used only when a wind blows."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    air_density: Real = Field(default=DEFAULT_AIR_DENSITY, gt=0.0, description="air density ρ [kg/m^3]")
    base_area_coefficients: tuple[Real, Real, Real] = Field(
        default=DEFAULT_BASE_AREA_COEFFICIENTS, description="CdA along base x, y, z [m^2]"
    )
    link_area_coefficients: dict[str, Real] = Field(
        default_factory=dict, description="isotropic CdA [m^2] per arm link; absent links: none"
    )

    @field_validator("base_area_coefficients", "link_area_coefficients")
    @classmethod
    def _non_negative(cls, value: tuple[float, ...] | dict[str, float]) -> tuple[float, ...] | dict[str, float]:
        if any(v < 0.0 for v in (value.values() if isinstance(value, dict) else value)):
            raise ValueError("drag areas must be non-negative")
        return value


class CollisionSpec(BaseModel):
    """The robot's contact shapes (docs/robot.md#collision-geometry); used only when a scenario has surfaces."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    tool_radius: Real = Field(default=DEFAULT_COLLISION.tool_radius, gt=0.0, le=0.1,
                              description="tool-tip sphere at the end effector [m]")
    base_half_size: PositiveVec3 = Field(default=tuple(DEFAULT_COLLISION.base_half_size.tolist()),
                                         description="base box half-sizes, base frame [m]")
    rotor_radius: Real = Field(default=DEFAULT_COLLISION.rotor_radius, gt=0.0, le=1.0,
                               description="propeller disc radius [m]")
    link_radius: Real = Field(default=DEFAULT_COLLISION.link_radius, gt=0.0, le=0.2,
                              description="arm link capsule radius [m]")


class AirframeSpec(BaseModel):
    """Schema of the airframe YAML (unknown keys are rejected)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    urdf: str
    base_link: str
    end_effector: str
    rotors: list[RotorSpec] = Field(min_length=4)
    thrust_range: tuple[Real, Real]
    yaw_moment_coefficient: Real = Field(gt=0.0)
    motor_time_constant: Real | None = Field(default=None, gt=0.0)
    joint_damping: Real | dict[str, Real] = 0.0
    home_posture: list[Real] | None = None
    drag: DragSpec = Field(default_factory=DragSpec)
    collision: CollisionSpec = Field(default_factory=CollisionSpec)

    @field_validator("thrust_range")
    @classmethod
    def _thrust_range(cls, value: tuple[float, float]) -> tuple[float, float]:
        low, high = value
        if not (0.0 <= low < high and np.isfinite(high)):
            raise ValueError(f"expected [min, max] with 0 <= min < max, got [{low}, {high}]")
        return value

    @field_validator("joint_damping")
    @classmethod
    def _damping(cls, value: float | dict[str, float]) -> float | dict[str, float]:
        values = value.values() if isinstance(value, dict) else [value]
        if any(v < 0.0 for v in values):
            raise ValueError("joint damping must be non-negative")
        return value


def robot_path(robot: str | Path | None) -> Path:
    """The airframe YAML of a bundled robot name, a directory or a YAML path."""
    if robot is None or str(robot) in BUNDLED_ROBOTS:
        return Path(str(resources.files("aeroarm") / "robots" / str(robot or DEFAULT_ROBOT) / "airframe.yaml"))
    path = Path(robot)
    return path / "airframe.yaml" if path.is_dir() else path


def load_robot(robot: str | Path | None = None) -> RobotDescription:
    """Read and validate a robot description; raises :class:`InputError` naming file and field."""
    path = robot_path(robot)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    try:
        raw = parse_yaml(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot be read as UTF-8 text ({exc.__class__.__name__})") from exc
    if not isinstance(raw, dict):
        raise InputError(f"{path}: expected a mapping of airframe fields")
    try:
        spec = AirframeSpec.model_validate(raw)
    except ValidationError as exc:
        raise InputError(describe_validation_error(str(path), exc)) from exc

    name, links, joints = read_urdf((path.parent / spec.urdf).resolve(), spec.base_link)
    if spec.end_effector not in {link.name for link in links}:
        raise InputError(f"{path}: end_effector: frame '{spec.end_effector}' is not a link of {spec.urdf}")
    actuated = [j.name for j in joints if j.kind != "fixed"]
    parent_joint = {j.child: j for j in joints}
    link, moved = spec.end_effector, False
    while link in parent_joint and not moved:
        moved, link = parent_joint[link].kind != "fixed", parent_joint[link].parent
    if actuated and not moved:
        raise InputError(f"{path}: end_effector: no actuated joint moves '{spec.end_effector}' (it is fixed to the "
                         "base); the end-effector task needs one between them")
    if not actuated:
        raise InputError(f"{path}: urdf: {spec.urdf} has no revolute or continuous joint; the end-effector task "
                         "needs at least one actuated arm joint")
    damping = _per_joint(path, "joint_damping", spec.joint_damping, actuated)
    arm_links = [link.name for link in links if link.name != spec.base_link and link.inertial is not None]
    _known(path, "drag.link_area_coefficients", spec.drag.link_area_coefficients, arm_links, "arm link")
    home = np.zeros(len(actuated)) if spec.home_posture is None else np.asarray(spec.home_posture, dtype=float)
    if home.shape != (len(actuated),):
        raise InputError(f"{path}: home_posture: expected {len(actuated)} values (one per joint), got {home.size}")
    lower = np.array([j.lower for j in joints if j.kind != "fixed"])
    upper = np.array([j.upper for j in joints if j.kind != "fixed"])
    if np.any(home < lower) or np.any(home > upper):
        raise InputError(f"{path}: home_posture: {home.tolist()} is outside the URDF joint limits")
    airframe = Airframe(
        rotors=tuple(Rotor(np.asarray(r.position, dtype=float), 1 if r.spin == "ccw" else -1) for r in spec.rotors),
        thrust_min=spec.thrust_range[0],
        thrust_max=spec.thrust_range[1],
        yaw_moment_coefficient=spec.yaw_moment_coefficient,
        motor_time_constant=spec.motor_time_constant,
        joint_damping=damping,
        home_posture=home,
        drag=Drag(
            air_density=spec.drag.air_density,
            base_area_coefficients=np.asarray(spec.drag.base_area_coefficients, dtype=float),
            link_area_coefficients=dict(spec.drag.link_area_coefficients),
        ),
        collision=Collision(
            tool_radius=spec.collision.tool_radius,
            base_half_size=np.asarray(spec.collision.base_half_size, dtype=float),
            rotor_radius=spec.collision.rotor_radius,
            link_radius=spec.collision.link_radius,
        ),
    )
    try:
        Allocation(airframe)
    except ValueError as exc:
        raise InputError(f"{path}: rotors: {exc}") from exc
    return RobotDescription(
        name=name,
        base_link=spec.base_link,
        end_effector=spec.end_effector,
        links=links,
        joints=joints,
        airframe=airframe,
        source=path,
    )


def _per_joint(path: Path, field: str, value: float | dict[str, float], joints: list[str]) -> np.ndarray:
    if not isinstance(value, dict):
        return np.full(len(joints), float(value))
    _known(path, field, value, joints, "joint")
    return np.array([float(value.get(name, 0.0)) for name in joints])


def _known(path: Path, field: str, names: Iterable[str], known: list[str], kind: str) -> None:
    unknown = sorted(set(names) - set(known))
    if unknown:
        raise InputError(f"{path}: {field}: unknown {kind}(s) {unknown}; {kind}s are {known}")
