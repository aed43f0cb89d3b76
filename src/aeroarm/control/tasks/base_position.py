"""Base position task in the world frame: X = p_B, J = [I3 0 0], drift 0 (paper eq. outer_loop_pd)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.acceleration_limit import AccelerationLimit
from aeroarm.control.tasks.rows import SelectorTask, TaskObjective, TaskRows, pd_target
from aeroarm.conventions import BASE_LINEAR, Vector, constant, selector

_ZERO3 = constant(np.zeros(3))
_ZERO1 = constant(np.zeros(1))


@dataclass(frozen=True)
class BasePositionTask(SelectorTask):
    """Gains kp [1/s^2], kv [1/s] and weight per world axis; the target kept within ``limit`` (a maximum tilt
    and a minimum collective thrust, :mod:`~aeroarm.control.tasks.acceleration_limit`)."""

    kp: Vector
    kv: Vector
    weight: Vector
    limit: AccelerationLimit
    along_thrust: bool = False
    """Only the row along the thrust axis b3 (world): b3^T pddot towards b3^T pddot*, weight b3^T W b3, the
    acceleration the collective thrust gives directly (``wbc-hqp``'s base level). Sideways the base moves by
    tilting, which the thrust-direction task owns; three rows in a level of their own would push the base with the
    arm's reaction instead (docs/controller.md#task-priorities)."""
    name: str = "base_position"
    block: ClassVar[slice] = BASE_LINEAR

    def objective(self, inputs: StepInputs) -> TaskObjective:
        return self.rows(inputs).objective() if self.along_thrust else super().objective(inputs)

    def target(self, inputs: StepInputs) -> Vector:
        """pddot*_B [m/s^2], world frame."""
        state, ref = inputs.state, inputs.reference
        return self._target(inputs, ref.base_pos - state.position)

    def _target(self, inputs: StepInputs, error: Vector) -> Vector:
        ref = inputs.reference
        return self.limit.limited(pd_target(ref.base_acc, ref.base_vel, inputs.state.linear_velocity, error,
                                            self.kp, self.kv))

    def rows(self, inputs: StepInputs) -> TaskRows:
        state = inputs.state
        error = inputs.reference.base_pos - state.position
        target = self._target(inputs, error)
        if not self.along_thrust:
            return TaskRows(self.name, selector(state.nu.size, BASE_LINEAR), _ZERO3, target, self.weight, error)
        axis = state.rotation[:, 2]
        jacobian = np.zeros((1, state.nu.size))
        jacobian[0, BASE_LINEAR] = axis
        return TaskRows(self.name, jacobian, _ZERO1, np.array([axis @ target]), np.array([axis @ (self.weight * axis)]),
                        error)
