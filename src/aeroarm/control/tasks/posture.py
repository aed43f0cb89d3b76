"""Optional weak posture task for the arm's null space: X = q, J = [0 0 I], qddot* = kp (q_0 - q) - kv qdot.

In contact its rows are projected on the null space of the end-effector Jacobian J_E^B (N = I - J_E^B+ J_E^B): with
the tool held on a surface, an arm motion that moves the tool relative to the base moves the base, which is the base
and thrust-direction tasks' to decide, not the posture's (docs/controller.md#contact)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import SelectorTask, TaskObjective, TaskRows
from aeroarm.conventions import JOINTS, Vector, selector


@dataclass(frozen=True)
class PostureTask(SelectorTask):
    """Towards the posture ``q_posture`` [rad] with kp [1/s^2], kv [1/s] and one weight for every joint."""

    q_posture: Vector
    kp: float
    kv: float
    weight: float
    name: str = "posture"
    block: ClassVar[slice] = JOINTS

    def objective(self, inputs: StepInputs) -> TaskObjective:
        if inputs.contact is None:
            return super().objective(inputs)
        rows = self.rows(inputs)
        jacobian = inputs.terms.ee_jacobian_base
        free = np.eye(jacobian.shape[1]) - np.linalg.pinv(jacobian) @ jacobian
        projected = np.zeros_like(rows.jacobian)
        projected[:, JOINTS] = free
        return rows._replace(jacobian=projected, target=free @ rows.target).objective()

    def rows(self, inputs: StepInputs) -> TaskRows:
        state = inputs.state
        n = state.q.size
        target = self.kp * (self.q_posture - state.q) - self.kv * state.dq
        return TaskRows(self.name, selector(state.nu.size, JOINTS), np.zeros(n), target, np.full(n, self.weight),
                        self.q_posture - state.q)
