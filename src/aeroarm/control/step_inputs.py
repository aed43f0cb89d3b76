"""What the tasks and limits of the whole-body controller see at one control step."""

from __future__ import annotations

from dataclasses import dataclass

from aeroarm.control.limits.wrench import AffineForce
from aeroarm.model.dynamics import ModelTerms
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


@dataclass(frozen=True)
class StepInputs:
    """The state the controller acts on (true or estimated), the model terms there, the generalised force as an
    affine function of nu_dot (u = M nu_dot + h, h = C nu + G + L s, the one the command applies) and the
    reference sample. Frames and units as in :mod:`aeroarm.conventions`."""

    state: RobotState
    terms: ModelTerms
    force: AffineForce
    reference: TaskSample
