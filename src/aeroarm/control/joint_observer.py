"""A generalised-momentum observer of the external joint torques (docs/controller.md#joint-torque-observer).

The joint rows of the dynamics in the paper's nu, M nu_dot + C nu + G = u + tau_ext, with Mdot = C + C^T, give
the momentum p = M nu the law p_dot = u + C^T nu - G + tau_ext; the residual

    r(t) = K_O (p_J(t) - p_J(0) - integral_0^t (u_J + [C^T nu - G]_J + r) dt)

(the joint rows J only) is a first-order low-pass of the external joint torque with bandwidth K_O [1/s]
(De Luca and Mattone 2003): a push on the arm, a payload, the arm's model errors. It needs no acceleration.
The controller subtracts r from its model bias, so that u = M nu_dot + h - r meets the push with torque instead of
leaving a light wrist to the world (its inertia-scaled gains give it almost none). Only the joints: the base's
rows carry the rotors' unmodelled lag, which an observer would feed back; the integral action keeps the base.
The estimate is bounded by the joint torque limits.
"""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import JOINTS, Vector
from aeroarm.model.dynamics import ModelTerms


class JointTorqueObserver:
    """State: the first momentum, the running integral and the last estimate [N m]; ``gain`` K_O [1/s], ``dt`` the
    control period [s], ``torque_limit`` the joints' torque limits [N m]."""

    def __init__(self, gain: float, dt: float, torque_limit: Vector) -> None:
        self.gain = gain
        self.dt = dt
        self.torque_limit = torque_limit
        self.estimate: Vector = np.zeros_like(torque_limit)
        self._momentum_0: Vector | None = None
        self._integral: Vector = np.zeros_like(torque_limit)
        self._last_rate: Vector | None = None

    def reset(self) -> None:
        """Start again at the next step (at start or on a controller switch)."""
        self.estimate = np.zeros_like(self.torque_limit)
        self._momentum_0, self._last_rate = None, None
        self._integral = np.zeros_like(self.torque_limit)

    def update(self, nu: Vector, terms: ModelTerms) -> Vector:
        """The estimate at this step's state (velocities ``nu``, model ``terms``), from the momentum and the
        torques of the steps before (:meth:`record`)."""
        momentum = (terms.mass @ nu)[JOINTS]
        if self._momentum_0 is None:
            self._momentum_0 = momentum
        elif self._last_rate is not None:
            self._integral = self._integral + self.dt * (self._last_rate + self.estimate)
            raw = self.gain * (momentum - self._momentum_0 - self._integral)
            self.estimate = np.clip(raw, -self.torque_limit, self.torque_limit)
        return self.estimate

    def record(self, nu: Vector, terms: ModelTerms, joint_torques: Vector) -> None:
        """The momentum rate this step's command gives without the external torque: u_J + [C^T nu - G]_J."""
        self._last_rate = joint_torques + (terms.coriolis.T @ nu - terms.gravity)[JOINTS]
