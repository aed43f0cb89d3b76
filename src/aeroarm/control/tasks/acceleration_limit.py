"""The base's commanded acceleration kept within a maximum tilt and above a minimum collective thrust, as flight
stacks do (docs/controller.md#acceleration-limit): a bump or a large error then lets the position error grow
instead of asking the base to fall (no thrust direction) or to flip.

With f = pddot* + g e3 the specific force asked of the rotors (world frame, m/s^2), vertical first: f_z is kept at
least ``min_thrust_share`` g, then the horizontal part is scaled down to at most f_z tan(``max_tilt_rad``). What
the rotors' range allows is left to the QP's thrust rows, which know each rotor. An acceleration inside the limits
is returned as it is (the same array: nothing changes where they do not bind).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroarm.conventions import GRAVITY, Vector


@dataclass(frozen=True)
class AccelerationLimit:
    """``max_tilt_rad`` [rad] of the thrust from vertical and ``min_thrust_share`` of the weight (at least
    share g upward specific force: the thrust direction stays defined)."""

    max_tilt_rad: float
    min_thrust_share: float

    def limited(self, acceleration: Vector) -> Vector:
        """``acceleration`` [m/s^2, world] within the limits."""
        f_z = float(acceleration[2]) + GRAVITY
        lateral = math.hypot(float(acceleration[0]), float(acceleration[1]))
        f_z_limited = max(f_z, self.min_thrust_share * GRAVITY)
        lateral_max = f_z_limited * math.tan(self.max_tilt_rad)
        if f_z_limited == f_z and lateral <= lateral_max:
            return acceleration
        scale = lateral_max / lateral if lateral > lateral_max else 1.0
        return np.array([scale * acceleration[0], scale * acceleration[1], f_z_limited - GRAVITY])
