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

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.conventions import Matrix, Vector

if TYPE_CHECKING:
    from aeroarm.control.step_inputs import StepInputs

AccelerationBounds = tuple[NDArray[np.float64], NDArray[np.float64]]
"""(lb, ub) on the joint accelerations [rad/s^2]."""

DEFAULT_MARGIN: float = 0.0262
"""Default margin on q_min/q_max [rad], the one default for every controller: 1.5 deg rounded to 0.0262 rad (1-2 deg recommended,
docs/controller.md#margins-continuous-joints-and-conflicts)."""

CONTINUOUS_RANGE_TOLERANCE: float = 1e-6
"""A joint with q_max - q_min >= 2 pi - this [rad] is treated as continuous."""


def del_prete_bounds(
    q: ArrayLike,
    dq: ArrayLike,
    q_min: ArrayLike,
    q_max: ArrayLike,
    horizon: float,
    braking_acceleration: ArrayLike,
) -> AccelerationBounds:
    """Del Prete's position and viability acceleration bounds, element-wise (docs/controller.md#del-prete-bounds).

    ``horizon`` is Delta [s]; ``braking_acceleration`` [rad/s^2] is the deceleration assumed in the
    viability condition (pass the already de-rated value, e.g. 0.8 A). TSID's optional velocity and
    +-A acceleration bounds are not included (they belong to other limits). No conflict
    resolution: in a non-viable state the result may have ``lb > ub``. Where the stop-at-the-limit term
    would divide by a zero or negative distance to the limit (joint at or beyond it, moving towards it), the plain
    position bound ``ub_q3`` (``lb_q3``) is used: it brings the joint back inside within the horizon.
    (TSID uses ``-A`` at the limit and, through the sign of the division, ``m`` beyond it.)
    """
    q, dq, q_min, q_max, a_brake = (
        np.asarray(x, dtype=float) for x in (q, dq, q_min, q_max, braking_acceleration)
    )
    d = float(horizon)
    stop_in_horizon = -dq / d  # m in docs/controller.md#del-prete-bounds
    to_upper = q_max - q
    to_lower = q - q_min

    # Position bounds: q + Delta dq + Delta^2/2 ddq within the limits, unless the joint reverses inside
    # the horizon; then the constant deceleration that stops it exactly at the limit.
    ub_q3 = 2.0 * (to_upper - d * dq) / d**2
    lb_q3 = 2.0 * (-to_lower - d * dq) / d**2
    # At or beyond a limit no deceleration stops the joint at it: demand the return within the horizon
    # (ub_q3 <= m there), not m, which would leave the joint hanging outside as dq decays geometrically.
    stop_at_upper = np.divide(-(dq**2), 2.0 * to_upper, out=ub_q3.copy(), where=to_upper > 0.0)
    stop_at_lower = np.divide(dq**2, 2.0 * to_lower, out=lb_q3.copy(), where=to_lower > 0.0)
    moving_down = dq <= 0.0
    ub_pos = np.where(
        moving_down | (ub_q3 > stop_in_horizon), ub_q3, np.minimum(stop_at_upper, stop_in_horizon)
    )
    lb_pos = np.where(
        ~moving_down | (lb_q3 < stop_in_horizon), lb_q3, np.maximum(stop_at_lower, stop_in_horizon)
    )

    # Viability: (dq + Delta a)^2 <= 2 A (q_max - q - Delta dq - Delta^2 a / 2), a quadratic in a
    # (and its mirror for the lower limit); a negative discriminant means the state is not viable.
    two_a = 2.0 * d**2
    b1 = 2.0 * d * dq + a_brake * d**2
    c1 = dq**2 - 2.0 * a_brake * (to_upper - d * dq)
    disc1 = b1**2 - 2.0 * two_a * c1
    ub_viab = np.where(disc1 >= 0.0, (-b1 + np.sqrt(np.maximum(disc1, 0.0))) / two_a, stop_in_horizon)
    b2 = 2.0 * d * dq - a_brake * d**2
    c2 = dq**2 - 2.0 * a_brake * (to_lower + d * dq)
    disc2 = b2**2 - 2.0 * two_a * c2
    lb_viab = np.where(disc2 >= 0.0, (-b2 - np.sqrt(np.maximum(disc2, 0.0))) / two_a, stop_in_horizon)

    lb = np.maximum(lb_pos, np.minimum(lb_viab, stop_in_horizon))
    ub = np.minimum(ub_pos, np.maximum(ub_viab, stop_in_horizon))
    return lb, ub


def barrier_bounds(
    q: ArrayLike, dq: ArrayLike, q_min: ArrayLike, q_max: ArrayLike, gain: float
) -> AccelerationBounds:
    """Exponential barrier bounds with lambda1 = lambda2 = ``gain`` [1/s], element-wise
    (docs/controller.md#exponential-barrier).

    Exact in continuous time only: keep ``gain * dt <= 0.1``; its admissible initial set is
    ``dq <= gain (q_max - q)`` and ``dq >= -gain (q - q_min)``.
    """
    q, dq, q_min, q_max = (np.asarray(x, dtype=float) for x in (q, dq, q_min, q_max))
    damping = 2.0 * gain * dq
    return -(gain**2) * (q - q_min) - damping, gain**2 * (q_max - q) - damping


def resolve_conflicts(lb: ArrayLike, ub: ArrayLike) -> AccelerationBounds:
    """Where ``lb > ub`` (non-viable state), collapse both bounds to their midpoint.

    The midpoint is the acceleration that minimises the larger of the two row violations, treats the
    upper and lower limit alike (mirroring q -> -q mirrors the result) and is continuous where the
    bounds meet. ``ub = max(ub, lb)`` would instead always keep the lower row and drop the upper one,
    whichever limit the joint is heading for.
    """
    lb, ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    conflict = lb > ub
    mid = 0.5 * (lb + ub)
    return np.where(conflict, mid, lb), np.where(conflict, mid, ub)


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

    def bounds(self, q: ArrayLike, dq: ArrayLike) -> AccelerationBounds:
        """(lb, ub) [rad/s^2] on the accelerations of the constrained joints ``indices``.

        ``q`` [rad] and ``dq`` [rad/s] are full joint vectors (length n_joints).
        """
        q_arr, dq_arr = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        if q_arr.shape != (self.n_joints,) or dq_arr.shape != (self.n_joints,):
            raise ValueError(
                f"q and dq must have shape ({self.n_joints},), got {q_arr.shape}, {dq_arr.shape}"
            )
        q_c, dq_c = q_arr[self.indices], dq_arr[self.indices]
        candidates: list[AccelerationBounds] = []
        if self.del_prete:
            candidates.append(
                del_prete_bounds(q_c, dq_c, self.q_min, self.q_max, self.horizon, self.viability_acceleration)
            )
        if self.barrier_gain is not None:
            candidates.append(barrier_bounds(q_c, dq_c, self.q_min, self.q_max, self.barrier_gain))
        lb = np.max([c[0] for c in candidates], axis=0)
        ub = np.min([c[1] for c in candidates], axis=0)
        return resolve_conflicts(lb, ub)

    def rows(self, inputs: StepInputs) -> tuple[Matrix, Vector]:
        """(G, h) at the state's joint angles and rates (:meth:`rows_at`)."""
        return self.rows_at(inputs.state.q, inputs.state.dq)

    def rows_at(self, q: ArrayLike, dq: ArrayLike) -> tuple[Matrix, Vector]:
        """(G, h) with ``G @ nu_dot <= h``; G is ``[S; -S]`` (2k x (n_base + n_joints)), h = ``[ub; -lb]``.

        G is the same read-only array on every call.
        """
        lb, ub = self.bounds(q, dq)
        return self._selection, np.concatenate([ub, -lb])
