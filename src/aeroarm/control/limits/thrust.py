"""Rotor thrust bounds F_min <= Λ1 f_z + Λ2 tau_b <= F_max through Ξ⁻¹ (paper eq. thrust_box), 2 N rows."""

from __future__ import annotations

import numpy as np

from aeroarm.control.limits.wrench import AffineForce, box_rows
from aeroarm.conventions import Matrix, Vector
from aeroarm.robot.allocation import Allocation


def rotor_thrust_map(allocation: Allocation, force: AffineForce) -> Matrix:
    """Ξ⁻¹ P_B: rotor thrusts F = Ξ⁻¹ P_B u."""
    return allocation.inverse @ force.thrust_and_torque_map()


def thrust_rows(allocation: Allocation, force: AffineForce, f_min: float, f_max: float) -> tuple[Matrix, Vector]:
    a, b = force.rows(rotor_thrust_map(allocation, force))
    n = allocation.n_rotors
    return box_rows(a, b, np.full(n, f_min), np.full(n, f_max))
