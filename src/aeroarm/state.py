"""The state exchanged between plant, estimators and controller, in the paper's convention."""

from __future__ import annotations

import math
from dataclasses import dataclass

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, JOINTS, Matrix, Vector


@dataclass(frozen=True)
class RobotState:
    """Base position p_B [m] (world ENU), attitude R (base FLU to world), nu = [pdot_B (world, m/s);
    omega_B (base, rad/s); qdot (rad/s)] and joint angles q [rad]."""

    position: Vector
    rotation: Matrix
    nu: Vector
    q: Vector

    @property
    def n_joints(self) -> int:
        return int(self.q.shape[0])

    @property
    def linear_velocity(self) -> Vector:
        """pdot_B in the world frame [m/s]."""
        return self.nu[BASE_LINEAR]

    @property
    def angular_velocity(self) -> Vector:
        """omega_B in the base frame [rad/s]."""
        return self.nu[BASE_ANGULAR]

    @property
    def dq(self) -> Vector:
        return self.nu[JOINTS]

    def is_finite(self) -> bool:
        """No NaN or infinity anywhere (the sum of squares of a physical state never overflows)."""
        r = self.rotation.ravel()
        return math.isfinite(self.position.dot(self.position) + r.dot(r) + self.nu.dot(self.nu) + self.q.dot(self.q))
