"""Rotor thrust bounds F_min <= Λ1 f_z + Λ2 tau_b <= F_max through Ξ⁻¹ (paper eq. thrust_box), 2 N rows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aeroarm.control.limits.wrench import AffineForce, box_rows
from aeroarm.conventions import Matrix, Vector
from aeroarm.robot.allocation import Allocation

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


def rotor_thrust_map(allocation: Allocation, force: AffineForce) -> Matrix:
    """Ξ⁻¹ P_B: rotor thrusts F = Ξ⁻¹ P_B u."""
    return allocation.inverse @ force.thrust_and_torque_map()


@dataclass(frozen=True)
class ThrustLimit:
    """Every rotor's thrust inside [thrust_min, thrust_max] [N]."""

    allocation: Allocation
    thrust_min: float
    thrust_max: float
    name: str = "thrust"
    equality: bool = False
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        a, b = inputs.force.rows(rotor_thrust_map(self.allocation, inputs.force))
        n = self.allocation.n_rotors
        return box_rows(a, b, np.full(n, self.thrust_min), np.full(n, self.thrust_max))
