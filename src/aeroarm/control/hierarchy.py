"""A strict (lexicographic) hierarchy of least-squares levels under hard limits, by a cascade of QPs.

Level 0 is every limit row (equalities A x = b and inequalities G x <= h), hard. Each task level k minimises its
objective f_k(x) = 1/2 x^T H_k x + c_k^T x (the weighted sum of its tasks' least squares) without increasing
the optimal value of any level above it. For a convex least-squares objective the optimal task-space value
L_k x (H_k = L_k^T L_k) is unique, so the points that keep level k optimal are those that keep L_k x, i.e.
x* + ker(L_k) = x* + ker(H_k): the cascade works in the null space Z of the equalities and of every level solved
so far, x = x_k + Z z, and level k's QP is over z (docs/controller.md#task-priorities):

    min 1/2 z^T (Z^T H_k Z) z + (Z^T (H_k x_k + c_k))^T z   s.t.  G Z z <= h - G x_k.

When the level's own optimum there (least norm in z) meets the limits, it is the level's solution and no QP is
solved (most steps of an unsaturated flight); otherwise each level has its own persistent DAQP workspace; DAQP's proximal-point iterations solve the semidefinite level QPs
(quadprog, the cross-check, needs a tiny ``eps``). A level whose null space is empty is already decided by the levels above.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from aeroarm.control.qp import ACTIVE_TOLERANCE, QPProblem, QPSolution, make_solver
from aeroarm.conventions import Matrix, Vector, constant

REGULARISATION = {"daqp": 0.0, "quadprog": 1e-12}
"""eps of each solver, relative to the projected Hessian's largest diagonal entry (and at least 1): DAQP solves the
semidefinite QPs exactly by its proximal-point iterations (DAQP_SETTINGS), quadprog needs them strictly convex."""
DAQP_SETTINGS = {"primal_tol": 1e-10, "eps_prox": 1e-6, "eta_prox": 1e-12}
"""DAQP in the cascade: a tight feasibility tolerance (its default, 1e-6, lets a level give up a little of what it
owes the levels below) and proximal-point iterations run to 1e-12 (each level's projected Hessian is singular)."""
RIDGE = 1e-12
"""The ridge of :func:`level_residuals`' solve, relative to the level's largest weight."""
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


def level_residuals(levels: Sequence[Level], x: Vector) -> Vector:
    """sqrt(2 (f(x) - min f)) of each level's objective, min over all x (no constraint, no level above): the
    weighted norm of its tasks' rows' residual when they can all be met. (c lies in the range of H, a sum of
    J^T W J: min f = -c^T H^+ c / 2, solved with a ridge far below any weight.)"""
    values = [2.0 * float((0.5 * (level.hessian @ x) + level.gradient) @ x - _minimum(level.hessian, level.gradient))
              for level in levels]
    return np.sqrt(np.maximum(values, 0.0))


def _minimum(h: Matrix, c: Vector) -> float:
    """min over x of 1/2 x^T H x + c^T x, c in the range of H (H >= 0): by a Cholesky solve of H + ridge I
    (LAPACK's, directly: the cascade's hot path), by least squares if that fails."""
    ridged = h + RIDGE * max(1.0, float(h.diagonal().max())) * _identity(c.size)
    _, solution, info = lapack.dposv(ridged, c)
    if info != 0:
        solution = np.linalg.lstsq(h, c, rcond=None)[0]
    return -0.5 * float(c @ solution)


@functools.lru_cache(maxsize=8)
def _identity(n: int) -> Matrix:
    """The n x n identity (read-only, shared)."""
    return constant(np.eye(n))


def _eigh(matrix: Matrix) -> tuple[Vector, Matrix]:
    """Eigenvalues (ascending) and eigenvectors of a symmetric matrix: LAPACK's dsyevd directly (numpy's eigh
    costs twice as much on these small matrices), numpy's if it does not converge."""
    values, vectors, info = lapack.dsyevd(matrix)
    return (values, vectors) if info == 0 else np.linalg.eigh(matrix)


class CascadeSolver:
    """Solves a hierarchy level by level (see the module docstring); ``solver`` names the QP solver of each
    level (``daqp``, one persistent workspace per level, or ``quadprog``). ``damping`` > 0 makes each level a
    damped least squares (singularity-robust priorities): its projected Hessian gains ``damping`` times its
    largest eigenvalue on the diagonal, so a direction the level's tasks barely see (a light wrist nearly in the
    null space of the end effector) is not driven at thousands of rad/s^2 to buy a sliver of residual; the null
    space passed down is the undamped one. 0: the exact lexicographic solution."""

    def __init__(self, solver: str = "daqp", damping: float = 0.0) -> None:
        self.name = f"{solver} cascade"
        self.damping = damping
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
        n = x.size
        moves = np.vstack([basis, limits.ineq_matrix @ basis])  # a step z moves x by basis z, G x by rows z
        slack = limits.ineq_vector - limits.ineq_matrix @ x
        tolerance = ACTIVE_TOLERANCE * (1.0 + np.abs(limits.ineq_vector))
        counts: list[tuple[int, int]] = []
        solved = False
        for k, level in enumerate(levels):
            basis, rows = moves[:n], moves[n:]
            if basis.shape[1] == 0:  # decided by the levels above
                counts += [(0, 0)] * (len(levels) - k)
                break
            projected = basis.T @ level.hessian @ basis
            gradient = basis.T @ (level.hessian @ x + level.gradient)
            values, vectors = _eigh(projected)
            scale = max(1.0, float(values[-1]))
            null = values <= NULL_TOLERANCE * scale
            damping = self.damping * scale
            z = (vectors / np.where(null, -np.inf, -(values + damping))) @ (vectors.T @ gradient)  # its own optimum there
            step = moves @ z
            if (step[n:] <= slack).all():  # it meets the limits: no QP to solve
                counts.append((0, int(np.count_nonzero(slack - step[n:] <= tolerance))))
            else:
                problem = QPProblem(projected + (self._epsilon * scale + damping) * np.eye(z.size),
                                    gradient, np.zeros((0, z.size)), np.zeros(0), rows, slack)
                solution = self._solvers[k].solve(problem)
                if not solution.ok:
                    if not solved:
                        return HierarchySolution(QPSolution(None, False, solution.status, solution.iterations,
                                                            (time.perf_counter() - start) * 1e6), ())
                    counts += [(0, 0)] * (len(levels) - k)
                    break  # numerically stuck: keep what the levels above decided
                z = solution.x
                step = moves @ z
                counts.append((solution.iterations, int(np.count_nonzero(problem.active_set(z)))))
            x = x + step[:n]
            slack, solved = _slack(slack - step[n:]), True
            if k + 1 < len(levels):
                moves = moves @ vectors[:, null]
        if not solved and np.any(slack < -tolerance):
            return HierarchySolution(QPSolution(None, False, "the equalities leave no freedom and break the limits", 0,
                                                (time.perf_counter() - start) * 1e6), ())
        results = tuple(LevelResult(float(r), i, a) for r, (i, a) in zip(level_residuals(levels, x), counts))
        return HierarchySolution(QPSolution(x, True, "optimal", sum(i for i, _ in counts),
                                            (time.perf_counter() - start) * 1e6), results)


def _slack(slack: Vector) -> Vector:
    """h - G x_k for the next level: once a level has solved, x_k meets the limits (to the solver's tolerance), so
    what it meets stays met (z = 0 is feasible: no level can fail on a rounding-sized violation)."""
    return np.maximum(slack, 0.0)


def _equality_solution(a: Matrix, b: Vector, n: int) -> tuple[Vector, Matrix]:
    """The least-norm x of A x = b and an orthonormal basis of ker(A) (all of R^n without rows)."""
    if a.shape[0] == 0:
        return np.zeros(n), np.eye(n)
    u, s, vt, info = lapack.dgesdd(a, full_matrices=1)  # LAPACK directly, as in _eigh
    if info != 0:
        u, s, vt = np.linalg.svd(a)
    rank = int(np.count_nonzero(s > NULL_TOLERANCE * max(1.0, float(s[0]))))
    x = vt[:rank].T @ ((u[:, :rank].T @ b) / s[:rank])
    return x, vt[rank:].T
