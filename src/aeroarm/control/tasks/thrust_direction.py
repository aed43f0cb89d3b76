"""Thrust-direction task X_t = R e3 (world) aligned with X_t,d (paper eqs. desired_thrust_dir, thrust_dir_pd).

Xdot_t = R S(omega) e3 = -R S(e3) omega, so J = [0 -R S(e3) 0] and drift R S(omega)^2 e3.
"""

from __future__ import annotations

import numpy as np

from aeroarm.control.tasks.rows import TaskRows
from aeroarm.conventions import E3, GRAVITY, Vector, skew
from aeroarm.errors import SimulationError
from aeroarm.state import RobotState


def desired_thrust_direction(base_acc_target: Vector, min_norm: float) -> Vector:
    """X_t,d = (pddot*_B + g e3)/||.|| (m_B cancels). Raises when ||pddot* + g e3|| < min_norm [m/s^2]:
    the commanded base acceleration is (near) free fall and defines no thrust direction."""
    a = base_acc_target + GRAVITY * E3
    norm = float(np.linalg.norm(a))
    if not norm >= min_norm:
        raise SimulationError(
            f"desired thrust direction undefined: ||pddot* + g e3|| = {norm:.3g} m/s^2 < {min_norm} "
            f"(commanded base acceleration {np.round(base_acc_target, 3).tolist()} m/s^2)"
        )
    return a / norm


def thrust_direction_task(
    state: RobotState, direction_d: Vector, lambda_p: Vector, lambda_v: Vector, weight: Vector
) -> TaskRows:
    r = state.rotation
    omega = state.angular_velocity
    x_t = r @ E3
    jacobian = np.zeros((3, state.nu.size))
    jacobian[:, 3:6] = -r @ skew(E3)
    s_w = skew(omega)
    x_t_dot = r @ s_w @ E3
    target = -lambda_v * x_t_dot + lambda_p * (direction_d - x_t)
    return TaskRows("thrust_direction", jacobian, r @ s_w @ s_w @ E3, target, weight, direction_d - x_t)
