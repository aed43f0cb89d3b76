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
    """Ξ diag(k) (4 x N) with rotor efficiencies k (1 nominal, 0 lost: :meth:`with_efficiencies`), its
    Moore-Penrose pseudo-inverse (the inverse when N = 4) and an orthonormal basis of its null space (N x (N - 4):
    the thrust changes that leave [f_z; tau_b] unchanged, empty for N = 4)."""

    def __init__(self, airframe: Airframe, efficiencies: Vector | None = None) -> None:
        c = airframe.yaw_moment_coefficient
        self.airframe = airframe
        self.matrix: Matrix = np.array(
            [[1.0, r.position[1], -r.position[0], -r.spin * c] for r in airframe.rotors]
        ).T
        self.efficiencies: Vector = np.ones(len(airframe.rotors))
        if efficiencies is not None:
            self.efficiencies = np.asarray(efficiencies, dtype=float)
            self.matrix = self.matrix * self.efficiencies
        _, singular_values, v_t = np.linalg.svd(self.matrix)
        if singular_values[-1] < 1e-9 * max(singular_values[0], 1.0):
            lost = "" if efficiencies is None else f" with rotor efficiencies {np.round(self.efficiencies, 3).tolist()}"
            raise ValueError(
                f"the allocation matrix is singular{lost} (rotor positions and spins cannot produce "
                "independent thrust, roll, pitch and yaw)"
            )
        self.inverse: Matrix = np.linalg.pinv(self.matrix)
        self.null_space: Matrix = v_t[4:].T
        self.n_rotors = len(airframe.rotors)

    def with_efficiencies(self, efficiencies: Vector) -> Allocation:
        """The allocation of the same rotors delivering ``efficiencies`` of their commands (ValueError when they
        can no longer produce independent thrust, roll, pitch and yaw)."""
        return Allocation(self.airframe, efficiencies)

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
        """Rotor thrusts [N] realising [f_z; tau_b] (exactly when N = 4), of least norm."""
        return self.inverse @ np.asarray(thrust_and_torque, dtype=float)


def rotor_wrench_by_cross_products(airframe: Airframe, thrusts: Vector) -> tuple[Vector, Vector]:
    """Independent check of Ξ: total force and torque (base frame) as Σ F_i e3 and Σ r_i × F_i e3 − s_i c F_i e3."""
    force = np.zeros(3)
    torque = np.zeros(3)
    for rotor, f in zip(airframe.rotors, thrusts):
        force += f * E3
        torque += np.cross(rotor.position, f * E3) - rotor.spin * airframe.yaw_moment_coefficient * f * E3
    return force, torque


def hover_thrusts(
    allocation_matrix: Matrix,
    wrench: Vector,
    thrust_min: float,
    thrust_max: float,
    efficiencies: Vector | None = None,
) -> Vector | None:
    """Rotor commands F [N] in [thrust_min, thrust_max] of least ||F||² with Ξ diag(k) F = ``wrench``
    [f_z; tau_b] [N; N m] (a QP solved by DAQP), or None when there is none or Ξ diag(k) has rank < 4.

    ``efficiencies`` k: thrust delivered per unit command (1 nominal, the default; 0 a lost rotor, whose command
    comes out at ``thrust_min`` and delivers nothing). To ask for a control margin around hover (static
    hoverability, Michieletto et al., IEEE T-RO 2018: the wrench inside the reachable set, not on its boundary),
    pass the limits shrunk by it.
    """
    n = allocation_matrix.shape[1]
    k = np.ones(n) if efficiencies is None else np.asarray(efficiencies, dtype=float)
    effective = allocation_matrix * k
    if np.linalg.matrix_rank(effective) < 4:  # thrust, roll, pitch and yaw no longer independent
        return None
    wrench = np.asarray(wrench, dtype=float)
    sense = np.concatenate([np.zeros(n, dtype=np.int32), np.full(wrench.size, 5, dtype=np.int32)])  # 5: equality
    import daqp  # here: describing a robot imports no solver

    thrusts, _, exitflag, _ = daqp.solve(
        np.eye(n),
        np.zeros(n),
        effective,
        np.concatenate([np.full(n, thrust_max), wrench]),
        np.concatenate([np.full(n, thrust_min), wrench]),
        sense,
    )
    return np.asarray(thrusts) if exitflag == 1 else None
