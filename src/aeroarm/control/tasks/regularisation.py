"""Regularisation ||nu_dot + lambda nu||^2_W2 (paper eq. joints_qp): a velocity damper
(docs/controller.md#the-regulariser-is-a-velocity-damper): (H, c) = (W2, W2 lambda nu)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import TaskObjective
from aeroarm.conventions import Vector


@dataclass(frozen=True)
class RegularisationTask:
    """Diagonal W2 (``weight``) and lambda (``damping``, 1/s), one entry per coordinate of nu."""

    weight: Vector
    damping: Vector
    name: str = "regularisation"

    def objective(self, inputs: StepInputs) -> TaskObjective:
        return TaskObjective(self.name, np.diag(self.weight), self.weight * self.damping * inputs.state.nu, None)
