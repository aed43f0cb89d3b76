"""A task's acceleration rows and its least-squares objective."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.conventions import Matrix, Vector


@dataclass(frozen=True)
class TaskRows:
    """Xddot = jacobian @ nu_dot + drift, target Xddot*, weight diag(W1 block); error = X_d - X."""

    name: str
    jacobian: Matrix
    drift: Vector
    target: Vector
    weight: Vector
    error: Vector

    def objective(self) -> tuple[Matrix, Vector]:
        """(H, c) of 1/2 ||J nu_dot + drift - target||^2_W = 1/2 nu_dot^T H nu_dot + c^T nu_dot + const."""
        weighted = self.weight[:, None] * self.jacobian
        return self.jacobian.T @ weighted, weighted.T @ (self.drift - self.target)


def pd_target(acc_d: Vector, vel_d: Vector, vel: Vector, pos_d: Vector, pos: Vector, kp: Vector, kv: Vector) -> Vector:
    """Xddot* = Xddot_d + Kv (Xdot_d - Xdot) + Kp (X_d - X) (paper eq. outer_loop_pd)."""
    return acc_d + kv * (vel_d - vel) + kp * (pos_d - pos)


def base_selector(nv: int, block: slice) -> Matrix:
    """Rows selecting a 3-block of nu."""
    s = np.zeros((3, nv))
    s[:, block] = np.eye(3)
    return s
