"""End-effector position in the base frame: X = p_E^B, J = [0 0 J_E^B], drift Jdot_E^B qdot (paper eq. joints_qp)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import RowTask, TaskRows, pd_target
from aeroarm.conventions import JOINTS, Vector


@dataclass(frozen=True)
class EndEffectorTask(RowTask):
    """Gains kp [1/s^2], kv [1/s] and weight per base-frame axis."""

    kp: Vector
    kv: Vector
    weight: Vector
    name: str = "end_effector"

    def rows(self, inputs: StepInputs) -> TaskRows:
        state, terms, ref = inputs.state, inputs.terms, inputs.reference
        jacobian = np.zeros((3, state.nu.size))
        jacobian[:, JOINTS] = terms.ee_jacobian_base
        velocity = terms.ee_jacobian_base @ state.dq
        error = ref.ee_pos - terms.ee_position_base
        target = pd_target(ref.ee_acc, ref.ee_vel, velocity, error, self.kp, self.kv)
        return TaskRows(self.name, jacobian, terms.ee_drift_base, target, self.weight, error)
