"""End-effector position in the base frame: X = p_E^B, J = [0 0 J_E^B], drift Jdot_E^B qdot (paper eq. joints_qp).
In contact it has no objective: the contact rows move the tool (docs/controller.md#contact)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import RowTask, TaskObjective, TaskRows, pd_target
from aeroarm.conventions import JOINTS, Vector


@dataclass(frozen=True)
class EndEffectorTask(RowTask):
    """Gains kp [1/s^2], kv [1/s] and weight per base-frame axis."""

    kp: Vector
    kv: Vector
    weight: Vector
    name: str = "end_effector"

    def objective(self, inputs: StepInputs) -> TaskObjective:
        if inputs.contact is not None:  # the contact rows move the tool (held on the surface, or along its path)
            return TaskObjective(self.name, np.zeros((0, 0)), np.zeros(0),
                                 inputs.reference.ee_pos - inputs.terms.ee_position_base)
        return self.rows(inputs).objective()

    def rows(self, inputs: StepInputs) -> TaskRows:
        state, terms, ref = inputs.state, inputs.terms, inputs.reference
        jacobian = np.zeros((3, state.nu.size))
        jacobian[:, JOINTS] = terms.ee_jacobian_base
        velocity = terms.ee_jacobian_base @ state.dq
        error = ref.ee_pos - terms.ee_position_base
        target = pd_target(ref.ee_acc, ref.ee_vel, velocity, error, self.kp, self.kv)
        return TaskRows(self.name, jacobian, terms.ee_drift_base, target, self.weight, error)
