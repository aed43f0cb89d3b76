"""A generalised-momentum observer of the external joint torques (docs/controller.md#joint-torque-observer).

The joint rows of the dynamics in the paper's nu, M nu_dot + C nu + G = u + tau_ext, with Mdot = C + C^T, give
the momentum p = M nu the law p_dot = u + C^T nu - G + tau_ext; the residual

    r(t) = K_O (p_J(t) - p_J(0) - integral_0^t (u_J + [C^T nu - G]_J + r) dt)

(the joint rows J only) is a first-order low-pass of the external joint torque with bandwidth K_O [1/s]
(De Luca and Mattone 2003): a push on the arm, a payload, the arm's model errors. It needs no acceleration.
Only the joints: the base's rows carry the rotors' unmodelled lag, which an observer would feed back; the integral
action keeps the base. The estimate is bounded by the joint torque limits. Read as a force at the tool
(:meth:`JointTorqueObserver.generalised_force`), it implies the push on the base too; the controller subtracts that
generalised force from its model bias, so that u = M nu_dot + h - tau_ext meets the push with torque instead of
leaving a light wrist to the world (its inertia-scaled gains give it almost none), and knows the moment the push puts
on the vehicle.
"""

from __future__ import annotations

import math

import numpy as np

from aeroarm.conventions import JOINTS, Matrix, Vector
from aeroarm.model.dynamics import ModelTerms


FIT_DAMPING: float = 1e-4
"""[m^2] damping of the end-effector force fit (keeps it bounded where the arm's Jacobian loses rank)."""


class JointTorqueObserver:
    """State: the first momentum, the running integral, the last estimate [N m] and the tool force's steady part [N];
    ``gain`` K_O [1/s], ``dt`` the control period [s], ``torque_limit`` the joints' torque limits [N m], ``washout_s``
    the time constant [s] of the steady part left to the integral action."""

    def __init__(self, gain: float, dt: float, torque_limit: Vector, washout_s: float = 1.0) -> None:
        self.gain = gain
        self.dt = dt
        self.torque_limit = torque_limit
        self.estimate: Vector = np.zeros_like(torque_limit)
        self._momentum_0: Vector | None = None
        self._integral: Vector = np.zeros_like(torque_limit)
        self._last_rate: Vector | None = None
        self._washout = 1.0 - math.exp(-dt / washout_s)
        self.tool_force: Vector = np.zeros(3)
        """The estimate read as a force at the end-effector point [N], base frame."""
        self._steady_force: Vector = np.zeros(3)

    def reset(self) -> None:
        """Start again at the next step (at start or on a controller switch)."""
        self.estimate = np.zeros_like(self.torque_limit)
        self._momentum_0, self._last_rate = None, None
        self._integral = np.zeros_like(self.torque_limit)
        self.tool_force, self._steady_force = np.zeros(3), np.zeros(3)

    def update(self, nu: Vector, terms: ModelTerms) -> Vector:
        """The estimate at this step's state (velocities ``nu``, model ``terms``), from the momentum and the
        torques of the steps before (:meth:`record`); also its reading as a force at the tool
        (:meth:`generalised_force`)."""
        momentum = (terms.mass @ nu)[JOINTS]
        if self._momentum_0 is None:
            self._momentum_0 = momentum
        elif self._last_rate is not None:
            self._integral = self._integral + self.dt * (self._last_rate + self.estimate)
            raw = self.gain * (momentum - self._momentum_0 - self._integral)
            self.estimate = np.clip(raw, -self.torque_limit, self.torque_limit)
        jac = terms.ee_jacobian_base
        self.tool_force = np.linalg.solve(jac @ jac.T + FIT_DAMPING * np.eye(3), jac @ self.estimate)
        self._steady_force = self._steady_force + self._washout * (self.tool_force - self._steady_force)
        return self.estimate

    def generalised_force(self, terms: ModelTerms, rotation: Matrix) -> Vector:
        """The external generalised force [world force, N; base-frame torque, N m; joint torques, N m] the last
        estimate implies when it is a force at the end-effector point (``terms`` of that step, ``rotation`` base to
        world): ``tool_force`` f (base frame) fits J_E^T f = tau_ext in damped least squares; the base gets R f' and
        p_E x f', f' = f less its steady part (a first-order low-pass of f, ``washout_s``: the base's steady forces
        are the integral action's); the joints get the whole estimate."""
        f = self.tool_force - self._steady_force
        return np.concatenate([rotation @ f, np.cross(terms.ee_position_base, f), self.estimate])

    def record(self, nu: Vector, terms: ModelTerms, joint_torques: Vector) -> None:
        """The momentum rate this step's command gives without the external torque: u_J + [C^T nu - G]_J."""
        self._last_rate = joint_torques + (terms.coriolis.T @ nu - terms.gravity)[JOINTS]
