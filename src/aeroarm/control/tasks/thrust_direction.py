"""Thrust-direction task X_t = R e3 (world) aligned with X_t,d (paper eqs. desired_thrust_dir, thrust_dir_pd).

Xdot_t = R S(omega) e3 = -R S(e3) omega, so J = [0 -R S(e3) 0] and drift R S(omega)^2 e3. (Products with e3 and
S(e3), which pick columns, are taken as those columns: the same numbers.)

With ``integral_tilt`` the integral's world force (L s)_lin joins the desired base force, X_t,d ∝ pddot* + g e3 +
(L s)_lin / m (m = M[0, 0], the whole robot's mass): the integral can then tilt the thrust against a horizontal
disturbance (wind, a push) it otherwise cannot reach through the underactuation (docs/controller.md#integral-tilt).
In contact the planned contact force f_c = f* n leaves it likewise, X_t,d ∝ pddot* + g e3 - f* n / m: pressing on a
wall sideways needs the tilt tan(theta) = f* / (m g) (docs/controller.md#contact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.base_position import BasePositionTask
from aeroarm.control.tasks.rows import RowTask, TaskRows
from aeroarm.conventions import BASE_LINEAR, E3, GRAVITY, Vector, skew
from aeroarm.errors import SimulationError


_GRAVITY_E3 = GRAVITY * E3


def desired_thrust_direction(base_acc_target: Vector, min_norm: float) -> Vector:
    """X_t,d = (pddot*_B + g e3)/||.|| (m_B cancels). Raises when ||pddot* + g e3|| < min_norm [m/s^2]:
    the commanded base acceleration is (near) free fall and defines no thrust direction."""
    a = base_acc_target + _GRAVITY_E3
    norm = math.sqrt(a.dot(a))
    if not norm >= min_norm:
        raise SimulationError(
            f"desired thrust direction undefined: ||pddot* + g e3|| = {norm:.3g} m/s^2 < {min_norm} "
            f"(commanded base acceleration {np.round(base_acc_target, 3).tolist()} m/s^2)"
        )
    return a / norm


@dataclass(frozen=True)
class ThrustDirectionTask(RowTask):
    """X_t = R e3 towards X_t,d of the base task's target; gains lambda_p [1/s^2], lambda_v [1/s], weight per
    world axis; ``min_norm`` [m/s^2] as in :func:`desired_thrust_direction`."""

    base: BasePositionTask
    lambda_p: Vector
    lambda_v: Vector
    weight: Vector
    min_norm: float
    integral_tilt: bool = False
    name: str = "thrust_direction"

    def rows(self, inputs: StepInputs) -> TaskRows:
        target = self.base.target(inputs)
        if self.integral_tilt:
            target = self.base.limit.limited(target + inputs.integral_force[BASE_LINEAR] / inputs.terms.mass[0, 0])
        if inputs.contact is not None:  # the thrust also holds the planned contact force: m pddot = T + f_c - m g
            contact = inputs.contact
            target = self.base.limit.limited(target - contact.force * contact.normal / inputs.terms.mass[0, 0])
        direction_d = desired_thrust_direction(target, self.min_norm)
        state = inputs.state
        r = state.rotation
        x_t = r[:, 2]  # R e3; the columns below are products with e3 and S(e3) taken exactly
        jacobian = np.zeros((3, state.nu.size))
        jacobian[:, 3] = -r[:, 1]  # -R S(e3) = [-R e2, R e1, 0]
        jacobian[:, 4] = r[:, 0]
        s_w = skew(state.angular_velocity)
        r_s_w = r @ s_w
        x_t_dot = r_s_w[:, 2]
        error = direction_d - x_t
        target = -self.lambda_v * x_t_dot + self.lambda_p * error
        return TaskRows(self.name, jacobian, (r_s_w @ s_w)[:, 2], target, self.weight, error)
