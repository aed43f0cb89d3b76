"""The part of the plant an effect may touch over one physics step: read the state it needs, add wrenches, set
rotor efficiencies and the held payload. :meth:`PlantAccess.apply` then hands the step's sums to the plant
(through its own methods: wrenches by :meth:`~aeroarm.plant.mujoco_plant.MujocoPlant.apply_external_wrench`),
changing a gain or a mass only when it changed.

Forces [N] and torques [N m] are in the world frame. A wrench is added at a point of a body: its frame
``origin``, its centre of mass ``com``, or the ``end_effector`` point (on the end-effector link); the forces of
one point are summed first and then moved to the body's centre of mass (where MuJoCo applies them) once.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.plant.mujoco_plant import MujocoPlant

Point = Literal["origin", "com", "end_effector"]


class PlantAccess:
    """One run's plant as effects see it. ``rotors``: the number of rotors; ``base`` and ``end_effector``: the
    names of the base and end-effector links."""

    def __init__(self, plant: MujocoPlant) -> None:
        self._plant = plant
        description = plant.description
        self.base = description.base_link
        self.end_effector = description.end_effector
        self.rotors = len(description.airframe.rotors)
        self._applied_efficiencies = np.ones(self.rotors)
        self._applied_payload: tuple[float, Vector, Vector] | None = None
        self._begin()

    def _begin(self) -> None:
        self._wrenches: dict[tuple[str, Point], list[Vector]] = {}
        self.efficiencies = np.ones(self.rotors)
        """Rotor efficiencies over this step (1: nominal), set by :meth:`set_rotor_efficiency`."""
        self.payload: tuple[float, Vector, Vector] | None = None
        """(mass [kg], centre of mass [m], principal moments [kg m^2], end-effector link frame) held this step."""
        self.air_velocity = np.zeros(3)
        """The air's velocity [m/s, world] at the vehicle this step (what winds add; logged)."""
        self.drag_on_links = False
        """Whether the arm links feel the air this step, as well as the base."""

    @property
    def time(self) -> float:
        """The plant's clock [s] at the start of the step."""
        return float(self._plant.data.time)

    @property
    def base_velocity(self) -> Vector:
        """Linear velocity of the base origin [m/s, world] (read-only view)."""
        return self._plant.data.qvel[0:3]

    def rotation(self, body: str) -> Matrix:
        """Rotation of ``body``'s frame, body to world."""
        return self._plant.data.xmat[self._plant.body_id(body)].reshape(3, 3)

    def link_velocity(self, body: str) -> Vector:
        """Linear velocity [m/s, world] of the centre of mass of link ``body``."""
        return self._plant.link_velocity(body)

    def add_wrench(self, body: str, force: Vector, torque: Vector | None = None, at: Point = "origin") -> None:
        """Add ``force`` (and ``torque``) [N, N m, world] applied at point ``at`` of ``body`` over this step."""
        total = self._wrenches.get((body, at))
        if total is None:
            total = self._wrenches[(body, at)] = [np.zeros(3), np.zeros(3)]
        total[0] = total[0] + force
        if torque is not None:
            total[1] = total[1] + torque

    def wrench_at(self, body: str, at: Point) -> tuple[Vector, Vector]:
        """The force and torque [N, N m, world] added at point ``at`` of ``body`` this step (zeros if none)."""
        total = self._wrenches.get((body, at))
        return (np.zeros(3), np.zeros(3)) if total is None else (total[0].copy(), total[1].copy())

    def set_rotor_efficiency(self, rotor: int, efficiency: float) -> None:
        """Rotor ``rotor`` (0-based) delivers ``efficiency`` times its command this step."""
        self.efficiencies[rotor] = efficiency

    def hold_payload(self, mass: float, offset: Vector, inertia: Vector) -> None:
        """The end effector holds a payload this step (the plant must have been built with one)."""
        self.payload = (mass, offset, inertia)

    def add_air_velocity(self, velocity: Vector, on_links: bool = False) -> None:
        """Move the air at the vehicle by ``velocity`` [m/s, world] this step (on the arm links too, with
        ``on_links``); the airframe's drag in it is the world's (:mod:`aeroarm.world.air`)."""
        self.air_velocity = self.air_velocity + velocity
        self.drag_on_links = self.drag_on_links or on_links

    def apply(self) -> None:
        """Hand this step's sums to the plant: rotor gains and the payload when they changed, the wrenches
        moved to each body's centre of mass; the sums stay readable until :meth:`next_step`."""
        plant = self._plant
        if not np.array_equal(self.efficiencies, self._applied_efficiencies):
            plant.set_rotor_efficiencies(self.efficiencies)
            self._applied_efficiencies = self.efficiencies.copy()
        if _payload_key(self.payload) != _payload_key(self._applied_payload):
            mass, offset, inertia = (0.0, np.zeros(3), np.zeros(3)) if self.payload is None else self.payload
            plant.set_payload(mass, np.asarray(offset, dtype=float), np.asarray(inertia, dtype=float))
            self._applied_payload = self.payload
        plant.clear_external_wrenches()
        bodies: dict[str, list[Vector]] = {}
        for (body, at), (force, torque) in self._wrenches.items():
            moved = torque + plant.point_to_com(body, self._point(body, at), force) if at != "com" else torque
            total = bodies.get(body)
            bodies[body] = [force, moved] if total is None else [total[0] + force, total[1] + moved]
        for body, (force, torque) in bodies.items():
            plant.apply_external_wrench(body, force, torque)

    def next_step(self) -> None:
        """Start the next physics step's sums (gains and payload stay applied until an effect changes them)."""
        self._begin()

    def _point(self, body: str, at: Point) -> Vector:
        if at == "end_effector":
            return self._plant.ee_point
        return self._plant.data.xpos[self._plant.body_id(body)]


def _payload_key(payload: tuple[float, Vector, Vector] | None) -> tuple[float, ...] | None:
    """A held payload by value (mass, offset, inertia), None when none is held."""
    return None if payload is None else (float(payload[0]), *np.ravel(payload[1]), *np.ravel(payload[2]))
