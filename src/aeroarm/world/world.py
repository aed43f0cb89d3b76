"""One run's world: the effects of its disturbance entries (and of any a caller adds) behind the few calls the
runner and the sensing loop make, with no list of types:

- :meth:`World.act` before every physics step (the plant's ``before_step``): each effect that acts on the plant
  adds its part through a :class:`~aeroarm.world.plant_access.PlantAccess`, then the airframe's drag in the air
  they moved, then the sums go to the plant;
- :meth:`World.told` at every control step: what the controller is told (:class:`~aeroarm.world.effect.Told`);
- :meth:`World.sense_imu` and :meth:`World.sense_gnss` at every sample;
- :meth:`World.columns` for the log (docs/disturbances.md#what-the-log-holds).

A physics step [t, t + dt) is inside a window when its midpoint is: a window edge falls on the step that starts at
it, whatever the rounding of the plant's clock.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from aeroarm.world.air import AirDrag
from aeroarm.world.effect import Effect, EffectContext, ImuSample, Told
from aeroarm.world.plant_access import PlantAccess

if TYPE_CHECKING:
    from aeroarm.plant.mujoco_plant import MujocoPlant
    from aeroarm.robot.description import RobotDescription
    from aeroarm.sensors.gnss import GnssFix
    from aeroarm.sim.sensing import SensingConfig
    from aeroarm.state import RobotState
    from aeroarm.world.entry import Entry

PLANT_COLUMNS = {
    "disturbance_force_base": "external force on the base [N, world] (at its origin)",
    "disturbance_torque_base": "external torque on the base [N m, world]",
    "disturbance_force_ee": "external force at the end effector [N, world]",
    "air_velocity": "the air's velocity at the vehicle [m/s, world]",
    "rotor_efficiency": "each rotor's efficiency (1: nominal)",
    "payload_mass": "mass of the held payload [kg] (0: none)",
}
"""The log columns of a world that acts on the plant, at the last physics step before each control step."""


class World:
    """The effects of one run, in the order of the entries (then the caller's); ``dt`` is the physics step [s]."""

    def __init__(self, effects: Sequence[Effect], n_rotors: int, dt: float) -> None:
        self.effects = list(effects)
        self.dt = dt
        self.n_rotors = n_rotors
        self._on_plant = [e for e in self.effects if e.on_plant]
        self._moves_air = any(e.moves_air for e in self.effects)
        self._access: PlantAccess | None = None
        self._drag: AirDrag | None = None

    @classmethod
    def of(cls, entries: Sequence[Entry], truth: RobotDescription, seed: int, dt: float, duration_s: float,
           altitude_m: float, sensing: SensingConfig, extra: Sequence[Effect] = ()) -> World:
        """The world of a scenario's ``entries`` (each builds its effect from an :class:`EffectContext`) and the
        ``extra`` effects a caller brings."""
        effects = [entry.effect(EffectContext(k, truth, seed, dt, duration_s, altitude_m, sensing))
                   for k, entry in enumerate(entries)]
        return cls([*effects, *extra], len(truth.airframe.rotors), dt)

    @property
    def on_plant(self) -> bool:
        """Whether anything acts on the plant (then :meth:`act` runs before each physics step)."""
        return bool(self._on_plant)

    @property
    def plant_features(self) -> frozenset[str]:
        """What the plant must be built with (``payload``: a payload body)."""
        return frozenset().union(*(e.plant_features for e in self.effects))

    @property
    def described(self) -> dict[str, str]:
        """What each of the world's log columns holds (:meth:`columns`)."""
        own = {key: text for effect in self.effects for key, text in effect.described.items()}
        return {**PLANT_COLUMNS, **own} if self._on_plant else own

    def act(self, plant: MujocoPlant) -> None:
        """Apply the effects of the physics step that starts at the plant's current time."""
        if self._access is None:
            self._access = PlantAccess(plant)
            self._drag = AirDrag(plant.description) if self._moves_air else None
        access = self._access
        access.next_step()
        t = access.time + 0.5 * self.dt
        for effect in self._on_plant:
            effect.act(access, t)
        if self._drag is not None:
            self._drag.act(access)
        access.apply()

    def told(self, t: float) -> Told:
        """What the controller is told over the control step at ``t`` [s] (the physics step's midpoint rule)."""
        told = Told(np.ones(self.n_rotors))
        for effect in self.effects:
            effect.tell(t + 0.5 * self.dt, told)
        return told

    def sense_imu(self, t: float, sample: ImuSample) -> None:
        for effect in self.effects:
            effect.sense_imu(t, sample)

    def sense_gnss(self, t: float, truth: RobotState, fix: GnssFix | None) -> GnssFix | None:
        for effect in self.effects:
            fix = effect.sense_gnss(t, truth, fix)
        return fix

    def columns(self) -> dict[str, Any]:
        """The log's world columns at the last applied physics step (:data:`PLANT_COLUMNS` when anything acts
        on the plant) and each effect's own."""
        own = {key: value for effect in self.effects for key, value in effect.columns().items()}
        access = self._access
        if access is None or not self._on_plant:
            return own
        base, ee = access.base, access.end_effector
        force_base, torque_base = access.wrench_at(base, "origin")
        payload = access.payload
        return {
            "disturbance_force_base": force_base,
            "disturbance_torque_base": torque_base,
            "disturbance_force_ee": access.wrench_at(ee, "end_effector")[0],
            "air_velocity": access.air_velocity.copy(),
            "rotor_efficiency": access.efficiencies.copy(),
            "payload_mass": 0.0 if payload is None else float(payload[0]),
            **own,
        }
