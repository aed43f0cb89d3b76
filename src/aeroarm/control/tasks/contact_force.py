"""The contact force task (docs/controller.md#contact): in contact, the normal component of the force the surface
applies to the tool, n . f_c, towards the force target, and its tangential part towards zero (the friction rows
bound it; the weight only picks the least tangential force among the solutions). Rows over x = [nu_dot; lambda;
f_c]; an empty objective in free motion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.contact import tangent_basis
from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import TaskObjective, TaskRows


@dataclass(frozen=True)
class ContactForceTask:
    """Weights [1/N^2] of the normal force error and of the tangential force."""

    weight: float
    tangential_weight: float
    name: str = "contact_force"

    def objective(self, inputs: StepInputs) -> TaskObjective:
        contact = inputs.contact
        if contact is None:
            return TaskObjective(self.name, np.zeros((0, 0)), np.zeros(0), None)
        offset = inputs.contact_offset
        jacobian = np.zeros((3, offset + 3))
        jacobian[0, offset:] = contact.normal
        jacobian[1:, offset:] = tangent_basis(contact.normal)
        target = np.array([contact.force, 0.0, 0.0])
        weight = np.array([self.weight, self.tangential_weight, self.tangential_weight])
        rows = TaskRows(self.name, jacobian, np.zeros(3), target, weight, np.zeros(3))
        return rows.objective()._replace(error=None)  # the planned force is logged after the solve
