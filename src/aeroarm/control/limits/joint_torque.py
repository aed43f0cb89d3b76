"""Joint torque bounds -tau_max <= S_M u <= tau_max (docs/controller.md#joint-torque-rows), 2 n rows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from aeroarm.control.limits.wrench import box_rows
from aeroarm.conventions import JOINTS, Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


@dataclass(frozen=True)
class JointTorqueLimit:
    """|joint torque| <= torque_max [N m], per joint."""

    torque_max: Vector
    name: str = "joint_torque"
    equality: bool = False
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        a, b = inputs.force_rows(JOINTS)  # S_M u = M[JOINTS] nu_dot + h[JOINTS] (- J_c^T[JOINTS] f_c in contact)
        return box_rows(a, b, -self.torque_max, self.torque_max)
