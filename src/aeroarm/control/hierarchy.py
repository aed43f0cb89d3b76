"""A strict (lexicographic) hierarchy of least-squares levels under hard limits, by a cascade of QPs.

Level 0 is every limit row (equalities A x = b and inequalities G x <= h), hard. Each task level k minimises its
objective f_k(x) = 1/2 x^T H_k x + c_k^T x (the weighted sum of its tasks' least squares) without increasing
the optimal value of any level above it. For a convex least-squares objective the optimal task-space value
L_k x (H_k = L_k^T L_k) is unique, so the points that keep level k optimal are those that keep L_k x, i.e.
x* + ker(L_k) = x* + ker(H_k): the cascade works in the null space Z of the equalities and of every level solved
so far, x = x_k + Z z, and level k's QP is over z (docs/controller.md#task-priorities):

    min 1/2 z^T (Z^T H_k Z) z + (Z^T (H_k x_k + c_k))^T z   s.t.  G Z z <= h - G x_k.

Each level has its own persistent DAQP workspace; DAQP's proximal-point iterations solve the semidefinite level QPs
(quadprog, the cross-check, needs a tiny ``eps``). A level whose null space is empty is already decided by the levels above.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from aeroarm.control.qp import QPProblem, QPSolution, make_solver
from aeroarm.conventions import Matrix, Vector

REGULARISATION = {"daqp": 0.0, "quadprog": 1e-12}
"""eps of each solver, relative to the projected Hessian's largest diagonal entry (and at least 1): DAQP solves the
semidefinite QPs exactly by its proximal-point iterations (DAQP_SETTINGS), quadprog needs them strictly convex."""
DAQP_SETTINGS = {"primal_tol": 1e-10, "eps_prox": 1e-6, "eta_prox": 1e-12}
"""DAQP in the cascade: a tight feasibility tolerance (its default, 1e-6, lets a level give up a little of what it
owes the levels below) and proximal-point iterations run to 1e-12 (each level's projected Hessian is singular)."""
NULL_TOLERANCE = 1e-9
"""An eigenvalue of a projected Hessian below this times its largest (and at least 1) spans the null space left."""


class Level(NamedTuple):
    """One priority level: its tasks' names and the sum of their objectives (H, c)."""

    names: tuple[str, ...]
    hessian: Matrix
    gradient: Vector


class LevelResult(NamedTuple):
    """What a level's QP did: its tasks' weighted residual norm at the solution (sqrt of twice the objective
    above its unconstrained minimum), the solver's iterations and the inequality rows active at its solution."""

    residual: float
    iterations: int
    active: int


class HierarchySolution(NamedTuple):
    solution: QPSolution
    levels: tuple[LevelResult, ...]


def level_residual(level: Level, x: Vector) -> float:
    """sqrt(2 (f(x) - min f)) of a level's objective over all x (no constraint): the weighted norm of its tasks'
    rows' residual when they can all be met."""
    h, c = level.hessian, level.gradient
    minimum = -0.5 * float(c @ np.linalg.lstsq(h, c, rcond=None)[0])
    value = 0.5 * float(x @ h @ x) + float(c @ x)
    return float(np.sqrt(max(0.0, 2.0 * (value - minimum))))


class CascadeSolver:
    """Solves a hierarchy level by level (see the module docstring); ``solver`` names the QP solver of each
    level (``daqp``, one persistent workspace per level, or ``quadprog``)."""

    def __init__(self, solver: str = "daqp") -> None:
        self.name = f"{solver} cascade"
        self._solver_name = solver
        self._epsilon = REGULARISATION[solver]
        self._solvers: list = []

    def solve(self, limits: QPProblem, levels: Sequence[Level]) -> HierarchySolution:
        """The lexicographic solution of ``levels`` under the rows of ``limits`` (its objective is not used);
        ``ok`` False when the limits cannot be met together (the first level's QP fails)."""
        start = time.perf_counter()
        while len(self._solvers) < len(levels):
            self._solvers.append(make_solver(self._solver_name, DAQP_SETTINGS))
        x, basis = _equality_solution(limits.eq_matrix, limits.eq_vector, limits.hessian.shape[0])
        g, h = limits.ineq_matrix, limits.ineq_vector
        results: list[LevelResult] = []
        iterations, solved = 0, False
        for k, level in enumerate(levels):
            if basis.shape[1] == 0:  # decided by the levels above
                results.append(LevelResult(level_residual(level, x), 0, 0))
                continue
            projected = basis.T @ level.hessian @ basis
            scale = max(1.0, float(np.max(np.diag(projected))))
            problem = QPProblem(projected + self._epsilon * scale * np.eye(basis.shape[1]),
                                basis.T @ (level.hessian @ x + level.gradient), np.zeros((0, basis.shape[1])),
                                np.zeros(0), g @ basis, _slack(h - g @ x, solved))
            solution = self._solvers[k].solve(problem)
            if not solution.ok:
                if not solved:
                    return HierarchySolution(QPSolution(None, False, solution.status, iterations + solution.iterations,
                                                        (time.perf_counter() - start) * 1e6), tuple(results))
                results += [LevelResult(level_residual(rest, x), 0, 0) for rest in levels[k:]]
                break  # numerically stuck: keep what the levels above decided
            x = x + basis @ solution.x
            iterations, solved = iterations + solution.iterations, True
            results.append(LevelResult(level_residual(level, x), solution.iterations,
                                       int(np.count_nonzero(problem.active_set(solution.x)))))
            values, vectors = np.linalg.eigh(projected)
            basis = basis @ vectors[:, values <= NULL_TOLERANCE * max(1.0, float(values[-1]))]
        return HierarchySolution(QPSolution(x, True, "optimal", iterations, (time.perf_counter() - start) * 1e6),
                                 tuple(results))


def _slack(slack: Vector, solved: bool) -> Vector:
    """h - G x_k for the next level: once a level has solved, x_k meets the limits (to the solver's tolerance), so
    what it meets stays met (z = 0 is feasible: no level can fail on a rounding-sized violation)."""
    return np.maximum(slack, 0.0) if solved else slack


def _equality_solution(a: Matrix, b: Vector, n: int) -> tuple[Vector, Matrix]:
    """The least-norm x of A x = b and an orthonormal basis of ker(A) (all of R^n without rows)."""
    if a.shape[0] == 0:
        return np.zeros(n), np.eye(n)
    u, s, vt = np.linalg.svd(a)
    rank = int(np.count_nonzero(s > NULL_TOLERANCE * max(1.0, float(s[0]))))
    x = vt[:rank].T @ ((u[:, :rank].T @ b) / s[:rank])
    return x, vt[rank:].T
