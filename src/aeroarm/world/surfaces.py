"""Surfaces the robot can touch: planes and boxes fixed in the world (docs/disturbances.md#surfaces).

A scenario's ``surfaces`` list places each one by its centre ``position`` [m, world ENU] and orientation ``rpy``
[rad] (roll, pitch, yaw about the world axes, as a URDF origin), with half-sizes ``size`` [m] (a plane is
infinite for contact; its x and y half-sizes only bound what is drawn), a Coulomb friction coefficient and
MuJoCo's contact softness: ``solref`` (time constant [s], damping ratio) and ``solimp`` (the impedance curve).
Only the robot's tool tip may touch them: any other robot shape in contact with a surface (a rotor strike) ends
the run ``failed`` with the shape, the surface and the time.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from aeroarm.conventions import rpy_to_matrix
from aeroarm.schema import PositiveVec3, Real

SURFACE_SOLREF: tuple[float, float] = (0.005, 1.0)
"""Default contact softness: a 5 ms time constant, critically damped (MuJoCo's own default, 20 ms, lets a 3 N push
sink millimetres; keep the time constant at least twice the physics step or contacts jitter)."""
SURFACE_SOLIMP: tuple[float, float, float, float, float] = (0.9, 0.95, 0.001, 0.5, 2.0)
"""MuJoCo's default impedance curve (d0, d_width, width [m], midpoint, power)."""


class Surface(BaseModel):
    """One plane or box fixed in the world; frames and units as in the module docstring."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["plane", "box"]
    position: tuple[Real, Real, Real]
    rpy: tuple[Real, Real, Real] = (0.0, 0.0, 0.0)
    size: PositiveVec3 = (1.0, 1.0, 0.05)
    friction: Real = Field(0.5, ge=0.0, le=5.0)
    """Coulomb coefficient mu of the tool sliding on it (the robot's shapes have none of their own)."""
    solref: tuple[Real, Real] = SURFACE_SOLREF
    solimp: tuple[Real, Real, Real, Real, Real] = SURFACE_SOLIMP

    def normal_towards(self, point: tuple[float, float, float]) -> tuple[float, float, float]:
        """The unit normal (world) of the face that looks at ``point`` [m, world]: a plane's +z axis, or the box
        face axis closest to the direction from its centre to the point."""
        rotation = rpy_to_matrix(self.rpy)
        if self.type == "plane":
            return tuple(float(v) for v in rotation[:, 2])
        direction = rotation.T @ (np.asarray(point, dtype=float) - np.asarray(self.position, dtype=float))
        axis = int(np.argmax(np.abs(direction) / np.asarray(self.size)))
        return tuple(float(v) for v in np.sign(direction[axis]) * rotation[:, axis])

    @field_validator("solref")
    @classmethod
    def _positive_solref(cls, value: tuple[float, float]) -> tuple[float, float]:
        if value[0] <= 0.0 or value[1] <= 0.0:
            raise ValueError("time constant [s] and damping ratio must be positive")
        return value

    @field_validator("solimp")
    @classmethod
    def _impedance(cls, value: tuple[float, ...]) -> tuple[float, ...]:
        d0, d_width, width, midpoint, power = value
        if not (0.0 < d0 < 1.0 and 0.0 < d_width < 1.0 and width > 0.0 and 0.0 < midpoint < 1.0 and power >= 1.0):
            raise ValueError("expected 0 < d0, d_width < 1, width > 0 [m], 0 < midpoint < 1, power >= 1")
        return value
