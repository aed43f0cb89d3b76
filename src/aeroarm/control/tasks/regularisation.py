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

    def __post_init__(self) -> None:
        hessian = np.diag(self.weight)
        hessian.setflags(write=False)
        object.__setattr__(self, "_hessian", hessian)
        object.__setattr__(self, "_velocity_gain", self.weight * self.damping)

    def objective(self, inputs: StepInputs) -> TaskObjective:
        return TaskObjective(self.name, self._hessian, self._velocity_gain * inputs.state.nu, None)
