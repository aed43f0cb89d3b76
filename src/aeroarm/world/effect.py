"""What the world does over a run, one :class:`Effect` per disturbance entry (or per effect a caller brings to
:func:`aeroarm.simulate`): to the plant before every physics step, to the sensors at every sample, and what the
controller is told when it is known. The runner and the sensing loop call the :class:`~aeroarm.world.world.World`
that holds them; neither knows a type.

Every method of :class:`Effect` does nothing unless a type overrides it. Times are scenario time [s]; vectors are
in the world frame (ENU) unless they say otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from aeroarm.conventions import Vector
from aeroarm.robot.description import RobotDescription
from aeroarm.seeding import rng

if TYPE_CHECKING:  # configuration and the sensor types only: building an effect imports no physics engine
    from aeroarm.sensors.gnss import GnssFix
    from aeroarm.sim.sensing import SensingConfig
    from aeroarm.state import RobotState
    from aeroarm.world.plant_access import PlantAccess


@dataclass(frozen=True)
class EffectContext:
    """What an entry's effect is built from: its ``index`` in the scenario's ``disturbances`` list, the true robot,
    the scenario's seed, the physics step ``dt`` [s], the run's ``duration_s`` [s], the vehicle's initial altitude
    [m] and the scenario's sensing configuration."""

    index: int
    truth: RobotDescription
    seed: int
    dt: float
    duration_s: float
    altitude_m: float
    sensing: SensingConfig

    def rng(self, stream: str) -> np.random.Generator:
        """The entry's own random stream ``stream`` (:mod:`aeroarm.seeding`): the same seed, the same draws."""
        return rng(self.seed, stream, self.index)


@dataclass
class Told:
    """What the controller is told of the world at a control step: the rotor efficiencies it knows (1 for a
    rotor it knows nothing wrong with) and the payload it knows it holds (mass [kg], centre of mass [m] and
    principal moments [kg m^2], end-effector link frame), if any."""

    efficiencies: Vector
    payload: tuple[float, Vector, Vector] | None = None

    def key(self) -> tuple[Any, ...]:
        """Equal when the controller has nothing new to learn."""
        payload = None if self.payload is None else (self.payload[0], *self.payload[1], *self.payload[2])
        return (*self.efficiencies.tolist(), payload)


@dataclass
class ImuSample:
    """One IMU reading: specific force [m/s^2] and angular rate [rad/s], sensor frame. An effect that changes it
    sets ``spiked`` (counted as ``imu_spikes`` in the log)."""

    accel: Vector
    gyro: Vector
    spiked: int = field(default=0)


class Effect:
    """One effect over a run. ``plant_features`` names what the plant must be built with for it (``payload``: a
    payload body on the end effector); ``on_plant`` whether it acts on the plant (then :meth:`act` runs before
    every physics step, and the log holds the world's plant columns,
    :data:`~aeroarm.world.world.PLANT_COLUMNS`); ``moves_air`` whether it moves the air (then the airframe's
    drag acts, :mod:`aeroarm.world.air`)."""

    plant_features: ClassVar[frozenset[str]] = frozenset()
    on_plant: ClassVar[bool] = False
    moves_air: ClassVar[bool] = False
    described: ClassVar[dict[str, str]] = {}
    """What each of its own log columns (:meth:`columns`) holds, with units and frame."""

    def act(self, plant: PlantAccess, t: float) -> None:
        """Before the physics step whose midpoint is ``t``: forces, rotor gains, payload (through ``plant``)."""

    def tell(self, t: float, told: Told) -> None:
        """What the controller may know at time ``t`` (the same midpoint rule): change ``told`` in place."""

    def sense_imu(self, t: float, sample: ImuSample) -> None:
        """The IMU sample taken at ``t``: change it in place."""

    def sense_gnss(self, t: float, truth: RobotState, fix: GnssFix | None) -> GnssFix | None:
        """The GNSS fix at ``t`` (None: none), given the true state: return the fix the receiver reports."""
        return fix

    def columns(self) -> dict[str, Any]:
        """This effect's own log columns at the last control step (names of its own: see the world's)."""
        return {}
