"""The robot description: one object from which both the MuJoCo plant and the Pinocchio model are built.

Frames: every link frame is FLU-style as written in the URDF; the base link frame sits at the quadrotor's
centre of mass. Units SI. Inertia tensors are about the link's centre of mass, in the link frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aeroarm.conventions import GRAVITY, Matrix, Vector


@dataclass(frozen=True)
class _Constant:
    """A frozen part of a description whose arrays are read-only copies too: one description is shared by the
    plant, the controller's model and the checks, and none of them may change it for the others."""

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray):
                copy = value.copy()
                copy.flags.writeable = False
                object.__setattr__(self, name, copy)


@dataclass(frozen=True)
class Inertial(_Constant):
    """Mass [kg], centre of mass [m] in the link frame, inertia [kg m^2] about the CoM in link axes."""

    mass: float
    com: Vector
    inertia: Matrix


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial | None


@dataclass(frozen=True)
class Joint(_Constant):
    """A URDF joint. ``origin_*`` is the child frame in the parent link frame at q = 0.

    ``kind`` is "revolute" or "fixed" (continuous joints are revolute with limits ±inf).
    Limits in rad, effort in N m, velocity in rad/s (inf when absent).
    """

    name: str
    kind: str
    parent: str
    child: str
    origin_xyz: Vector
    origin_rotation: Matrix
    axis: Vector
    lower: float = -np.inf
    upper: float = np.inf
    effort: float = np.inf
    velocity: float = np.inf


@dataclass(frozen=True)
class Rotor(_Constant):
    """Rotor at ``position`` [m] in the base frame, thrust along +z_B; spin +1 = CCW seen from above."""

    position: Vector
    spin: int


DEFAULT_AIR_DENSITY = 1.225
"""ISA sea-level air density [kg/m^3]."""
DEFAULT_BASE_AREA_COEFFICIENTS = (0.04, 0.04, 0.08)
"""Drag areas CdA [m^2] along base x, y, z of a ~0.45 m quad-X with 10" propellers (docs/robot.md#drag)."""


@dataclass(frozen=True)
class Drag(_Constant):
    """Quadratic drag coefficients of the plant (docs/disturbances.md#wind): air density [kg/m^3], the base's
    drag areas CdA [m^2] along its x, y, z axes, and isotropic CdA [m^2] per arm link (absent: none)."""

    air_density: float = DEFAULT_AIR_DENSITY
    base_area_coefficients: Vector = field(default_factory=lambda: np.array(DEFAULT_BASE_AREA_COEFFICIENTS))
    link_area_coefficients: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Collision(_Constant):
    """The robot's contact shapes, used only when a scenario has surfaces (docs/robot.md#collision-geometry): the tool
    tip, a sphere of ``tool_radius`` [m] at the end-effector point; the base, a box of half-sizes
    ``base_half_size`` [m] (base frame); each rotor, a disc of ``rotor_radius`` [m] at its position; each arm link, a
    capsule of ``link_radius`` [m] from its joint to the next."""

    tool_radius: float = 0.01
    base_half_size: Vector = field(default_factory=lambda: np.array([0.06, 0.06, 0.03]))
    rotor_radius: float = 0.127
    link_radius: float = 0.015


DEFAULT_COLLISION = Collision()
"""The shapes of an airframe file without a ``collision`` section (a 10" propeller, a small tool tip)."""


@dataclass(frozen=True)
class Airframe(_Constant):
    """Rotor geometry and actuator data, plus plant-only effects (docs/robot.md, "Rotors and allocation" and
    "Plant-only effects")."""

    rotors: tuple[Rotor, ...]
    thrust_min: float
    thrust_max: float
    yaw_moment_coefficient: float
    motor_time_constant: float | None
    joint_damping: Vector
    home_posture: Vector
    drag: Drag = field(default_factory=Drag)
    collision: Collision = field(default_factory=Collision)


@dataclass(frozen=True)
class RobotDescription(_Constant):
    """Links, joints (parents before children) and airframe of one aerial manipulator.

    ``actuated_joints`` are the non-fixed joints in description order; they define q and the last n entries
    of nu = [pdot_B (world); omega_B (base); qdot].
    """

    name: str
    base_link: str
    end_effector: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    airframe: Airframe
    source: Path | None = None
    _links_by_name: dict[str, Link] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "_links_by_name", {link.name: link for link in self.links})

    def link(self, name: str) -> Link:
        return self._links_by_name[name]

    @property
    def actuated_joints(self) -> tuple[Joint, ...]:
        return tuple(j for j in self.joints if j.kind != "fixed")

    @property
    def n_joints(self) -> int:
        return len(self.actuated_joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.actuated_joints)

    @property
    def q_min(self) -> Vector:
        return np.array([j.lower for j in self.actuated_joints])

    @property
    def q_max(self) -> Vector:
        return np.array([j.upper for j in self.actuated_joints])

    @property
    def torque_max(self) -> Vector:
        return np.array([j.effort for j in self.actuated_joints])

    @property
    def arm_links(self) -> tuple[str, ...]:
        """Names of all massive links except the base."""
        return tuple(l.name for l in self.links if l.name != self.base_link and l.inertial is not None)

    def mass_of(self, names: tuple[str, ...] | list[str]) -> float:
        return float(sum(self.link(n).inertial.mass for n in names if self.link(n).inertial is not None))

    @property
    def total_mass(self) -> float:
        return self.mass_of([l.name for l in self.links])

    @property
    def weight(self) -> float:
        """Total weight [N]."""
        return self.total_mass * GRAVITY
