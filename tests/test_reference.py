"""Multi-set-point quintic references (aeroarm.reference)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.conventions import E1, E3, rot_z, skew
from aeroarm.reference import (
    QuinticTrajectory,
    Segment,
    TaskReference,
    YawTrajectory,
    minimum_jerk,
    yaw_vector,
)
from aeroarm.sim.scenario import load_scenario

EE_HOME = np.array([0.30, 0.0, -0.30])
FD_STEP = 1e-5
RTOL = 1e-6


def _assert_derivatives_match(f, times: np.ndarray) -> None:
    """Central differences of value and first derivative against the analytic derivatives of ``f``."""
    x, dx, ddx = f(times)
    xp, dxp, _ = f(times + FD_STEP)
    xm, dxm, _ = f(times - FD_STEP)
    for analytic, numeric in ((dx, (xp - xm) / (2 * FD_STEP)), (ddx, (dxp - dxm) / (2 * FD_STEP))):
        scale = max(float(np.max(np.abs(analytic))), 1e-12)
        np.testing.assert_allclose(numeric, analytic, rtol=0, atol=RTOL * scale)


def _bundled(name: str) -> TaskReference:
    return load_scenario(name).reference.build(EE_HOME)


def _s2() -> TaskReference:
    return _bundled("s2-tracking")


def _times_off_knots(traj: QuinticTrajectory, seed: int) -> np.ndarray:
    """Random times over the s2 horizon, away from segment ends (the jerk jumps there)."""
    times = np.random.default_rng(seed).uniform(-1.0, 41.0, 400)
    knots = np.array([t for s in traj.segments for t in (s.t_start, s.t_end)])
    return times[np.min(np.abs(times[:, None] - knots[None, :]), axis=1) > 10 * FD_STEP]


def test_minimum_jerk_profile() -> None:
    s, ds, dds = minimum_jerk(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(ds, [0.0, 1.875, 0.0])
    np.testing.assert_allclose(dds, [0.0, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("which", ["base", "ee"])
def test_vector_derivatives_match_finite_differences(which: str) -> None:
    traj = getattr(_s2(), which)
    times = _times_off_knots(traj, seed=0)
    _assert_derivatives_match(traj.evaluate, times)


def test_yaw_and_yaw_vector_derivatives_match_finite_differences() -> None:
    yaw = _s2().yaw
    times = _times_off_knots(yaw.trajectory, seed=1)
    _assert_derivatives_match(yaw.evaluate, times)
    _assert_derivatives_match(yaw.vector, times)


def test_zero_velocity_and_acceleration_at_set_points() -> None:
    for traj in (_s2().base, _s2().ee, _s2().yaw.trajectory):
        values = [traj.start, *(s.target for s in traj.segments)]
        for k, seg in enumerate(traj.segments):
            for t, expected in ((seg.t_start, values[k]), (seg.t_end, values[k + 1])):
                x, dx, ddx = traj.evaluate(t)
                np.testing.assert_allclose(x, expected, atol=1e-12)
                np.testing.assert_allclose(dx, 0.0, atol=1e-12)
                np.testing.assert_allclose(ddx, 0.0, atol=1e-12)


def test_holds_before_between_and_after_segments() -> None:
    traj = QuinticTrajectory([1.0, -2.0], [([3.0, 0.0], 1.0, 2.0), ([0.0, 5.0], 4.0, 6.0)])
    holds = (([-5.0, 0.0, 0.999], [1.0, -2.0]), ([2.0, 3.0, 3.999], [3.0, 0.0]), ([6.0, 100.0], [0.0, 5.0]))
    for times, expected in holds:
        x, dx, ddx = traj.evaluate(np.array(times))
        np.testing.assert_allclose(x, np.broadcast_to(expected, x.shape))
        assert np.all(dx == 0.0) and np.all(ddx == 0.0)
    # Mid-segment it actually moves (the hold test above must not pass for a constant trajectory).
    assert traj.evaluate(1.5)[0] == pytest.approx([2.0, -1.0])


def test_vectorised_matches_scalar_and_shapes() -> None:
    traj = _s2().ee
    times = np.linspace(0.0, 40.0, 37)
    batch = traj.evaluate(times)
    assert all(b.shape == (37, 3) for b in batch)
    for i, t in enumerate(times):
        single = traj.evaluate(float(t))
        assert all(s.shape == (3,) for s in single)
        for b, s in zip(batch, single, strict=True):
            np.testing.assert_allclose(b[i], s, rtol=0, atol=1e-15)


def test_segments_may_be_given_as_dataclasses_and_constant_trajectory_holds() -> None:
    traj = QuinticTrajectory(0.0, [Segment(np.array([2.0]), 0.0, 1.0)])
    assert traj.evaluate(0.5)[0] == pytest.approx([1.0])
    const = QuinticTrajectory([1.0, 2.0, 3.0])
    x, dx, ddx = const.evaluate(np.array([0.0, 7.0]))
    np.testing.assert_allclose(x, [[1.0, 2.0, 3.0]] * 2)
    assert not dx.any() and not ddx.any()


@pytest.mark.parametrize(
    ("segments", "match"),
    [
        ([([1.0], 0.0, 2.0), ([2.0], 1.0, 3.0)], r"^segment 1: starts at 1\.0 s, before segment 0 ends"),
        ([([1.0], 5.0, 6.0), ([2.0], 0.0, 1.0)], r"^segment 1: starts at 0\.0 s"),
        ([([1.0], 0.0, 1.0), ([2.0], 3.0, 3.0)], r"^segment 1: t_end \(3\.0 s\) must be > t_start"),
        ([([1.0], 2.0, 1.0)], r"^segment 0: t_end"),
        ([([1.0], 0.0, 1.0), ([1.0, 2.0], 2.0, 3.0)], r"^segment 1: target has shape \(2,\)"),
        ([([np.nan], 0.0, 1.0)], r"^segment 0: target and times must be finite"),
    ],
)
def test_bad_segments_raise_naming_the_segment(segments: list, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        QuinticTrajectory([0.0], segments)
    assert "\n" not in str(info.value)


def test_touching_segments_are_allowed() -> None:
    traj = QuinticTrajectory(0.0, [(1.0, 0.0, 1.0), (3.0, 1.0, 2.0)])
    assert traj.evaluate(2.0)[0] == pytest.approx([3.0])


def test_yaw_vector_convention_unit_norm_and_paper_kinematics() -> None:
    rng = np.random.default_rng(2)
    psi, dpsi, ddpsi = rng.uniform(-4.0, 4.0, (3, 50))
    x, dx, ddx = yaw_vector(psi, dpsi, ddpsi)
    np.testing.assert_allclose(np.linalg.norm(x, axis=1), 1.0, atol=1e-14)
    for i in range(psi.size):
        # X_psi,d = R_d^T e1 with R_d = Rz(psi): the world x axis in the desired base frame.
        np.testing.assert_allclose(x[i], rot_z(psi[i]).T @ E1, atol=1e-14)
        # Paper's task kinematics with omega_d = dpsi e3: dX = S(X) omega, ddX = S(X) domega + S(omega)^2 X.
        omega, domega = dpsi[i] * E3, ddpsi[i] * E3
        np.testing.assert_allclose(dx[i], skew(x[i]) @ omega, atol=1e-12)
        np.testing.assert_allclose(ddx[i], skew(x[i]) @ domega + skew(omega) @ skew(omega) @ x[i], atol=1e-12)
    assert yaw_vector(0.3, 0.0, 0.0)[0] == pytest.approx([np.cos(0.3), -np.sin(0.3), 0.0])


def test_yaw_trajectory_is_scalar() -> None:
    with pytest.raises(ValueError, match="yaw must be a scalar"):
        YawTrajectory([0.0, 1.0])
    psi, dpsi, ddpsi = YawTrajectory(0.0, [(1.0, 0.0, 2.0)]).evaluate(1.0)
    assert psi.shape == () and psi == pytest.approx(0.5) and ddpsi == pytest.approx(0.0, abs=1e-12)


def test_task_reference_at_bundles_everything() -> None:
    ref = _s2()
    sample = ref.at(7.0)
    np.testing.assert_allclose(sample.base_pos, ref.base.evaluate(7.0)[0])
    np.testing.assert_allclose(sample.yaw, ref.yaw.evaluate(7.0)[0])
    np.testing.assert_allclose(sample.x_psi_ddot, ref.yaw.vector(7.0)[2])
    np.testing.assert_allclose(sample.ee_acc, ref.ee.evaluate(7.0)[2])
    batch = ref.at(np.linspace(0.0, 40.0, 11))
    assert batch.base_pos.shape == (11, 3) and batch.yaw.shape == (11,) and batch.x_psi.shape == (11, 3)
    with pytest.raises(AttributeError):
        sample.yaw = 1.0  # type: ignore[misc]


def test_bundled_scenarios() -> None:
    s1 = _bundled("s1-setpoint")
    start, done = s1.at(0.0), s1.at(3.0)
    np.testing.assert_allclose(start.ee_pos, EE_HOME)
    np.testing.assert_allclose(done.ee_pos, [0.25, 0.05, -0.33])
    assert start.yaw == 0.0 and done.yaw == pytest.approx(0.3)
    np.testing.assert_allclose(s1.at(np.array([0.0, 1.5, 20.0])).base_pos, [[0.0, 0.0, 1.0]] * 3)

    s2 = _s2()
    expected = {
        9.0: ((1.0, 0.0, 1.5), np.pi / 4, EE_HOME),
        13.0: ((1.0, 0.0, 1.5), np.pi / 4, (0.30, -0.08, -0.25)),
        19.0: ((1.0, 1.0, 1.5), np.pi / 2, (0.30, -0.08, -0.25)),
        23.0: ((1.0, 1.0, 1.5), np.pi / 2, (0.22, 0.0, -0.36)),
        29.0: ((0.0, 1.0, 1.0), 0.0, (0.22, 0.0, -0.36)),
        33.0: ((0.0, 1.0, 1.0), 0.0, (0.26, 0.08, -0.30)),
        40.0: ((0.0, 0.0, 1.0), 0.0, EE_HOME),
    }
    for t, (base, yaw, ee) in expected.items():
        sample = s2.at(t)
        np.testing.assert_allclose(sample.base_pos, base, atol=1e-12)
        assert sample.yaw == pytest.approx(yaw, abs=1e-12)
        np.testing.assert_allclose(sample.ee_pos, ee, atol=1e-12)


def test_task_reference_requires_3d_positions() -> None:
    with pytest.raises(ValueError, match="ee trajectory must be 3-dimensional"):
        TaskReference(QuinticTrajectory([0.0, 0.0, 1.0]), YawTrajectory(0.0), QuinticTrajectory([0.0, 0.0]))
