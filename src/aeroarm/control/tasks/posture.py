"""Optional weak posture task for the arm's null space: X = q, J = [0 0 I], qddot* = kp (q_0 - q) - kv qdot."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import SelectorTask, TaskRows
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

    def rows(self, inputs: StepInputs) -> TaskRows:
        state = inputs.state
        n = state.q.size
        target = self.kp * (self.q_posture - state.q) - self.kv * state.dq
        return TaskRows(self.name, selector(state.nu.size, JOINTS), np.zeros(n), target, np.full(n, self.weight),
                        self.q_posture - state.q)
