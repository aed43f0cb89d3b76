"""The tool on the surface (docs/controller.md#contact): in contact, an equality on the tool point's normal
acceleration, n . (J_c nu_dot + drift) = -k_d n . v_c (its normal velocity damped out: the tool stays on the surface
while the force task sets how hard it presses); friction-pyramid rows |t_i . f_c| <= mu (1 - margin) n . f_c for two
tangents t_i; and the least normal force n . f_c >= f_min. In free motion no equality and five empty inequality
rows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aeroarm.control.contact import tangent_basis
from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


@dataclass(frozen=True)
class ContactLimit:
    """The tool's normal acceleration in contact; ``normal_damping`` k_d [1/s]."""

    normal_damping: float
    name: str = "contact"
    equality: bool = True
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        contact = inputs.contact
        if contact is None:
            return np.zeros((0, inputs.state.nu.size)), np.zeros(0)
        jacobian, drift = inputs.tool
        return jacobian, -self.normal_damping * (jacobian @ inputs.state.nu) - drift


@dataclass(frozen=True)
class FrictionLimit:
    """The friction pyramid inside ``1 - margin`` of the assumed coefficient, and the least normal force."""

    margin: float
    name: str = "friction"
    equality: bool = False
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        contact = inputs.contact
        if contact is None:  # five rows always (the log's active-row mask keeps its width): 0 <= 1
            return np.zeros((5, inputs.state.nu.size)), np.ones(5)
        n, tangents = contact.normal, tangent_basis(contact.normal)
        mu = contact.friction * (1.0 - self.margin)
        offset = inputs.contact_offset
        rows = np.zeros((5, offset + 3))
        rows[0:2, offset:] = tangents - mu * n
        rows[2:4, offset:] = -tangents - mu * n
        rows[4, offset:] = -n
        return rows, np.array([0.0, 0.0, 0.0, 0.0, -contact.min_force])
