"""A payload grasped by the end effector: a rigid mass attached to the end-effector link over the window."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from aeroarm.schema import Flag, Real, Vec3
from aeroarm.world.effect import Effect, EffectContext, Told
from aeroarm.world.entry import Entry

if TYPE_CHECKING:
    from aeroarm.world.plant_access import PlantAccess


MAX_OFFSET_M = 1.0
"""The farthest a held payload's centre of mass may be from the end-effector frame [m]."""


class Payload(Entry):
    """``mass`` [kg] with its centre of mass at ``offset`` [m] and principal moments ``inertia`` [kg m^2] about it
    (end-effector link frame; zero: a point mass; the centre of mass within ``MAX_OFFSET_M`` of the end-effector
    frame: a payload held by the gripper), attached at ``t_start`` and released at ``t_end`` if given.
    Unknown to the controller unless ``known_to_controller`` (then its model gains the payload at ``t_start``)."""

    type: Literal["payload"] = "payload"
    exclusive = ("payload", "one payload at a time (the gripper holds one)")
    mass: Real = Field(gt=0.0, le=1e3)
    offset: Vec3 = (0.0, 0.0, 0.0)
    inertia: Vec3 = (0.0, 0.0, 0.0)
    known_to_controller: Flag = False

    @field_validator("offset")
    @classmethod
    def _held(cls, offset: tuple[float, float, float]) -> tuple[float, float, float]:
        if math.hypot(*offset) > MAX_OFFSET_M:
            raise ValueError(f"{list(offset)} m is {math.hypot(*offset):.3g} m from the end-effector frame; a held "
                             f"payload's centre of mass is at most {MAX_OFFSET_M:g} m from it")
        return offset

    @model_validator(mode="after")
    def _physical_inertia(self):
        i = sorted(self.inertia)
        if i[0] < 0.0 or i[0] + i[1] < i[2]:
            raise ValueError(f"inertia {list(self.inertia)} must be non-negative principal moments satisfying the "
                             "triangle inequality")
        return self

    def effect(self, context: EffectContext) -> Effect:
        return PayloadEffect(self)


class PayloadEffect(Effect):
    """The payload body's mass, centre of mass and inertia over the window; told to the controller when
    known."""

    on_plant = True
    plant_features = frozenset({"payload"})

    def __init__(self, entry: Payload) -> None:
        self.entry = entry
        self.held = (float(entry.mass), np.array(entry.offset, dtype=float), np.array(entry.inertia, dtype=float))

    def act(self, plant: PlantAccess, t: float) -> None:
        if self.entry.active(t):
            plant.hold_payload(*self.held)

    def tell(self, t: float, told: Told) -> None:
        if self.entry.known_to_controller and self.entry.active(t):
            told.payload = self.held
