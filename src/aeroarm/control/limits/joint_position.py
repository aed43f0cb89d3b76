"""Joint position limits as bounds on the joint accelerations (docs/controller.md#joint-position-limit-rows).

For each constrained joint i the limit yields ``lb_i <= ddq_i <= ub_i`` from the current joint angle
``q`` [rad] and rate ``dq`` [rad/s]; as QP rows on nu_dot = [pddot_B (world); omega_dot_B (base);
ddq] these are ``[S; -S] nu_dot <= [ub; -lb]``.

Two constructions, usable alone or together (then the tighter of the two on each side):

* Del Prete 2018 position + viability bounds (docs/controller.md#del-prete-bounds), the hard safety
  rows: the joint must stay inside the limits over a horizon ``Delta`` under constant acceleration and
  must still be able to stop with the braking acceleration ``A`` afterwards.
* The exponential (Grönwall-type) barrier with lambda1 = lambda2 = lambda
  (docs/controller.md#exponential-barrier):
  ``ddq <= lambda^2 (q_max - q) - 2 lambda dq`` and ``ddq >= -lambda^2 (q - q_min) - 2 lambda dq``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.control.config import DEFAULT_MARGIN
from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs

AccelerationBounds = tuple[NDArray[np.float64], NDArray[np.float64]]
"""(lb, ub) on the joint accelerations [rad/s^2]."""


CONTINUOUS_RANGE_TOLERANCE: float = 1e-6
"""A joint with q_max - q_min >= 2 pi - this [rad] is treated as continuous."""


def del_prete_joint(
    q: float, dq: float, q_min: float, q_max: float, horizon: float, braking_acceleration: float
) -> tuple[float, float]:
    """Del Prete's position and viability acceleration bounds (lb, ub) [rad/s^2] of one joint at angle ``q``
    [rad] and rate ``dq`` [rad/s] (docs/controller.md#del-prete-bounds).

    ``horizon`` is Delta [s]; ``braking_acceleration`` [rad/s^2] is the deceleration assumed in the
    viability condition (pass the already de-rated value, e.g. 0.8 A). TSID's optional velocity and
    +-A acceleration bounds are not included (they belong to other limits). No conflict
    resolution: in a non-viable state the result may have ``lb > ub``. Where the stop-at-the-limit term
    would divide by a zero or negative distance to the limit (joint at or beyond it, moving towards it), the plain
    position bound ``ub_q3`` (``lb_q3``) is used: it brings the joint back inside within the horizon.
    (TSID uses ``-A`` at the limit and, through the sign of the division, ``m`` beyond it.)
    """
    d, a_brake = float(horizon), braking_acceleration
    stop_in_horizon = -dq / d  # m in docs/controller.md#del-prete-bounds
    to_upper = q_max - q
    to_lower = q - q_min
    dq2 = dq * dq

    # Position bounds: q + Delta dq + Delta^2/2 ddq within the limits, unless the joint reverses inside
    # the horizon; then the constant deceleration that stops it exactly at the limit.
    ub_q3 = 2.0 * (to_upper - d * dq) / d**2
    lb_q3 = 2.0 * (-to_lower - d * dq) / d**2
    # At or beyond a limit no deceleration stops the joint at it: demand the return within the horizon
    # (ub_q3 <= m there), not m, which would leave the joint hanging outside as dq decays geometrically.
    if dq <= 0.0 or ub_q3 > stop_in_horizon:
        ub_pos = ub_q3
    else:
        ub_pos = min(-dq2 / (2.0 * to_upper) if to_upper > 0.0 else ub_q3, stop_in_horizon)
    if dq > 0.0 or lb_q3 < stop_in_horizon:
        lb_pos = lb_q3
    else:
        lb_pos = max(dq2 / (2.0 * to_lower) if to_lower > 0.0 else lb_q3, stop_in_horizon)

    # Viability: (dq + Delta a)^2 <= 2 A (q_max - q - Delta dq - Delta^2 a / 2), a quadratic in a
    # (and its mirror for the lower limit); a negative discriminant means the state is not viable.
    two_a = 2.0 * d**2
    b1 = 2.0 * d * dq + a_brake * d**2
    c1 = dq2 - 2.0 * a_brake * (to_upper - d * dq)
    disc1 = b1 * b1 - 2.0 * two_a * c1
    ub_viab = (-b1 + math.sqrt(disc1)) / two_a if disc1 >= 0.0 else stop_in_horizon
    b2 = 2.0 * d * dq - a_brake * d**2
    c2 = dq2 - 2.0 * a_brake * (to_lower + d * dq)
    disc2 = b2 * b2 - 2.0 * two_a * c2
    lb_viab = (-b2 - math.sqrt(disc2)) / two_a if disc2 >= 0.0 else stop_in_horizon

    return max(lb_pos, min(lb_viab, stop_in_horizon)), min(ub_pos, max(ub_viab, stop_in_horizon))


def barrier_joint(q: float, dq: float, q_min: float, q_max: float, gain: float) -> tuple[float, float]:
    """Exponential barrier bounds (lb, ub) [rad/s^2] of one joint with lambda1 = lambda2 = ``gain`` [1/s]
    (docs/controller.md#exponential-barrier).

    Exact in continuous time only: keep ``gain * dt <= 0.1``; its admissible initial set is
    ``dq <= gain (q_max - q)`` and ``dq >= -gain (q - q_min)``.
    """
    damping = 2.0 * gain * dq
    return -(gain**2) * (q - q_min) - damping, gain**2 * (q_max - q) - damping


def midpoint_if_conflict(lb: float, ub: float) -> tuple[float, float]:
    """Where ``lb > ub`` (non-viable state), collapse both bounds to their midpoint.

    The midpoint is the acceleration that minimises the larger of the two row violations, treats the
    upper and lower limit alike (mirroring q -> -q mirrors the result) and is continuous where the
    bounds meet. ``ub = max(ub, lb)`` would instead always keep the lower row and drop the upper one,
    whichever limit the joint is heading for.
    """
    if lb > ub:
        mid = 0.5 * (lb + ub)
        return mid, mid
    return lb, ub


def _elementwise(bound: Callable[..., tuple[float, float]], *args: ArrayLike) -> AccelerationBounds:
    """A per-joint bound applied to broadcast arrays: (lb, ub) arrays."""
    columns = np.broadcast_arrays(*(np.atleast_1d(np.asarray(a, dtype=float)) for a in args))
    pairs = [bound(*row) for row in zip(*(c.tolist() for c in columns))]
    lb, ub = (np.array(side, dtype=float) for side in zip(*pairs)) if pairs else (np.zeros(0), np.zeros(0))
    return lb, ub


def del_prete_bounds(q: ArrayLike, dq: ArrayLike, q_min: ArrayLike, q_max: ArrayLike, horizon: float,
                     braking_acceleration: ArrayLike) -> AccelerationBounds:
    """:func:`del_prete_joint` element-wise over (broadcast) arrays."""
    return _elementwise(lambda *a: del_prete_joint(*a[:4], horizon, a[4]), q, dq, q_min, q_max, braking_acceleration)


def barrier_bounds(q: ArrayLike, dq: ArrayLike, q_min: ArrayLike, q_max: ArrayLike, gain: float) -> AccelerationBounds:
    """:func:`barrier_joint` element-wise over (broadcast) arrays."""
    return _elementwise(lambda *a: barrier_joint(*a, gain), q, dq, q_min, q_max)


def resolve_conflicts(lb: ArrayLike, ub: ArrayLike) -> AccelerationBounds:
    """:func:`midpoint_if_conflict` element-wise."""
    return _elementwise(midpoint_if_conflict, lb, ub)


class JointPositionLimit:
    """Joint position limit as acceleration rows ``G @ nu_dot <= h`` (docs/controller.md#joint-position-limit-rows).

    Args:
        q_min, q_max: joint limits [rad], one per joint (length n_joints).
        dt: control period [s]; the default horizon is ``2 dt`` (TSID's default).
        braking_acceleration: A [rad/s^2], scalar or per joint; must be achievable under the torque limits.
        horizon: Del Prete's Delta [s] (default ``2 dt``).
        viability_factor: the viability condition uses ``viability_factor * A`` (default 0.8,
            docs/controller.md#del-prete-bounds).
        margin: the limits become ``[q_min + margin, q_max - margin]`` [rad] (default 1.5 deg).
        del_prete: include Del Prete's position + viability bounds, the hard rows.
        barrier_gain: lambda [1/s] of the exponential barrier; ``None`` (default) leaves it off.
        skip_continuous: leave out joints whose range is ``>= 2 pi`` (continuous, e.g. a +-pi turret).
        n_base: number of base velocity coordinates before the joints in nu (6 for a free-flying base).

    The constrained joints are ``indices`` (into the joint vector). Where the bounds conflict (``lb > ub``,
    a non-viable state) both collapse to their midpoint (:func:`resolve_conflicts`), so the rows of this
    limit alone are always feasible; they can still conflict with the torque rows of the QP.
    """

    name: str = "joint_position"
    equality: bool = False
    relaxable: bool = True
    """Dropped when the QP is infeasible with these rows (they can conflict with the torque rows)."""

    def __init__(
        self,
        q_min: ArrayLike,
        q_max: ArrayLike,
        dt: float,
        braking_acceleration: ArrayLike,
        *,
        horizon: float | None = None,
        viability_factor: float = 0.8,
        margin: float = DEFAULT_MARGIN,
        del_prete: bool = True,
        barrier_gain: float | None = None,
        skip_continuous: bool = True,
        n_base: int = 6,
    ) -> None:
        q_min_all = np.atleast_1d(np.asarray(q_min, dtype=float))
        q_max_all = np.atleast_1d(np.asarray(q_max, dtype=float))
        if q_min_all.ndim != 1 or q_min_all.shape != q_max_all.shape:
            raise ValueError(
                f"q_min and q_max must be 1-D of equal length, got {q_min_all.shape}, {q_max_all.shape}"
            )
        if not np.all(q_max_all > q_min_all):
            bad = np.flatnonzero(q_max_all <= q_min_all)
            raise ValueError(f"q_max must exceed q_min for every joint (joints {bad})")
        if dt <= 0.0:
            raise ValueError(f"dt must be positive, got {dt}")
        self.horizon: float = 2.0 * dt if horizon is None else float(horizon)
        if self.horizon <= 0.0:
            raise ValueError(f"horizon must be positive, got {self.horizon}")
        accel_all = np.broadcast_to(np.asarray(braking_acceleration, dtype=float), q_min_all.shape)
        if not np.all(accel_all > 0.0):
            raise ValueError(f"braking_acceleration must be positive, got {braking_acceleration}")
        if not 0.0 < viability_factor <= 1.0:
            raise ValueError(f"viability_factor must be in (0, 1], got {viability_factor}")
        if margin < 0.0:
            raise ValueError(f"margin must be non-negative, got {margin}")
        if barrier_gain is not None and barrier_gain <= 0.0:
            raise ValueError(f"barrier_gain must be positive or None, got {barrier_gain}")
        if not del_prete and barrier_gain is None:
            raise ValueError("enable del_prete or set barrier_gain")
        if n_base < 0:
            raise ValueError(f"n_base must be non-negative, got {n_base}")

        continuous = q_max_all - q_min_all >= 2.0 * np.pi - CONTINUOUS_RANGE_TOLERANCE
        self.indices: NDArray[np.intp] = np.flatnonzero(~(continuous & skip_continuous))
        self.q_min: Vector = q_min_all[self.indices] + margin
        self.q_max: Vector = q_max_all[self.indices] - margin
        if not np.all(np.isfinite(self.q_min) & np.isfinite(self.q_max)):
            raise ValueError("constrained joints need finite limits (skip_continuous skips unbounded ones)")
        if not np.all(self.q_max > self.q_min):
            bad = self.indices[self.q_max <= self.q_min]
            raise ValueError(f"margin {margin} rad leaves an empty range for joints {bad}")
        self.n_joints: int = q_min_all.shape[0]
        self.n_base: int = n_base
        self.viability_acceleration: Vector = viability_factor * accel_all[self.indices]
        self.del_prete: bool = del_prete
        self.barrier_gain: float | None = barrier_gain

        k = self.indices.size
        selection = np.zeros((2 * k, n_base + self.n_joints))
        selection[np.arange(k), n_base + self.indices] = 1.0
        selection[k + np.arange(k), n_base + self.indices] = -1.0
        selection.setflags(write=False)
        self._selection: Matrix = selection
        self._joints = list(zip(self.indices.tolist(), self.q_min.tolist(), self.q_max.tolist(),
                                self.viability_acceleration.tolist()))

    def bounds(self, q: ArrayLike, dq: ArrayLike) -> AccelerationBounds:
        """(lb, ub) [rad/s^2] on the accelerations of the constrained joints ``indices``.

        ``q`` [rad] and ``dq`` [rad/s] are full joint vectors (length n_joints).
        """
        lb, ub = self._bounds(q, dq)
        return np.array(lb), np.array(ub)

    def _bounds(self, q: ArrayLike, dq: ArrayLike) -> tuple[list[float], list[float]]:
        """(lb, ub) of :meth:`bounds` as lists: the tighter of the enabled constructions on each side, conflicts
        collapsed to their midpoint."""
        q_arr, dq_arr = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        if q_arr.shape != (self.n_joints,) or dq_arr.shape != (self.n_joints,):
            raise ValueError(
                f"q and dq must have shape ({self.n_joints},), got {q_arr.shape}, {dq_arr.shape}"
            )
        q_all, dq_all = q_arr.tolist(), dq_arr.tolist()
        lower, upper = [], []
        for i, q_min, q_max, braking in self._joints:
            q_i, dq_i = q_all[i], dq_all[i]
            if self.del_prete:
                lb, ub = del_prete_joint(q_i, dq_i, q_min, q_max, self.horizon, braking)
                if self.barrier_gain is not None:
                    lb_b, ub_b = barrier_joint(q_i, dq_i, q_min, q_max, self.barrier_gain)
                    lb, ub = max(lb, lb_b), min(ub, ub_b)
            else:
                lb, ub = barrier_joint(q_i, dq_i, q_min, q_max, self.barrier_gain)
            lb, ub = midpoint_if_conflict(lb, ub)
            lower.append(lb)
            upper.append(ub)
        return lower, upper

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        """(G, h) at the state's joint angles and rates (:meth:`rows_at`)."""
        return self.rows_at(inputs.state.q, inputs.state.dq)

    def rows_at(self, q: ArrayLike, dq: ArrayLike) -> tuple[Matrix, Vector]:
        """(G, h) with ``G @ nu_dot <= h``; G is ``[S; -S]`` (2k x (n_base + n_joints)), h = ``[ub; -lb]``.

        G is the same read-only array on every call.
        """
        lb, ub = self._bounds(q, dq)
        return self._selection, np.array(ub + [-x for x in lb])
