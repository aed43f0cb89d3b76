"""The tool's contact with a surface as the whole-body QP sees it (docs/controller.md#contact).

In contact the QP's decision vector gains the contact force f_c (3 entries, world frame: the force the surface applies
to the tool) after nu_dot and the null-space thrusts, and the dynamics it commands become

    M nu_dot + h = u + J_c^T f_c,   u = M nu_dot + h - J_c^T f_c,

J_c the world-frame linear Jacobian of the tool point in the paper's nu: every row on u (underactuation, rotor
thrusts, joint torques) and the command applied use that u. The tool point's world acceleration is
``J_c nu_dot + drift``:

    J_c = [I, -R S(p), R J_E^B],   drift = R (omega x (omega x p) + 2 omega x J_E^B qdot + Jdot_E^B qdot),

p = p_E^B the tool point in the base frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, JOINTS, Matrix, Vector, skew
from aeroarm.model.dynamics import ModelTerms
from aeroarm.state import RobotState


class ContactSample(NamedTuple):
    """What the controller is told of one control step in contact: the surface's unit ``normal`` (world, out of the
    surface towards the robot), the normal force to apply ``force`` [N] (f_c . normal, after force feedback), the
    friction coefficient it assumes ``friction`` and the least normal force ``min_force`` [N] it keeps."""

    normal: Vector
    force: float
    friction: float
    min_force: float


def tool_jacobian(state: RobotState, terms: ModelTerms) -> tuple[Matrix, Vector]:
    """(J_c, drift): the tool point's world acceleration is ``J_c @ nu_dot + drift`` [m/s^2] (module docstring)."""
    r, p = state.rotation, terms.ee_position_base
    jacobian = np.zeros((3, state.nu.size))
    jacobian[:, BASE_LINEAR] = np.eye(3)
    jacobian[:, BASE_ANGULAR] = -r @ skew(p)
    jacobian[:, JOINTS] = r @ terms.ee_jacobian_base
    omega = state.angular_velocity
    relative = terms.ee_jacobian_base @ state.dq
    drift = r @ (np.cross(omega, np.cross(omega, p)) + 2.0 * np.cross(omega, relative) + terms.ee_drift_base)
    return jacobian, drift


def tangent_basis(normal: Vector) -> Matrix:
    """Two unit tangents (rows, world) orthogonal to ``normal`` and to each other."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    first = np.cross(helper, normal)
    first /= np.linalg.norm(first)
    return np.array([first, np.cross(normal, first)])


class ForceFeedback:
    """The normal force target from the measured one (docs/controller.md#contact): feedforward plus a PI on the
    error, ``f* = f_d + kp (f_d - f_m) + ki integral (f_d - f_m) dt`` [N], the integral bounded to +-``limit`` [N].
    The feedforward alone is exact on an exact model; the integral removes what model errors, the surface's
    compliance and the sensor's bias leave; the proportional part shortens the transient."""

    def __init__(self, kp: float, ki: float, dt: float, limit: float) -> None:
        self.kp, self.ki, self.dt, self.limit = kp, ki, dt, limit
        self.integral = 0.0

    def target(self, desired: float, measured: float) -> float:
        """f* [N] for the desired and the measured normal force [N] of this step."""
        error = desired - measured
        self.integral = min(max(self.integral + self.ki * error * self.dt, -self.limit), self.limit)
        return desired + self.kp * error + self.integral

