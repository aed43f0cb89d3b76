"""A rotor that delivers a fraction of its command: thrust (and reaction torque) k F_cmd, k in [0, 1]."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from aeroarm.robot.description import RobotDescription
from aeroarm.schema import Count, Flag, Real
from aeroarm.world.effect import Effect, EffectContext, Told
from aeroarm.world.entry import Entry

if TYPE_CHECKING:
    from aeroarm.world.plant_access import PlantAccess


class RotorFault(Entry):
    """From ``t_start`` (until ``t_end``, if given: a recovered rotor) rotor ``rotor`` (1-based, the airframe's
    order) delivers ``efficiency`` times its command; 0 is a lost rotor.

    ``known_to_controller: true`` tells the controller the efficiency at ``t_start`` (fault-aware allocation and
    thrust rows); ``false`` leaves the fault to the feedback."""

    type: Literal["rotor_fault"] = "rotor_fault"
    rotor: Count = Field(ge=1)
    efficiency: Real = Field(ge=0.0, le=1.0)
    known_to_controller: Flag = False

    def check(self, where: str, truth: RobotDescription) -> None:
        n = len(truth.airframe.rotors)
        if self.rotor > n:
            raise ValueError(f"{where}.rotor: rotor {self.rotor} does not exist; the robot has {n} rotors (1..{n})")

    def conflict(self, other: Entry) -> str | None:
        if isinstance(other, RotorFault) and other.rotor == self.rotor:
            return f"a fault of the same rotor {self.rotor} (one efficiency at a time)"
        return super().conflict(other)

    def effect(self, context: EffectContext) -> Effect:
        return RotorFaultEffect(self)


class RotorFaultEffect(Effect):
    """The actuator gain of the faulty rotor over the window; told to the controller when known."""

    on_plant = True

    def __init__(self, entry: RotorFault) -> None:
        self.entry = entry

    def act(self, plant: PlantAccess, t: float) -> None:
        if self.entry.active(t):
            plant.set_rotor_efficiency(self.entry.rotor - 1, self.entry.efficiency)

    def tell(self, t: float, told: Told) -> None:
        if self.entry.known_to_controller and self.entry.active(t):
            told.efficiencies[self.entry.rotor - 1] = self.entry.efficiency
