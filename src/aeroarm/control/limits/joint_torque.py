"""Joint torque bounds -tau_max <= S_M u <= tau_max (docs/controller.md#joint-torque-rows), 2 n rows."""

from __future__ import annotations

import numpy as np

from aeroarm.control.limits.wrench import AffineForce, box_rows
from aeroarm.conventions import Matrix, Vector


def joint_torque_rows(force: AffineForce, torque_max: Vector) -> tuple[Matrix, Vector]:
    n = torque_max.size
    selector = np.zeros((n, force.bias.size))
    selector[:, 6:] = np.eye(n)
    a, b = force.rows(selector)
    return box_rows(a, b, -torque_max, torque_max)
