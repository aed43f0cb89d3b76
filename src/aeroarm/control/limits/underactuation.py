"""Underactuation: no force along the body x and y axes, E R^T S_f u = 0 (paper Section 3.4.1), 2 rows."""

from __future__ import annotations

import numpy as np

from aeroarm.control.limits.wrench import AffineForce
from aeroarm.conventions import Matrix, Vector


def underactuation_equality(force: AffineForce) -> tuple[Matrix, Vector]:
    """(A_eq, b_eq) with A_eq nu_dot = b_eq."""
    selector = np.zeros((2, force.bias.size))
    selector[:, 0:3] = force.rotation.T[0:2]
    a, b = force.rows(selector)
    return a, -b
