"""Passivity-based integral action (paper eqs. passivity_L, passivity_dynamics;
docs/controller.md#passivity-based-integral).

s = nu_r - nu with nu_r integrated from the QP's nu_dot_r (after the command is computed); the command uses
h = C nu + G + L s with L = C + K, K = a M + b I, so u = M nu_dot_r + C nu_r + G + K s. Anti-windup: the
integral force L s is bounded per coordinate by a fraction of the actuator authority by scaling s (which
keeps s^T K s >= 0, so the term stays dissipative), and nu_r is reset to nu + s_saturated.
"""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import Matrix, Vector


class IntegralAction:
    """The reference velocity nu_r (the integral state) and its saturation."""

    def __init__(self, mass_gain: float, identity_gain: float, force_limit: Vector) -> None:
        self.mass_gain = mass_gain
        self.identity_gain = identity_gain
        self.force_limit = force_limit
        self.reference_velocity: Vector | None = None
        self.saturated = False
        self._identity_term = np.zeros((0, 0))  # b I, built at the first step's size

    def reset(self, nu: Vector) -> None:
        """nu_r := nu (at start or on a controller switch only)."""
        self.reference_velocity = nu.copy()

    def release_along(self, nu: Vector, mass: Matrix, constraint: Matrix) -> None:
        """Remove the velocity error along constrained directions (rows J of ``constraint`` over nu: the tool point's
        velocity in contact), dynamically consistent: nu_r -= M^-1 J^T (J M^-1 J^T)^-1 J (nu_r - nu). Along them
        motion cannot correct an error, so an integral there would only press on the surface with a force the force
        loop does not know; after the removal a M s has no share in the constraint force (docs/controller.md#contact).
        """
        if self.reference_velocity is None:
            self.reset(nu)
        through = np.linalg.solve(mass, constraint.T)  # M^-1 J^T (M symmetric)
        error = constraint @ (self.reference_velocity - nu)
        self.reference_velocity = self.reference_velocity - through @ np.linalg.solve(constraint @ through, error)

    def force(self, nu: Vector, mass: Matrix, coriolis: Matrix) -> tuple[Vector, Vector]:
        """(s, L s) at the current state, with s saturated so that |L s| <= force_limit."""
        if self.reference_velocity is None:
            self.reset(nu)
        s = self.reference_velocity - nu
        if self._identity_term.shape[0] != nu.size:
            self._identity_term = self.identity_gain * np.eye(nu.size)
        gain = coriolis + self.mass_gain * mass + self._identity_term
        force = gain @ s
        ratio = float((np.abs(force) / self.force_limit).max())
        self.saturated = ratio > 1.0
        if self.saturated:
            s = s / ratio
            force = force / ratio
            self.reference_velocity = nu + s
        return s, force

    def integrate(self, nu_dot_r: Vector, dt: float) -> None:
        """nu_r <- nu_r + dt nu_dot_r (after the command is computed)."""
        self.reference_velocity = self.reference_velocity + dt * nu_dot_r
