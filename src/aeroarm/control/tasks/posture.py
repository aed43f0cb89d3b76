"""Optional weak posture task for the arm's null space: qddot -> kp (q_0 - q) - kv qdot."""

from __future__ import annotations

import numpy as np

from aeroarm.conventions import Matrix, Vector


def posture_objective(
    q: Vector, dq: Vector, q_posture: Vector, kp: float, kv: float, weight: float
) -> tuple[Matrix, Vector]:
    n = q.size
    h = np.zeros((6 + n, 6 + n))
    h[6:, 6:] = weight * np.eye(n)
    c = np.zeros(6 + n)
    c[6:] = -weight * (kp * (q_posture - q) - kv * dq)
    return h, c
