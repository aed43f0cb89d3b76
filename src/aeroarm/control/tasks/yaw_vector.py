"""Yaw task X_psi = R^T e1 (base frame): Xdot = S(X) omega, J = [0 S(X) 0], drift S(omega)^2 X (paper eq. joints_qp).

The paper's proportional term Kp (X_psi,d - X_psi) pulls the base about z with a strength that goes as the sine of
the yaw error: it vanishes at an error of pi (X_psi,d = -X_psi, parallel to X_psi, outside the range of S(X)),
where the vehicle would never turn. Beyond ``MAX_PULL_RAD`` (pi/2, where the pull is largest) the desired vector
in that term is therefore rotated about z back to ``MAX_PULL_RAD`` from X_psi: the same law for errors up to
pi/2, the largest pull beyond, and at exactly pi a turn in a fixed direction (towards negative yaw).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import RowTask, TaskRows, pd_target
from aeroarm.conventions import BASE_ANGULAR, Vector, rot_z, skew

MAX_PULL_RAD = 0.5 * np.pi


def pulled_target(x: Vector, x_d: Vector) -> Vector:
    """X_psi,d, or X_psi,d rotated about z to ``MAX_PULL_RAD`` from X_psi when the angle between their horizontal
    parts is larger (the signed angle from X_psi to X_psi,d about z, which is minus the yaw error; -pi counts
    as +pi)."""
    (x0, x1, _), (d0, d1, _) = x.tolist(), x_d.tolist()
    angle = float(np.arctan2(x0 * d1 - x1 * d0, x0 * d0 + x1 * d1))
    if abs(angle) <= MAX_PULL_RAD:
        return x_d
    angle = np.pi if angle == -np.pi else angle
    return rot_z(np.copysign(MAX_PULL_RAD, angle) - angle) @ x_d


@dataclass(frozen=True)
class YawVectorTask(RowTask):
    """Gains kp [1/s^2], kv [1/s] and weight per base-frame axis of X_psi."""

    kp: Vector
    kv: Vector
    weight: Vector
    name: str = "yaw_vector"

    def rows(self, inputs: StepInputs) -> TaskRows:
        state, ref = inputs.state, inputs.reference
        x = state.rotation[0]  # R^T e1
        s_x = skew(x)
        omega = state.angular_velocity
        jacobian = np.zeros((3, state.nu.size))
        jacobian[:, BASE_ANGULAR] = s_x
        s_w = skew(omega)
        x_d = pulled_target(x, ref.x_psi)
        error = x_d - x
        target = pd_target(ref.x_psi_ddot, ref.x_psi_dot, s_x @ omega, error, self.kp, self.kv)
        return TaskRows(self.name, jacobian, s_w @ s_w @ x, target, self.weight, error)
