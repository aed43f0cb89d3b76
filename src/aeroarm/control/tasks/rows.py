"""A task's acceleration rows, its least-squares objective, and the protocol every task follows."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, ClassVar, NamedTuple, Protocol

import numpy as np

from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs


class TaskRows(NamedTuple):
    """Xddot = jacobian @ nu_dot + drift, target Xddot*, weight diag(W1 block); error = X_d - X (logged as
    ``task_error_NAME``)."""

    name: str
    jacobian: Matrix
    drift: Vector
    target: Vector
    weight: Vector
    error: Vector

    def objective(self) -> TaskObjective:
        """(H, c) of 1/2 ||J nu_dot + drift - target||^2_W = 1/2 nu_dot^T H nu_dot + c^T nu_dot + const."""
        weighted = self.weight[:, None] * self.jacobian
        return TaskObjective(self.name, self.jacobian.T @ weighted, weighted.T @ (self.drift - self.target),
                             self.error)


class TaskObjective(NamedTuple):
    """A task's term 1/2 x^T H x + c^T x of the QP objective, and its error (None when it has none to log)."""

    name: str
    hessian: Matrix
    gradient: Vector
    error: Vector | None


class Task(Protocol):
    """One term of the QP objective at a control step (paper eq. joints_qp)."""

    name: str

    def objective(self, inputs: StepInputs) -> TaskObjective:
        """The task's (H, c) at this step."""


class RowTask:
    """A task given by its acceleration rows (:class:`TaskRows`): its objective is their weighted least squares."""

    def rows(self, inputs: StepInputs) -> TaskRows:
        raise NotImplementedError

    def objective(self, inputs: StepInputs) -> TaskObjective:
        return self.rows(inputs).objective()


class SelectorTask(RowTask):
    """A task whose Jacobian selects one block of nu (``block``, rows of the identity) and has no drift
    coordinates other than its own: its objective is diag(W) on that block and W (drift - target) there, the
    same numbers :meth:`TaskRows.objective` gives (every sum has one non-zero term), without the products."""

    block: ClassVar[slice]

    def objective(self, inputs: StepInputs) -> TaskObjective:
        rows = self.rows(inputs)
        n = rows.jacobian.shape[1]
        hessian = _diagonal_block(n, self.block.start, self.block.stop, tuple(rows.weight.tolist()))
        gradient = np.zeros(n)
        gradient[self.block] = rows.weight * (rows.drift - rows.target)
        return TaskObjective(self.name, hessian, gradient, rows.error)


@functools.lru_cache(maxsize=64)
def _diagonal_block(n: int, start: int, stop: int | None, weight: tuple[float, ...]) -> Matrix:
    """n x n, diag(weight) on rows and columns start:stop, zero elsewhere (read-only)."""
    index = np.arange(n)[start:stop]
    hessian = np.zeros((n, n))
    hessian[index, index] = weight
    hessian.setflags(write=False)
    return hessian


def pd_target(acc_d: Vector, vel_d: Vector, vel: Vector, error: Vector, kp: Vector, kv: Vector) -> Vector:
    """Xddot* = Xddot_d + Kv (Xdot_d - Xdot) + Kp (X_d - X) (paper eq. outer_loop_pd), ``error`` = X_d - X."""
    return acc_d + kv * (vel_d - vel) + kp * error
