"""The strict hierarchy against independent references: on random feasible stacks (random task rows, weights,
limits, levels) every level's optimal residual equals that of the cascade solved with another QP solver
(quadprog) to 1e-7 and that of another formulation (all of x, the levels above held by equality constraints,
scipy's SLSQP) to SLSQP's accuracy, and no feasible point improves a level without worsening one above it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from aeroarm.control.hierarchy import CascadeSolver, Level, level_residuals
from aeroarm.control.qp import QPProblem

TOLERANCE = 1e-7


def random_stack(seed: int) -> tuple[QPProblem, list[Level]]:
    """Limits (two equalities, inequalities that x = 0 meets) and four levels of weighted least-squares rows whose
    targets the limits keep out of reach."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(7, 12))
    a_eq = rng.standard_normal((2, n))
    g = rng.standard_normal((int(rng.integers(4, 10)), n))
    h = rng.uniform(0.2, 1.5, g.shape[0])
    levels = []
    for rows in rng.integers(1, 5, size=3).tolist() + [n]:
        jacobian = rng.standard_normal((rows, n)) if rows < n else np.eye(n)
        weight = rng.uniform(0.5, 3.0, rows)
        target = rng.standard_normal(rows) * 10.0
        weighted = weight[:, None] * jacobian
        levels.append(Level((f"task{len(levels)}",), jacobian.T @ weighted, -weighted.T @ target))
    limits = QPProblem(np.zeros((n, n)), np.zeros(n), a_eq, np.zeros(2), g, h)
    return limits, levels


def reference_cascade(limits: QPProblem, levels: list[Level]) -> list[float]:
    """Each level's optimal residual by scipy's SLSQP over all of x, the levels above held at their task-space
    values by equality constraints (L_j x = L_j x_j*, H_j = L_j^T L_j), started from the level above's solution."""
    n = limits.hessian.shape[0]
    x = np.zeros(n)
    held_rows, held_values = limits.eq_matrix, limits.eq_vector
    residuals = []
    for level in levels:
        constraints = [
            {"type": "eq", "fun": lambda v, a=held_rows, b=held_values: a @ v - b, "jac": lambda v, a=held_rows: a},
            {"type": "ineq", "fun": lambda v: limits.ineq_vector - limits.ineq_matrix @ v,
             "jac": lambda v: -limits.ineq_matrix},
        ]
        found = minimize(lambda v: 0.5 * v @ level.hessian @ v + level.gradient @ v, x,
                         jac=lambda v: level.hessian @ v + level.gradient, constraints=constraints, method="SLSQP",
                         options={"ftol": 1e-15, "maxiter": 1000})
        x = found.x
        residuals.append(float(level_residuals([level], x)[0]))
        values, vectors = np.linalg.eigh(level.hessian)
        factor = (np.sqrt(np.clip(values, 0, None))[:, None] * vectors.T)[values > 1e-9 * values[-1]]
        held_rows, held_values = np.vstack([held_rows, factor]), np.concatenate([held_values, factor @ x])
    return residuals


@pytest.mark.parametrize("seed", range(40))
def test_each_level_is_optimal_given_the_levels_above(seed: int) -> None:
    limits, levels = random_stack(seed)
    result = CascadeSolver().solve(limits, levels)
    assert result.solution.ok
    x = result.solution.x
    assert np.abs(limits.eq_matrix @ x - limits.eq_vector).max() < 1e-9
    assert np.max(limits.ineq_matrix @ x - limits.ineq_vector) < 1e-6
    got = [level.residual for level in result.levels]
    expected = [level.residual for level in CascadeSolver("quadprog").solve(limits, levels).levels]
    assert np.allclose(got, expected, rtol=0, atol=TOLERANCE * max(1.0, max(expected))), (got, expected)
    loose = reference_cascade(limits, levels)  # another formulation: within SLSQP's own accuracy
    assert np.allclose(got, loose, rtol=0, atol=1e-5 * max(1.0, max(loose))), (got, loose)


def test_the_random_stacks_make_the_levels_give_way() -> None:
    """The comparison above means something: in most stacks the limits keep a level above the last from its
    target (a residual left), so that the levels below have to give way."""
    binding = [any(level.residual > 1e-3 for level in CascadeSolver().solve(*random_stack(seed)).levels[:-1])
               for seed in range(40)]
    assert sum(binding) >= 30, sum(binding)


def test_no_feasible_point_improves_a_level_without_worsening_one_above() -> None:
    rng = np.random.default_rng(7)
    for seed in range(10):
        limits, levels = random_stack(100 + seed)
        x = CascadeSolver().solve(limits, levels).solution.x
        ours = level_residuals(levels, x)
        basis = np.linalg.svd(limits.eq_matrix)[2][2:].T  # moves that keep the equalities
        for _ in range(400):
            other = x + basis @ (rng.standard_normal(basis.shape[1]) * rng.choice([1e-4, 1e-2, 1.0]))
            if np.max(limits.ineq_matrix @ other - limits.ineq_vector) > 0:
                continue
            theirs = level_residuals(levels, other)
            for k in range(len(levels)):  # lexicographically not better
                if theirs[k] < ours[k] - TOLERANCE * max(1.0, ours[k]):
                    assert any(theirs[j] > ours[j] + TOLERANCE for j in range(k)), (seed, k, theirs, ours)
                    break
                if theirs[k] > ours[k] + TOLERANCE:
                    break


def test_infeasible_limits_are_a_failed_solve() -> None:
    n = 4
    g = np.vstack([np.eye(n), -np.eye(n)])
    h = np.concatenate([-np.ones(n), -np.ones(n)])  # x <= -1 and x >= 1
    limits = QPProblem(np.zeros((n, n)), np.zeros(n), np.zeros((0, n)), np.zeros(0), g, h)
    result = CascadeSolver().solve(limits, [Level(("a",), np.eye(n), np.zeros(n))])
    assert not result.solution.ok and result.solution.x is None


@pytest.mark.parametrize("bounded", [False, True])
def test_a_damped_level_does_not_buy_a_sliver_of_residual_with_a_huge_step(bounded) -> None:
    """A level that sees x1 a thousand times less than x0 (a light wrist nearly in the end effector's null space):
    exact, it drives x1 to 1000 for its target; damped by delta = 1e-3 (its largest eigenvalue is 1), each
    direction of eigenvalue s^2 moves by s b / (s^2 + delta) (Tikhonov): x1 ~ 1, x0 = 1 / (1 + delta). With a
    loose box the level's own optimum is taken, with a box that binds x0 the QP path gives the same damped x1."""
    sigma, delta = 1e-3, 1e-3
    jacobian, target = np.diag([1.0, sigma]), np.array([1.0, 1.0])
    level = Level(("wrist",), jacobian.T @ jacobian, -jacobian.T @ target)
    box = 0.5 if bounded else 1e4
    limits = QPProblem(np.zeros((2, 2)), np.zeros(2), np.zeros((0, 2)), np.zeros(0),
                       np.vstack([np.eye(2), -np.eye(2)]), np.array([box, 1e4, 1e4, 1e4]))
    exact = CascadeSolver().solve(limits, [level]).solution.x
    damped = CascadeSolver(damping=delta).solve(limits, [level]).solution.x
    assert exact[1] == pytest.approx(1.0 / sigma, rel=1e-6)
    assert damped[1] == pytest.approx(sigma / (sigma**2 + delta), rel=1e-6)
    assert damped[0] == pytest.approx(box if bounded else 1.0 / (1.0 + delta), rel=1e-6)
