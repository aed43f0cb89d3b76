"""Underactuation: no force along the body x and y axes, E R^T S_f u = 0 (paper Section 3.4.1), 2 rows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aeroarm.conventions import BASE_LINEAR, Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


@dataclass(frozen=True)
class UnderactuationLimit:
    """The rotors push along body z only: the equality rows every multirotor controller here keeps."""

    name: str = "underactuation"
    equality: bool = True
    relaxable: bool = False

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        force = inputs.force
        select = np.zeros((2, force.bias.size))
        select[:, BASE_LINEAR] = force.rotation.T[0:2]
        a, b = inputs.force_rows(select)
        return a, -b
