"""Task references of the paper's outer loop: base position, yaw (and its vector X_psi,d), end effector.

Frames and units (docs/conventions.md#task-references): base position ``p_B,d`` in the world frame (ENU)
[m]; yaw ``psi_d`` [rad] about world z, not wrapped (a continuous angle; wrap only errors); end-effector
position ``p_E,d^B`` in the base frame (FLU) [m]. Derivatives are per s and per s^2.

Yaw vector (paper, "Outer-Loop Trajectory Controller"): ``X_psi = R^T e1`` is the world x axis expressed
in the base frame (``R`` maps base to world). The reference takes ``R_d = Rz(psi_d)`` (yaw only, desired
roll and pitch zero), so

    X_psi,d    = Rz(psi)^T e1 = [cos psi, -sin psi, 0]                       (base frame of R_d)
    dX_psi,d   = dpsi [-sin psi, -cos psi, 0]          (= X_psi,d x omega_d, omega_d = dpsi e3)
    ddX_psi,d  = ddpsi [-sin psi, -cos psi, 0] - dpsi^2 [cos psi, -sin psi, 0]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.reference.quintic import QuinticTrajectory, SegmentLike, TrajectorySample


def yaw_vector(psi: ArrayLike, dpsi: ArrayLike, ddpsi: ArrayLike) -> TrajectorySample:
    """X_psi,d = Rz(psi)^T e1 and its first and second time derivatives (see the module docstring).

    Scalar inputs give arrays of shape ``(3,)``; inputs of shape ``(N,)`` give ``(N, 3)``.
    """
    psi, dpsi, ddpsi = (np.asarray(a, dtype=float) for a in (psi, dpsi, ddpsi))
    c, s = np.cos(psi), np.sin(psi)
    zero = np.zeros_like(c)
    x = np.stack([c, -s, zero], axis=-1)
    dx_dpsi = np.stack([-s, -c, zero], axis=-1)
    return x, dpsi[..., None] * dx_dpsi, ddpsi[..., None] * dx_dpsi - (dpsi**2)[..., None] * x


class YawTrajectory:
    """Scalar multi-set-point quintic for the desired yaw psi_d(t) [rad], plus its vector X_psi,d.

    ``segments`` are ``(target_yaw, t_start, t_end)`` tuples or :class:`~aeroarm.reference.quintic.Segment`.
    """

    def __init__(self, start: float, segments: Sequence[SegmentLike] = ()) -> None:
        self.trajectory = QuinticTrajectory(start, segments)
        if self.trajectory.dim != 1:
            raise ValueError(f"yaw must be a scalar, got dimension {self.trajectory.dim}")

    def evaluate(self, t: ArrayLike) -> TrajectorySample:
        """psi_d [rad], its rate [rad/s] and acceleration [rad/s^2]; shape ``()`` or ``(N,)``."""
        psi, dpsi, ddpsi = self.trajectory.evaluate(t)
        return psi[..., 0], dpsi[..., 0], ddpsi[..., 0]

    def vector(self, t: ArrayLike) -> TrajectorySample:
        """X_psi,d = R_d^T e1 (base frame of R_d = Rz(psi_d)) and its two time derivatives."""
        return yaw_vector(*self.evaluate(t))


class TaskSample(NamedTuple):
    """All desired task values at time ``t`` [s]; shapes ``(3,)``/``()`` for a scalar t, else a leading N."""

    t: NDArray[np.float64]
    base_pos: NDArray[np.float64]
    """p_B,d, world [m] (and below its derivatives [m/s], [m/s^2])."""
    base_vel: NDArray[np.float64]
    base_acc: NDArray[np.float64]
    yaw: NDArray[np.float64]
    """psi_d [rad] (not wrapped), rate [rad/s], acceleration [rad/s^2]."""
    yaw_rate: NDArray[np.float64]
    yaw_acc: NDArray[np.float64]
    x_psi: NDArray[np.float64]
    """X_psi,d = R_d^T e1, base frame of R_d = Rz(psi_d) (unit vector), and its derivatives."""
    x_psi_dot: NDArray[np.float64]
    x_psi_ddot: NDArray[np.float64]
    ee_pos: NDArray[np.float64]
    """p_E,d^B, base frame [m] (and its derivatives [m/s], [m/s^2])."""
    ee_vel: NDArray[np.float64]
    ee_acc: NDArray[np.float64]

    def row(self, k: int) -> TaskSample:
        """Sample ``k`` of a batch (fields with a leading N): the sample of the k-th time."""
        return TaskSample._make([values[k] for values in self])


@dataclass(frozen=True)
class TaskReference:
    """Desired base position (world), yaw and end-effector position (base frame), each a quintic."""

    base: QuinticTrajectory
    yaw: YawTrajectory
    ee: QuinticTrajectory

    def __post_init__(self) -> None:
        for label, traj in (("base", self.base), ("ee", self.ee)):
            if traj.dim != 3:
                raise ValueError(f"{label} trajectory must be 3-dimensional, got {traj.dim}")

    def at(self, t: ArrayLike) -> TaskSample:
        """Evaluate every task reference at time(s) ``t`` [s] (scalar or shape ``(N,)``)."""
        base = self.base.evaluate(t)
        yaw = self.yaw.evaluate(t)
        x_psi = yaw_vector(*yaw)
        ee = self.ee.evaluate(t)
        return TaskSample(np.asarray(t, dtype=float), *base, *yaw, *x_psi, *ee)


class SampledReference:
    """A reference evaluated ahead at the times ``k * every / rate_hz`` [s], k = 0..n (the loop's control ticks,
    computed as the loop computes them), in blocks of ``block`` samples: vectorised, the same arithmetic as one
    call per time at a fraction of the cost, and a long run never holds all its samples at once."""

    def __init__(self, reference: TaskReference, rate_hz: float, every: int, n: int, block: int = 2048) -> None:
        self.reference = reference
        self.rate_hz = rate_hz
        self.every = every
        self.n = n
        self.block = block
        self._start = -1
        self._samples: TaskSample | None = None

    def sample(self, k: int) -> TaskSample:
        """The reference at control tick k (0..n)."""
        start = k - k % self.block
        if start != self._start:
            ticks = np.arange(start, min(start + self.block, self.n + 1)) * self.every
            self._samples = self.reference.at(ticks / self.rate_hz)
            self._start = start
        return self._samples.row(k - start)
