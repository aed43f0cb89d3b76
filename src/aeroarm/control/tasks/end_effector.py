"""End-effector position in the base frame: X = p_E^B, J = [0 0 J_E^B], drift Jdot_E^B qdot (paper eq. joints_qp)."""

from __future__ import annotations

import numpy as np

from aeroarm.control.tasks.rows import TaskRows, pd_target
from aeroarm.conventions import Vector
from aeroarm.model.dynamics import ModelTerms
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


def end_effector_task(
    state: RobotState, terms: ModelTerms, ref: TaskSample, kp: Vector, kv: Vector, weight: Vector
) -> TaskRows:
    jacobian = np.zeros((3, state.nu.size))
    jacobian[:, 6:] = terms.ee_jacobian_base
    velocity = terms.ee_jacobian_base @ state.dq
    target = pd_target(ref.ee_acc, ref.ee_vel, velocity, ref.ee_pos, terms.ee_position_base, kp, kv)
    return TaskRows("end_effector", jacobian, terms.ee_drift_base, target, weight, ref.ee_pos - terms.ee_position_base)
