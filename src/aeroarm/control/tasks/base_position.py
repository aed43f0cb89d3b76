"""Base position task in the world frame: X = p_B, J = [I3 0 0], drift 0 (paper eq. outer_loop_pd)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import RowTask, TaskRows, pd_target
from aeroarm.conventions import BASE_LINEAR, Vector, selector


@dataclass(frozen=True)
class BasePositionTask(RowTask):
    """Gains kp [1/s^2], kv [1/s] and weight per world axis."""

    kp: Vector
    kv: Vector
    weight: Vector
    name: str = "base_position"

    def target(self, inputs: StepInputs) -> Vector:
        """pddot*_B [m/s^2], world frame."""
        state, ref = inputs.state, inputs.reference
        return pd_target(ref.base_acc, ref.base_vel, state.linear_velocity, ref.base_pos, state.position,
                         self.kp, self.kv)

    def rows(self, inputs: StepInputs) -> TaskRows:
        state = inputs.state
        return TaskRows(self.name, selector(state.nu.size, BASE_LINEAR), np.zeros(3), self.target(inputs),
                        self.weight, inputs.reference.base_pos - state.position)
