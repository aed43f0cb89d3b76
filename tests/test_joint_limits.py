"""Joint position limits as acceleration rows (docs/controller.md#joint-position-limit-rows, tests T3.1 and T3.2)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from aeroarm.control.limits.joint_position import (
    DEFAULT_MARGIN,
    JointPositionLimit,
    del_prete_bounds,
    resolve_conflicts,
)

DT = 0.005
A = 40.0
Q_MAX = np.pi / 4
PHYSICAL_MIN_OVERSHOOT_DQ9 = 9.0**2 / (2 * A) - Q_MAX  # 0.2271 rad: braking at -A from the start
# Default robot (docs/robot.md#default-robot): joints 1 and 4 are +-pi (continuous), the others are bounded.
ROBOT_Q_MAX = np.array([np.pi, np.pi / 2, np.pi / 4, np.pi, np.pi / 3])

BoundsFn = Callable[[float, float], tuple[float, float]]


def _single_joint(**options: float | bool | None) -> BoundsFn:
    limit = JointPositionLimit([-Q_MAX], [Q_MAX], DT, A, margin=0.0, **options)

    def bounds(q: float, dq: float) -> tuple[float, float]:
        lb, ub = limit.bounds(np.array([q]), np.array([dq]))
        return float(lb[0]), float(ub[0])

    return bounds


def _taylor(q: float, dq: float) -> tuple[float, float]:
    """docs/controller.md#one-step-taylor-bound, the unsafe one-step reference (test only)."""
    return 2 * (-Q_MAX - q - DT * dq) / DT**2, 2 * (Q_MAX - q - DT * dq) / DT**2


def _overshoot(bounds: BoundsFn, dq0: float, duration: float = 2.0) -> float:
    """T3.1: double integrator with ZOH over DT, greedy +A towards q_max, |ddq| <= A (actuator).

    The commanded acceleration is +A clipped to [lb, ub], then saturated to [-A, A]. Returns the largest
    excursion beyond q_max of the continuous trajectory (peaks inside a step included).
    """
    q, dq, peak = 0.0, dq0, 0.0
    for _ in range(round(duration / DT)):
        lb, ub = bounds(q, dq)
        a = float(np.clip(np.clip(A, lb, ub), -A, A))
        if dq > 0.0 > dq + a * DT:
            peak = max(peak, q + dq**2 / (-2.0 * a))
        q, dq = q + DT * dq + 0.5 * DT**2 * a, dq + DT * a
        peak = max(peak, q)
    return peak - Q_MAX


@pytest.mark.parametrize("dq0", [1.0, 3.0, 6.0])
@pytest.mark.parametrize(
    "options",
    [{}, {"del_prete": False, "barrier_gain": 10.0}, {"barrier_gain": 10.0}],
    ids=["del_prete", "barrier10", "both"],
)
def test_t31_no_overshoot_from_viable_states(options: dict, dq0: float) -> None:
    assert _overshoot(_single_joint(**options), dq0) <= 1e-6


def test_t31_taylor_reference_overshoots() -> None:
    # The harness detects overshoot: the naive one-step bound lets the joint hit the limit at speed.
    assert _overshoot(_taylor, 1.0) > 0.5


@pytest.mark.parametrize(
    ("options", "tolerance"),
    [({}, 1e-9), ({"barrier_gain": 10.0}, 1e-9), ({"del_prete": False, "barrier_gain": 10.0}, 5e-3)],
    ids=["del_prete", "both", "barrier10"],
)
def test_t31_non_viable_state_overshoots_by_the_physical_minimum(options: dict, tolerance: float) -> None:
    overshoot = _overshoot(_single_joint(**options), 9.0)
    assert PHYSICAL_MIN_OVERSHOOT_DQ9 - 1e-9 <= overshoot <= PHYSICAL_MIN_OVERSHOOT_DQ9 + tolerance


def test_joint_returns_inside_after_a_violation() -> None:
    bounds = _single_joint()
    q, dq = 0.0, 9.0
    for _ in range(round(2.0 / DT)):
        lb, ub = bounds(q, dq)
        a = float(np.clip(np.clip(A, lb, ub), -A, A))
        q, dq = q + DT * dq + 0.5 * DT**2 * a, dq + DT * a
    assert q <= Q_MAX


def _random_viable_states(
    n: int, q_min: float, q_max: float, a_viab: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """q uniform in the range, dq uniform in the viability interval; boundary states included."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(q_min, q_max, n)
    lo, hi = -np.sqrt(2 * a_viab * (q - q_min)), np.sqrt(2 * a_viab * (q_max - q))
    dq = rng.uniform(lo, hi)
    dq[: n // 10], dq[n // 10 : n // 5] = hi[: n // 10], lo[n // 10 : n // 5]
    return q, dq


def test_t32_random_viable_states() -> None:
    q_min, q_max, a_viab = -1.2, 0.9, 0.8 * A
    q, dq = _random_viable_states(20000, q_min, q_max, a_viab, seed=3)
    lb, ub = del_prete_bounds(q, dq, q_min, q_max, 2 * DT, a_viab)  # raw bounds, before any clamping
    assert np.all(lb <= ub + 1e-9)
    for a, sign in ((ub, 1.0), (lb, -1.0)):  # upper limit with ub, mirrored: lower limit with lb
        q1, dq1 = q + DT * dq + 0.5 * DT**2 * a, dq + DT * a
        room = q_max - q1 if sign > 0 else q1 - q_min
        assert np.all(room >= -1e-9)
        assert np.all(np.maximum(sign * dq1, 0.0) ** 2 <= 2 * a_viab * room + 1e-9)


def test_bounds_are_mirror_symmetric() -> None:
    q, dq = _random_viable_states(2000, -1.0, 1.0, 32.0, seed=4)
    q = np.concatenate([q, [1.1, -1.1, 0.99]])  # include non-viable states beyond a limit
    dq = np.concatenate([dq, [-2.0, 2.0, 5.0]])
    lb, ub = del_prete_bounds(q, dq, -1.0, 1.0, 2 * DT, 32.0)
    lb_m, ub_m = del_prete_bounds(-q, -dq, -1.0, 1.0, 2 * DT, 32.0)
    np.testing.assert_allclose(lb_m, -ub, rtol=1e-12)
    np.testing.assert_allclose(ub_m, -lb, rtol=1e-12)


def test_conflicts_collapse_to_the_midpoint() -> None:
    # Beyond q_max and heading back in: returning within the horizon (ub) asks for more than the lower
    # viability row (lb) allows, so the raw bounds conflict.
    q, dq = np.array([Q_MAX + 0.13]), np.array([-2.8])
    raw_lb, raw_ub = del_prete_bounds(q, dq, -Q_MAX, Q_MAX, 2 * DT, 0.8 * A)
    assert raw_lb[0] > raw_ub[0]
    lb, ub = JointPositionLimit([-Q_MAX], [Q_MAX], DT, A, margin=0.0).bounds(q, dq)
    assert lb[0] == ub[0] == pytest.approx(0.5 * (raw_lb[0] + raw_ub[0]))
    np.testing.assert_array_equal(resolve_conflicts([0.0, 2.0], [1.0, 1.0]), [[0.0, 1.5], [1.0, 1.5]])


def test_margin_and_combination_with_barrier() -> None:
    q, dq = np.array([0.0, 0.3, -0.5, 0.1, 0.9]), np.array([0.2, 2.0, -1.0, 0.0, 1.5])
    limit = JointPositionLimit(-ROBOT_Q_MAX, ROBOT_Q_MAX, DT, A, barrier_gain=8.0)
    idx = limit.indices
    q_lo, q_hi = -ROBOT_Q_MAX[idx] + DEFAULT_MARGIN, ROBOT_Q_MAX[idx] - DEFAULT_MARGIN
    np.testing.assert_allclose(limit.q_min, q_lo)
    dp_lb, dp_ub = del_prete_bounds(q[idx], dq[idx], q_lo, q_hi, 2 * DT, 0.8 * A)
    bar_lb = -64.0 * (q[idx] - q_lo) - 16.0 * dq[idx]
    bar_ub = 64.0 * (q_hi - q[idx]) - 16.0 * dq[idx]
    lb, ub = limit.bounds(q, dq)
    np.testing.assert_allclose(lb, np.maximum(dp_lb, bar_lb))
    np.testing.assert_allclose(ub, np.minimum(dp_ub, bar_ub))
    assert np.any(bar_ub < dp_ub)  # the barrier is the tighter one somewhere, so the min matters


def test_rows_agree_with_bounds_and_skip_continuous_joints() -> None:
    limit = JointPositionLimit(-ROBOT_Q_MAX, ROBOT_Q_MAX, DT, [20.0, 30.0, 30.0, 30.0, 40.0])
    assert limit.name == "joint_position"
    np.testing.assert_array_equal(limit.indices, [1, 2, 4])
    rng = np.random.default_rng(5)
    q, dq = rng.uniform(-0.5, 0.5, 5), rng.uniform(-1.0, 1.0, 5)
    lb, ub = limit.bounds(q, dq)
    g, h = limit.rows_at(q, dq)
    assert g.shape == (6, 11) and h.shape == (6,)
    assert not g[:, :6].any() and not g[:, [6, 9]].any()  # base and continuous joints untouched
    inside = 0
    for _ in range(300):
        nu_dot = rng.uniform(-50.0, 50.0, 11)
        ddq = lb + (ub - lb) * rng.uniform(-0.1, 1.1, 3)  # straddles the bounds
        nu_dot[6 + limit.indices] = ddq
        in_bounds = bool(np.all((lb <= ddq) & (ddq <= ub)))
        assert bool(np.all(g @ nu_dot <= h)) == in_bounds
        inside += in_bounds
    assert 0 < inside < 300
    nu_dot = np.zeros(11)
    nu_dot[6 + limit.indices] = ub
    np.testing.assert_allclose((g @ nu_dot)[:3], h[:3])

    every = JointPositionLimit(-ROBOT_Q_MAX, ROBOT_Q_MAX, DT, A, skip_continuous=False, n_base=0)
    np.testing.assert_array_equal(every.indices, np.arange(5))
    assert every.rows_at(q, dq)[0].shape == (10, 5)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"q_min": [0.0, 0.0]}, "equal length"),
        ({"braking_acceleration": -1.0}, "braking_acceleration must be positive"),
        ({"del_prete": False}, "enable del_prete or set barrier_gain"),
        ({"margin": 0.8}, "empty range"),
        ({"dt": 0.0}, "dt must be positive"),
    ],
)
def test_invalid_configuration_raises(kwargs: dict, match: str) -> None:
    args = {"q_min": [-Q_MAX], "q_max": [Q_MAX], "dt": DT, "braking_acceleration": A} | kwargs
    with pytest.raises(ValueError, match=match):
        JointPositionLimit(**args)


def test_bounds_check_the_state_shape() -> None:
    limit = JointPositionLimit(-ROBOT_Q_MAX, ROBOT_Q_MAX, DT, A)
    with pytest.raises(ValueError, match=r"shape \(5,\)"):
        limit.bounds(np.zeros(3), np.zeros(3))
