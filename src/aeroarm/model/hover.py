"""The static hover command: what balances gravity at rest."""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, JOINTS, Vector
from aeroarm.model.dynamics import ControllerModel
from aeroarm.robot.allocation import Allocation
from aeroarm.state import RobotState


def static_hover_command(model: ControllerModel, state: RobotState) -> tuple[Vector, Vector]:
    """Rotor thrusts [N] and joint torques [N m] that balance the model's G at rest (u = G) at ``state``'s
    configuration (its velocities are ignored)."""
    gravity = model.evaluate(state).gravity
    f_z = float((state.rotation.T @ gravity[BASE_LINEAR])[2])
    thrusts = Allocation(model.description.airframe).thrusts(np.concatenate([[f_z], gravity[BASE_ANGULAR]]))
    return thrusts, gravity[JOINTS].copy()
