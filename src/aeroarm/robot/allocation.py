"""Rotor allocation Ξ: rotor thrusts F to collective thrust and body torques (docs/robot.md#rotors-and-allocation,
paper eq. 9).

[f_z; tau_x; tau_y; tau_z] = Ξ F, columns [1; y_i; -x_i; -s_i c] for a rotor at (x_i, y_i, z_i) in the base
frame (FLU) with spin s_i (+1 CCW seen from above) and yaw-moment coefficient c [m]. Thrust acts along +z_B;
the rotor's reaction (drag) torque on the body is -s_i c F_i e3.
"""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import E3, Matrix, Vector
from aeroarm.robot.description import Airframe


class Allocation:
    """Ξ (4 x N) and its inverse (N = 4) or Moore-Penrose pseudo-inverse (N > 4)."""

    def __init__(self, airframe: Airframe) -> None:
        c = airframe.yaw_moment_coefficient
        self.matrix: Matrix = np.array(
            [[1.0, r.position[1], -r.position[0], -r.spin * c] for r in airframe.rotors]
        ).T
        singular_values = np.linalg.svd(self.matrix, compute_uv=False)
        if singular_values[-1] < 1e-9 * max(singular_values[0], 1.0):
            raise ValueError(
                "the allocation matrix is singular (rotor positions and spins cannot produce "
                "independent thrust, roll, pitch and yaw)"
            )
        self.inverse: Matrix = np.linalg.pinv(self.matrix)
        self.n_rotors = len(airframe.rotors)

    @property
    def thrust_column(self) -> Vector:
        """Λ1 = Ξ⁻¹[:, 0] (paper eq. thrust_box)."""
        return self.inverse[:, 0]

    @property
    def torque_columns(self) -> Matrix:
        """Λ2 = Ξ⁻¹[:, 1:4] (paper eq. thrust_box)."""
        return self.inverse[:, 1:4]

    def wrench(self, thrusts: Vector) -> Vector:
        """[f_z; tau_b] [N; N m] of rotor thrusts [N]."""
        return self.matrix @ np.asarray(thrusts, dtype=float)

    def thrusts(self, thrust_and_torque: Vector) -> Vector:
        """Rotor thrusts [N] realising [f_z; tau_b] (exactly when N = 4)."""
        return self.inverse @ np.asarray(thrust_and_torque, dtype=float)


def rotor_wrench_by_cross_products(airframe: Airframe, thrusts: Vector) -> tuple[Vector, Vector]:
    """Independent check of Ξ: total force and torque (base frame) as Σ F_i e3 and Σ r_i × F_i e3 − s_i c F_i e3."""
    force = np.zeros(3)
    torque = np.zeros(3)
    for rotor, f in zip(airframe.rotors, thrusts):
        force += f * E3
        torque += np.cross(rotor.position, f * E3) - rotor.spin * airframe.yaw_moment_coefficient * f * E3
    return force, torque
