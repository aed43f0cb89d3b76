"""Base position task in the world frame: X = p_B, J = [I3 0 0], drift 0 (paper eq. outer_loop_pd)."""

from __future__ import annotations

import numpy as np

from aeroarm.control.tasks.rows import TaskRows, base_selector, pd_target
from aeroarm.conventions import Vector
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


def base_position_task(state: RobotState, ref: TaskSample, kp: Vector, kv: Vector, weight: Vector) -> TaskRows:
    target = pd_target(ref.base_acc, ref.base_vel, state.linear_velocity, ref.base_pos, state.position, kp, kv)
    return TaskRows(
        name="base_position",
        jacobian=base_selector(state.nu.size, slice(0, 3)),
        drift=np.zeros(3),
        target=target,
        weight=weight,
        error=ref.base_pos - state.position,
    )
