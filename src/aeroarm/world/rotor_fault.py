"""A rotor that delivers a fraction of its command: thrust (and reaction torque) k F_cmd, k in [0, 1]."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from aeroarm.schema import Count, Flag, Real
from aeroarm.world.window import Window


class RotorFault(Window):
    """From ``t_start`` (until ``t_end``, if given: a recovered rotor) rotor ``rotor`` (1-based, the airframe's
    order) delivers ``efficiency`` times its command; 0 is a lost rotor.

    ``known_to_controller: true`` tells the controller the efficiency at ``t_start`` (fault-aware allocation and
    thrust rows); ``false`` leaves the fault to the feedback."""

    type: Literal["rotor_fault"] = "rotor_fault"
    rotor: Count = Field(ge=1)
    efficiency: Real = Field(ge=0.0, le=1.0)
    known_to_controller: Flag = False
