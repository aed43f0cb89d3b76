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

    Bounded least squares (trust-region reflective) from each of ``starts`` and from
    ``N_RANDOM_STARTS`` deterministic random starts, stopping at the first exact one; the best local solution is returned, so a large distance means "not reachable" with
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


def continue_configuration(model: ControllerModel, target: Vector, q_start: Vector, q_min: Vector, q_max: Vector,
                           tolerance_m: float = 1e-7, max_iterations: int = 30) -> IKSolution:
    """Local IK from ``q_start`` (a solution for a nearby target): damped least-squares Newton steps
    dq = J^T (J J^T + mu^2 I)^-1 (target - p) on the joints not pushed against a bound, clipped to
    [q_min, q_max]; stops once |p - target| <= tolerance_m. For following a path in small steps; it can stall
    where the joints that are free cannot reach, so check ``distance_m``."""
    zero = np.zeros(model.n_joints)
    q = np.clip(q_start, q_min, q_max)
    damping = 1e-6 * np.eye(3)
    for _ in range(max_iterations):
        position, jacobian, _ = model.arm_kinematics(q, zero)
        error = target - position
        if np.linalg.norm(error) <= tolerance_m:
            break
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + damping, error)
        blocked = ((q <= q_min) & (step < 0.0)) | ((q >= q_max) & (step > 0.0))
        if blocked.any():  # re-solve with the blocked joints held at their bounds
            free = jacobian * ~blocked
            step = free.T @ np.linalg.solve(free @ free.T + damping, error)
        q = np.clip(q + step, q_min, q_max)
    return IKSolution(q, float(np.linalg.norm(model.arm_kinematics(q, zero)[0] - target)))

