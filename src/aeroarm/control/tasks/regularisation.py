"""Regularisation ||nu_dot + lambda nu||^2_W2 (paper eq. joints_qp): a velocity damper
(docs/controller.md#the-regulariser-is-a-velocity-damper)."""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import Matrix, Vector


def regularisation_objective(nu: Vector, weight: Vector, damping: Vector) -> tuple[Matrix, Vector]:
    """(H, c) = (W2, W2 lambda nu) for diagonal W2 and lambda."""
    return np.diag(weight), weight * damping * nu
