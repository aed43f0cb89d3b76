"""Position inverse kinematics of the arm in the base frame, inside joint limits (reachability checks).

One local solver, a bounded Levenberg-Marquardt on 1/2 |p_E^B(q) - target|^2: the step
dq = J_f^T (J_f J_f^T + mu^2 I)^-1 (target - p) uses only the joints not pushed against a bound by the descent
direction J^T (target - p), is clipped to the bounds, and is accepted when it reduces the error (mu shrinks) or
retried with a larger mu. It ends at the target or at a point where no free joint can bring it closer: a local
minimum of the distance inside the bounds. :func:`continue_configuration` runs it from one start (following a
path in small steps); :func:`closest_configuration` from several.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.conventions import Vector
from aeroarm.model.dynamics import ControllerModel

N_RANDOM_STARTS = 8
EXACT_M = 1e-9
"""A configuration this close to its target [m] ends the search."""


@dataclass(frozen=True)
class IKSolution:
    q: Vector
    """Joint angles [rad], inside the given bounds."""
    distance_m: float
    """|p_E^B(q) - target| [m] at the closest configuration found."""


def continue_configuration(model: ControllerModel, target: Vector, q_start: Vector, q_min: Vector, q_max: Vector,
                           max_iterations: int = 100) -> IKSolution:
    """The bounded Levenberg-Marquardt of the module from ``q_start`` (clipped to [q_min, q_max], inf for
    continuous joints); ``target`` in the base frame [m]."""
    zero = np.zeros(model.n_joints)
    q = np.clip(q_start, q_min, q_max)
    position, jacobian, _ = model.arm_kinematics(q, zero)
    error = target - position
    distance = float(np.linalg.norm(error))
    damping = 1e-3
    for _ in range(max_iterations):
        if distance <= EXACT_M or damping > 1e2:
            break
        descent = jacobian.T @ error
        blocked = ((q <= q_min) & (descent < 0.0)) | ((q >= q_max) & (descent > 0.0))
        free = jacobian * ~blocked
        step = free.T @ np.linalg.solve(free @ free.T + damping**2 * np.eye(3), error)
        candidate = np.clip(q + step, q_min, q_max)
        position, candidate_jacobian, _ = model.arm_kinematics(candidate, zero)
        candidate_error = target - position
        candidate_distance = float(np.linalg.norm(candidate_error))
        if candidate_distance < distance:
            if distance - candidate_distance < 1e-12 * max(distance, 1.0):  # no more progress
                q, distance = candidate, candidate_distance
                break
            q, jacobian, error, distance = candidate, candidate_jacobian, candidate_error, candidate_distance
            damping = max(damping / 3.0, 1e-6)
        else:
            damping *= 10.0
    return IKSolution(q, distance)


def closest_configuration(model: ControllerModel, target: Vector, q_min: Vector, q_max: Vector,
                          starts: list[Vector]) -> IKSolution:
    """The joint angles in [q_min, q_max] (inf for continuous joints) that bring the end effector closest to
    ``target`` (base frame, m): the local solver from each of ``starts``, then from ``N_RANDOM_STARTS``
    deterministic random starts, stopping at the first exact one. A large distance means "not reachable" with
    high confidence, never the converse."""
    rng = np.random.default_rng(0)  # a fixed search pattern, independent of the scenario seed
    low, high = np.maximum(q_min, -np.pi), np.minimum(q_max, np.pi)  # continuous joints: one turn is enough
    candidates = [*starts, *rng.uniform(low, high, (N_RANDOM_STARTS, len(q_min)))]
    best: IKSolution | None = None
    for q0 in candidates:
        solution = continue_configuration(model, target, q0, q_min, q_max)
        if best is None or solution.distance_m < best.distance_m:
            best = solution
        if best.distance_m <= EXACT_M:
            break
    assert best is not None
    return best
