"""Rotor thrust bounds F_min <= Λ1 f_z + Λ2 tau_b + N_Ξ lambda <= F_max through Ξ⁻¹ (paper eq. thrust_box), 2 N
rows; N_Ξ lambda, the null-space part, only with more than four rotors (docs/controller.md#redundant-rotors)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aeroarm.control.limits.wrench import AffineForce, box_rows
from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, Matrix, Vector
from aeroarm.robot.allocation import Allocation

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


def rotor_thrust_map(allocation: Allocation, force: AffineForce) -> Matrix:
    """Ξ⁻¹ P_B: rotor thrusts F = Ξ⁻¹ P_B u. Built by blocks, [Ξ⁻¹ e1 (R e3)^T, Ξ⁻¹ [e2 e3 e4], 0]: P_B's non-zero
    entries are R e3 and an identity, so every entry of the product is one product (the same numbers as the
    matrix product)."""
    inverse = allocation.inverse
    thrust_map = np.zeros((inverse.shape[0], force.bias.size))
    thrust_map[:, BASE_LINEAR] = inverse[:, 0:1] * force.rotation[:, 2]
    thrust_map[:, BASE_ANGULAR] = inverse[:, 1:4]
    return thrust_map


@dataclass(frozen=True)
class ThrustLimit:
    """Every rotor's command inside [thrust_min, thrust_max] [N] of the actuators the step knows (their
    allocation carries the known rotor efficiencies)."""

    name: str = "thrust"
    equality: bool = False
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        actuators = inputs.actuators
        allocation = actuators.allocation
        a, b = inputs.force_rows(inputs.thrust_map, allocation.null_space if inputs.n_redundant else None)
        return box_rows(a, b, actuators.thrust_min, actuators.thrust_max)
