"""An external push: a force and torque on the base or at the end effector over the window."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from aeroarm.schema import Vec3
from aeroarm.world.effect import Effect, EffectContext
from aeroarm.world.entry import Entry

if TYPE_CHECKING:
    from aeroarm.world.plant_access import PlantAccess


class Push(Entry):
    """``force`` [N] and ``torque`` [N m] (world frame) applied at the base origin or at the end-effector point
    (``target``), held constant over the window."""

    type: Literal["push"] = "push"
    target: Literal["base", "end_effector"] = "base"
    force: Vec3 = (0.0, 0.0, 0.0)
    torque: Vec3 = (0.0, 0.0, 0.0)

    def effect(self, context: EffectContext) -> Effect:
        return PushEffect(self)


class PushEffect(Effect):
    """The entry's force and torque over its window, at the base origin or the end-effector point."""

    on_plant = True

    def __init__(self, entry: Push) -> None:
        self.entry = entry
        self.force, self.torque = np.array(entry.force, dtype=float), np.array(entry.torque, dtype=float)

    def act(self, plant: PlantAccess, t: float) -> None:
        if not self.entry.active(t):
            return
        if self.entry.target == "base":
            plant.add_wrench(plant.base, self.force, self.torque)
        else:
            plant.add_wrench(plant.end_effector, self.force, self.torque, at="end_effector")
