"""Position inverse kinematics of the arm in the base frame, inside joint limits (reachability checks)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from aeroarm.conventions import Vector
from aeroarm.model.dynamics import ControllerModel

N_RANDOM_STARTS = 8


@dataclass(frozen=True)
class IKSolution:
    q: Vector
    """Joint angles [rad], inside the given bounds."""
    distance_m: float
    """|p_E^B(q) - target| [m] at the closest configuration found."""


def closest_configuration(model: ControllerModel, target: Vector, q_min: Vector, q_max: Vector,
                          starts: list[Vector]) -> IKSolution:
    """The joint angles in [q_min, q_max] (inf for continuous joints) that bring the end effector closest to
    ``target`` (base frame, m).

    Bounded least squares (trust-region reflective) from each of ``starts`` and from a few deterministic
    random starts; the best local solution is returned, so a large distance means "not reachable" with
    high confidence, never the converse.
    """
    zero = np.zeros(model.n_joints)

    def residual(q: Vector) -> Vector:
        return model.arm_kinematics(q, zero)[0] - target

    def jacobian(q: Vector) -> np.ndarray:
        return model.arm_kinematics(q, zero)[1]

    rng = np.random.default_rng(0)  # a fixed search pattern, independent of the scenario seed
    low, high = np.maximum(q_min, -np.pi), np.minimum(q_max, np.pi)  # continuous joints: one turn is enough
    candidates = [np.clip(s, q_min, q_max) for s in starts] + list(rng.uniform(low, high, (N_RANDOM_STARTS, len(q_min))))
    best: IKSolution | None = None
    for q0 in candidates:
        fit = least_squares(residual, q0, jac=jacobian, bounds=(q_min, q_max), xtol=1e-12, ftol=1e-12, gtol=1e-12)
        solution = IKSolution(fit.x, float(np.linalg.norm(fit.fun)))
        if best is None or solution.distance_m < best.distance_m:
            best = solution
        if best.distance_m < 1e-9:
            break
    assert best is not None
    return best
