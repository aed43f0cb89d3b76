"""Assemble and solve the QP: sum the objectives, stack the rows, call the solver (paper eq. joints_qp).

min 1/2 x^T H x + c^T x  s.t.  A_eq x = b_eq,  G x <= h.  Solvers: DAQP (persistent workspace, default)
and quadprog. Iteration counts are the solver's own: quadprog counts the equality rows it adds, DAQP does not.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping, Sequence
from typing import NamedTuple, Protocol

import daqp
import numpy as np
import quadprog

from aeroarm.conventions import Matrix, Vector

INFINITY = 1e30
ACTIVE_TOLERANCE = 1e-7


class QPProblem(NamedTuple):
    hessian: Matrix
    gradient: Vector
    eq_matrix: Matrix
    eq_vector: Vector
    ineq_matrix: Matrix
    ineq_vector: Vector
    ineq_names: tuple[str, ...] = ()

    @staticmethod
    def assemble(
        objectives: list[tuple[Matrix, Vector]],
        equalities: list[tuple[Matrix, Vector]],
        inequalities: list[tuple[str, Matrix, Vector]],
    ) -> QPProblem:
        """Sum the objectives (in order), stack the rows. Terms over the leading entries of x only (fewer columns
        than the widest term) are padded with zeros."""
        n = max([h.shape[0] for h, _ in objectives] + [a.shape[1] for a, _ in equalities]
                + [g.shape[1] for _, g, _ in inequalities])
        hessian, gradient = summed(objectives, n)
        return QPProblem(
            hessian=0.5 * (hessian + hessian.T),
            gradient=gradient,
            eq_matrix=_stacked([_columns(a, n) for a, _ in equalities], (0, n)),
            eq_vector=_stacked([b for _, b in equalities], (0,)),
            ineq_matrix=_stacked([_columns(g, n) for _, g, _ in inequalities], (0, n)),
            ineq_vector=_stacked([h for _, _, h in inequalities], (0,)),
            ineq_names=_row_names(tuple((name, g.shape[0]) for name, g, _ in inequalities)),
        )

    @property
    def ineq_blocks(self) -> dict[str, slice]:
        """The contiguous rows of each limit among the inequality rows (limits with rows only)."""
        return _blocks(self.ineq_names)

    def without(self, names: Sequence[str]) -> QPProblem:
        """The problem without the inequality rows of the limits ``names``."""
        keep = np.isin(self.ineq_names, list(names), invert=True) if self.ineq_names else np.zeros(0, dtype=bool)
        return QPProblem(
            self.hessian,
            self.gradient,
            self.eq_matrix,
            self.eq_vector,
            self.ineq_matrix[keep],
            self.ineq_vector[keep],
            tuple(n for n, k in zip(self.ineq_names, keep) if k),
        )

    def active_set(self, x: Vector) -> np.ndarray:
        """Boolean mask of the inequality rows active (within tolerance) at x, in the order of ``ineq_names``."""
        slack = self.ineq_vector - self.ineq_matrix @ x
        return slack <= ACTIVE_TOLERANCE * (1.0 + np.abs(self.ineq_vector))


def _stacked(parts: list[np.ndarray], empty: tuple[int, ...]) -> np.ndarray:
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.zeros(empty)


@functools.lru_cache(maxsize=64)
def _row_names(counts: tuple[tuple[str, int], ...]) -> tuple[str, ...]:
    """One name per row, from (name, number of rows) in order."""
    return tuple(name for name, rows in counts for _ in range(rows))


@functools.lru_cache(maxsize=64)
def _blocks(names: tuple[str, ...]) -> dict[str, slice]:
    blocks: dict[str, slice] = {}
    for i, name in enumerate(names):
        start = blocks[name].start if name in blocks else i
        blocks[name] = slice(start, i + 1)
    return blocks


def summed(objectives: Sequence[tuple[Matrix, Vector]], n: int) -> tuple[Matrix, Vector]:
    """(sum H, sum c) of objectives over the leading entries of an n-vector x (in order; one objective's own
    arrays when it is the only one and n wide, new arrays otherwise)."""
    if len(objectives) == 1:
        return _square(objectives[0][0], n), _columns(objectives[0][1], n)
    hessian = _square(objectives[0][0], n) + _square(objectives[1][0], n)
    gradient = _columns(objectives[0][1], n) + _columns(objectives[1][1], n)
    for h, c in objectives[2:]:
        hessian += _square(h, n)
        gradient += _columns(c, n)
    return hessian, gradient


def _square(h: Matrix, n: int) -> Matrix:
    """A Hessian over the first entries of x, widened to n x n with zeros."""
    if h.shape[0] == n:
        return h
    out = np.zeros((n, n))
    out[: h.shape[0], : h.shape[0]] = h
    return out


def _columns(a: np.ndarray, n: int) -> np.ndarray:
    """Rows (or a gradient) over the first entries of x, widened to n columns with zeros."""
    if a.shape[-1] == n:
        return a
    return np.concatenate([a, np.zeros((*a.shape[:-1], n - a.shape[-1]))], axis=-1)


class QPSolution(NamedTuple):
    x: Vector | None
    ok: bool
    status: str
    iterations: int
    solve_time_us: float


def daqp_rows(problem: QPProblem) -> tuple[Matrix, Vector, Vector, np.ndarray]:
    """DAQP's form of the rows: A = [A_eq; G], bounds b_eq <= A_eq x <= b_eq (sense 5: equality) and
    -inf <= G x <= h."""
    n_eq, n_ineq = problem.eq_vector.size, problem.ineq_vector.size
    a = np.concatenate([problem.eq_matrix, problem.ineq_matrix])
    upper = np.concatenate([problem.eq_vector, problem.ineq_vector])
    lower, sense = _lower_and_sense(n_eq, n_ineq)
    lower = lower.copy()
    lower[:n_eq] = problem.eq_vector
    return a, upper, lower, sense.copy()  # DAQP writes its working set into the senses


@functools.lru_cache(maxsize=16)
def _lower_and_sense(n_eq: int, n_ineq: int) -> tuple[Vector, np.ndarray]:
    """The templates (read-only) of the lower bounds (-inf on the inequality rows) and of DAQP's row senses."""
    lower = np.concatenate([np.zeros(n_eq), np.full(n_ineq, -INFINITY)])
    sense = np.concatenate([np.full(n_eq, 5, dtype=np.int32), np.zeros(n_ineq, dtype=np.int32)])
    lower.setflags(write=False)
    sense.setflags(write=False)
    return lower, sense


class DaqpSolver:
    """DAQP with a persistent workspace, set up on the first call and updated afterwards; ``settings`` change
    DAQP's own (e.g. ``primal_tol``)."""

    name = "daqp"

    def __init__(self, settings: Mapping[str, float] | None = None) -> None:
        self._model: daqp.Model | None = None
        self._shape: tuple[int, int] | None = None
        self._settings = dict(settings or {})

    def solve(self, problem: QPProblem) -> QPSolution:
        a, upper, lower, sense = daqp_rows(problem)
        start = time.perf_counter()
        try:
            if self._model is None or self._shape != a.shape:
                self._model = daqp.Model()
                if self._settings:
                    self._model.settings = {**self._model.settings, **self._settings}
                self._model.setup(problem.hessian, problem.gradient, a, upper, lower, sense)
                self._shape = a.shape
            else:
                self._model.update(H=problem.hessian, f=problem.gradient, A=a, bupper=upper, blower=lower,
                                   sense=sense)
            x, _, exitflag, info = self._model.solve()
        except RuntimeError as exc:  # e.g. a Hessian DAQP cannot factorise ("Model has not been set up")
            self._model = None
            return QPSolution(None, False, f"daqp: {exc}", 0, (time.perf_counter() - start) * 1e6)
        elapsed = (time.perf_counter() - start) * 1e6
        ok = exitflag == 1
        if not ok:
            self._model = None  # never carry a failed workspace into the next step
        return QPSolution(
            x=np.array(x) if ok else None,
            ok=ok,
            status="optimal" if ok else f"daqp exitflag {exitflag}",
            iterations=int(info.get("iterations", 0)) if isinstance(info, dict) else 0,
            solve_time_us=elapsed,
        )


class QuadprogSolver:
    """Goldfarb-Idnani dual active set (quadprog)."""

    name = "quadprog"

    def solve(self, problem: QPProblem) -> QPSolution:
        constraints = np.vstack([problem.eq_matrix, -problem.ineq_matrix]).T
        bounds = np.concatenate([problem.eq_vector, -problem.ineq_vector])
        start = time.perf_counter()
        try:
            x, _, _, iterations, _, _ = quadprog.solve_qp(
                problem.hessian, -problem.gradient, constraints, bounds, problem.eq_vector.size
            )
        except ValueError as exc:
            return QPSolution(None, False, f"quadprog: {exc}", 0, (time.perf_counter() - start) * 1e6)
        return QPSolution(np.array(x), True, "optimal", int(iterations[0]), (time.perf_counter() - start) * 1e6)


class QPSolver(Protocol):
    """A QP solver: ``name`` and ``solve(problem) -> QPSolution``."""

    name: str

    def solve(self, problem: QPProblem) -> QPSolution:
        """Solve ``problem``; ``ok`` False (and ``x`` None) when it cannot."""


def make_solver(name: str, settings: Mapping[str, float] | None = None) -> QPSolver:
    """The solver ``name`` (``daqp`` with its ``settings``, or ``quadprog``)."""
    return DaqpSolver(settings) if name == "daqp" else QuadprogSolver()
