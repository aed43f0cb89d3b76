"""Yaw task X_psi = R^T e1 (base frame): Xdot = S(X) omega, J = [0 S(X) 0], drift S(omega)^2 X (paper eq. joints_qp)."""

from __future__ import annotations

import numpy as np

from aeroarm.control.tasks.rows import TaskRows, pd_target
from aeroarm.conventions import E1, Vector, skew
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


def yaw_vector_task(state: RobotState, ref: TaskSample, kp: Vector, kv: Vector, weight: Vector) -> TaskRows:
    x = state.rotation.T @ E1
    s_x = skew(x)
    omega = state.angular_velocity
    jacobian = np.zeros((3, state.nu.size))
    jacobian[:, 3:6] = s_x
    s_w = skew(omega)
    target = pd_target(ref.x_psi_ddot, ref.x_psi_dot, s_x @ omega, ref.x_psi, x, kp, kv)
    return TaskRows("yaw_vector", jacobian, s_w @ s_w @ x, target, weight, ref.x_psi - x)
