"""Base position task in the world frame: X = p_B, J = [I3 0 0], drift 0 (paper eq. outer_loop_pd)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import SelectorTask, TaskRows, pd_target
from aeroarm.conventions import BASE_LINEAR, Vector, constant, selector

_ZERO3 = constant(np.zeros(3))
_ZERO3.setflags(write=False)


@dataclass(frozen=True)
class BasePositionTask(SelectorTask):
    """Gains kp [1/s^2], kv [1/s] and weight per world axis."""

    kp: Vector
    kv: Vector
    weight: Vector
    name: str = "base_position"
    block: ClassVar[slice] = BASE_LINEAR

    def target(self, inputs: StepInputs) -> Vector:
        """pddot*_B [m/s^2], world frame."""
        state, ref = inputs.state, inputs.reference
        return self._target(inputs, ref.base_pos - state.position)

    def _target(self, inputs: StepInputs, error: Vector) -> Vector:
        ref = inputs.reference
        return pd_target(ref.base_acc, ref.base_vel, inputs.state.linear_velocity, error, self.kp, self.kv)

    def rows(self, inputs: StepInputs) -> TaskRows:
        state = inputs.state
        error = inputs.reference.base_pos - state.position
        return TaskRows(self.name, selector(state.nu.size, BASE_LINEAR), _ZERO3, self._target(inputs, error),
                        self.weight, error)
