"""Navigation filter (velocity-aided attitude observer + position/velocity CF): docs/estimation.md#verification
(T1.1-T1.4).

Sensors are the MATLAB-semantics models of :mod:`aeroarm.sensors` with the paper's parameters, fed with
exact kinematics. Error metrics: roll/pitch = the x and y components of so3_log(R^T R_hat) (body frame), each
axis's RMS checked (the larger of the two is reported); yaw = wrapped yaw(R_hat) - yaw(R); horizontal position
per world axis (x, y). These per-axis definitions reproduce the table of docs/estimation.md#expected-accuracy
(e.g. gravity-only 36 mrad / 25 cm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from pydantic import ValidationError

from aeroarm.conventions import E3, GRAVITY, rpy_to_matrix, so3_log, wrap_angle
from aeroarm.estimation import EstimatorConfig, NavigationFilter
from aeroarm.sensors import GNSS, IMU, AccelerometerParams, GNSSConfig, GyroscopeParams, IMUConfig

IMU_RATE, GNSS_RATE = 200.0, 10.0
TICKS_PER_FIX = int(IMU_RATE / GNSS_RATE)
INITIAL_TILT_ERROR = rpy_to_matrix(np.deg2rad([5.0, -5.0, 0.0]))  # roll +5 deg, pitch -5 deg
EXACT_GNSS = GNSSConfig(horizontal_position_accuracy=0.0, vertical_position_accuracy=0.0, velocity_accuracy=0.0)


@dataclass(frozen=True)
class Trajectory:
    """Exact kinematics sampled at the IMU rate: world ENU positions/velocities/accelerations, base-to-world
    rotations and body angular velocities."""

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray


def _circle_kinematics(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """T1.2: p = [sin 0.8t, cos 0.8t - 1, 0.3 sin 0.5t]; attitude from the thrust direction, psi = 0.3 sin 0.2t."""
    s, c = np.sin(0.8 * t), np.cos(0.8 * t)
    p = np.stack([s, c - 1.0, 0.3 * np.sin(0.5 * t)], axis=-1)
    v = np.stack([0.8 * c, -0.8 * s, 0.15 * np.cos(0.5 * t)], axis=-1)
    a = np.stack([-0.64 * s, -0.64 * c, -0.075 * np.sin(0.5 * t)], axis=-1)
    psi = 0.3 * np.sin(0.2 * t)
    z_b = a + GRAVITY * E3
    z_b /= np.linalg.norm(z_b, axis=-1, keepdims=True)
    x_c = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=-1)
    y_b = np.cross(z_b, x_c)
    y_b /= np.linalg.norm(y_b, axis=-1, keepdims=True)
    return p, v, a, np.stack([np.cross(y_b, z_b), y_b, z_b], axis=-1)


def circle(duration: float = 60.0) -> Trajectory:
    t = np.arange(int(round(duration * IMU_RATE)) + 1) / IMU_RATE
    p, v, a, rotation = _circle_kinematics(t)
    h = 1e-5  # central difference of R(t): omega_B = vee(R^T Rdot), error O(h^2)
    r_dot = (_circle_kinematics(t + h)[3] - _circle_kinematics(t - h)[3]) / (2.0 * h)
    w = np.einsum("tji,tjk->tik", rotation, r_dot)
    omega = 0.5 * np.stack([w[:, 2, 1] - w[:, 1, 2], w[:, 0, 2] - w[:, 2, 0], w[:, 1, 0] - w[:, 0, 1]], axis=-1)
    return Trajectory(t, p, v, a, rotation, omega)


def hover(duration: float = 60.0, rotation: np.ndarray = np.eye(3)) -> Trajectory:
    """At rest at (0, 0, 1) m with a constant attitude (level by default)."""
    t = np.arange(int(round(duration * IMU_RATE)) + 1) / IMU_RATE
    zeros = np.zeros((len(t), 3))
    p = zeros + [0.0, 0.0, 1.0]
    return Trajectory(t, p, zeros, zeros, np.broadcast_to(rotation, (len(t), 3, 3)).copy(), zeros)


@dataclass(frozen=True)
class Run:
    """Per-IMU-tick estimation errors and bias estimates of one simulation."""

    t: np.ndarray
    body_error: np.ndarray  # (N, 3) so3_log(R^T R_hat)
    yaw_error: np.ndarray
    position_error: np.ndarray
    gyro_bias: np.ndarray
    accel_bias: np.ndarray

    def rms(self, t_from: float) -> dict[str, float]:
        m = self.t >= t_from
        rp = np.sqrt(np.mean(self.body_error[m, :2] ** 2, axis=0))
        pos = np.sqrt(np.mean(self.position_error[m, :2] ** 2, axis=0))
        return {
            "roll_pitch": float(rp.max()),
            "yaw": float(np.sqrt(np.mean(self.yaw_error[m] ** 2))),
            "position_xy": float(pos.max()),
        }


def simulate(
    traj: Trajectory,
    config: EstimatorConfig,
    seed: int,
    initial_error: np.ndarray = np.eye(3),
    imu_config: IMUConfig = IMUConfig(),
    gnss_config: GNSSConfig = GNSSConfig(),
) -> Run:
    """Feed the sensors with ``traj``, run the filter from the first GNSS fix (R_hat0 = R0 @ initial_error)."""
    rng = np.random.default_rng(seed)
    imu, gnss = IMU(imu_config, rng), GNSS(gnss_config, rng)
    accel, gyro = imu.measure_sequence(traj.rotation, traj.omega, traj.a)
    fixes = {k: gnss.measure(traj.p[k], traj.v[k]) for k in range(0, len(traj.t), TICKS_PER_FIX)}
    nav = NavigationFilter(config, IMU_RATE, GNSS_RATE, traj.rotation[0] @ initial_error, *fixes[0])
    n = len(traj.t)
    r_hat, p_hat, b_hat, ba_hat = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        nav.step(accel[k], gyro[k], fixes[k] if k > 0 and k in fixes else None)
        r_hat[k], p_hat[k], b_hat[k], ba_hat[k] = nav.rotation, nav.position, nav.gyro_bias, nav.accel_bias
    body_error = np.array([so3_log(traj.rotation[k].T @ r_hat[k]) for k in range(n)])
    yaw_hat = np.arctan2(r_hat[:, 1, 0], r_hat[:, 0, 0])
    yaw_error = wrap_angle(yaw_hat - np.arctan2(traj.rotation[:, 1, 0], traj.rotation[:, 0, 0]))
    return Run(traj.t, body_error, yaw_error, p_hat - traj.p, b_hat, ba_hat)


def _quiet_imu(**gyro_overrides: object) -> IMUConfig:
    quiet = dict(noise_density=0.0, bias_instability=0.0, resolution=0.0)
    return IMUConfig(
        accelerometer=AccelerometerParams(**quiet), gyroscope=GyroscopeParams(**{**quiet, **gyro_overrides})
    )


@pytest.fixture(scope="module")
def circle_traj() -> Trajectory:
    return circle()


@pytest.fixture(scope="module")
def hover_traj() -> Trajectory:
    return hover()


# --- T1.1 - T1.4 ---------------------------------------------------------------------------------------------


def test_t11_static(hover_traj: Trajectory) -> None:
    """T1.1: level at rest, zero initial error: roll/pitch RMS (10-60 s) < 1.5 mrad; |yaw(60)-yaw(0)| < 2 mrad."""
    run = simulate(hover_traj, EstimatorConfig(), seed=11)
    stats = run.rms(10.0)
    assert stats["roll_pitch"] < 1.5e-3, stats
    assert abs(run.yaw_error[-1] - run.yaw_error[0]) < 2e-3


@pytest.mark.parametrize("seed", [1, 2])
def test_t12_accelerated_flight(circle_traj: Trajectory, seed: int) -> None:
    """T1.2: circle with 5 deg roll/pitch initial error: roll/pitch < 3 mrad, yaw < 10 mrad, xy position < 3 cm
    (RMS over 20-60 s)."""
    stats = simulate(circle_traj, EstimatorConfig(), seed, INITIAL_TILT_ERROR).rms(20.0)
    assert stats["roll_pitch"] < 3e-3, stats
    assert stats["yaw"] < 10e-3, stats
    assert stats["position_xy"] < 0.03, stats


def test_t12_gravity_reference_is_ten_times_worse(circle_traj: Trajectory) -> None:
    """T1.2: the same run with a_I_hat := g e3 (Mahony) is >= 10x worse on roll/pitch."""
    aided = simulate(circle_traj, EstimatorConfig(), 1, INITIAL_TILT_ERROR).rms(20.0)
    mahony = simulate(circle_traj, EstimatorConfig(reference="gravity"), 1, INITIAL_TILT_ERROR).rms(20.0)
    assert mahony["roll_pitch"] > 10.0 * aided["roll_pitch"], (aided, mahony)


def test_t13_accelerometer_sign() -> None:
    """T1.3: a MATLAB-convention accelerometer at rest reads -g e3; the filter's a_m must be +9.81 e3 +- 0.05."""
    imu = IMU(IMUConfig(), np.random.default_rng(13))
    accel, gyro = imu.measure(np.eye(3), np.zeros(3), np.zeros(3))
    assert accel[2] == pytest.approx(-GRAVITY, abs=0.05)
    nav = NavigationFilter(EstimatorConfig(), IMU_RATE, GNSS_RATE, np.eye(3), np.zeros(3), np.zeros(3))
    nav.update_imu(accel, gyro)
    np.testing.assert_allclose(nav.specific_force, GRAVITY * E3, atol=0.05)


@pytest.mark.parametrize(("k_r", "stable"), [(2.0, False), (0.5, True)])
def test_t14_position_only_innovation(circle_traj: Trajectory, k_r: float, stable: bool) -> None:
    """T1.4: k_v = 0 with k_R = 2 diverges (roll/pitch RMS > 0.1 rad); with k_R = 0.5 converges (< 5 mrad)."""
    stats = simulate(circle_traj, EstimatorConfig(k_v=0.0, k_R=k_r), 1, INITIAL_TILT_ERROR).rms(20.0)
    if stable:
        assert stats["roll_pitch"] < 5e-3, stats
    else:
        assert stats["roll_pitch"] > 0.1, stats


# --- Consistency, biases, determinism --------------------------------------------------------------------------


def test_noise_free_truth_is_a_fixed_point() -> None:
    """Ideal sensors, exact initial state: the estimate stays on the truth up to the 5 ms zero-order hold."""
    traj = circle(20.0)
    run = simulate(traj, EstimatorConfig(), 0, imu_config=_quiet_imu(), gnss_config=EXACT_GNSS)
    assert np.max(np.abs(run.body_error)) < 1e-3
    assert np.max(np.abs(run.position_error)) < 5e-3


def test_gyro_bias_is_estimated_and_z_frozen() -> None:
    """Constant gyro bias b, at rest with a tilted attitude: (1b) with Pi = diag(1, 1, 0) keeps b_hat_z = 0 and
    converges to the point where b - b_hat is parallel to a_m (the unobservable direction), i.e.
    b_hat_xy = b_xy - (b_z / a_z) a_xy (here k_b = 0.2 to converge within 60 s)."""
    rotation = rpy_to_matrix([0.25, -0.15, 0.4])
    bias = np.array([0.01, -0.005, 0.004])
    run = simulate(
        hover(60.0, rotation),
        EstimatorConfig(k_b=0.2),
        3,
        imu_config=_quiet_imu(constant_bias=tuple(bias)),
        gnss_config=EXACT_GNSS,  # isolates the bias dynamics from GNSS noise
    )
    a_body = rotation.T @ (GRAVITY * E3)
    expected_xy = bias[:2] - bias[2] / a_body[2] * a_body[:2]
    assert np.all(run.gyro_bias[:, 2] == 0.0)
    np.testing.assert_allclose(run.gyro_bias[-1, :2], expected_xy, rtol=0.01)
    assert np.max(np.abs(expected_xy - bias[:2])) > 0.05 * np.max(np.abs(bias[:2]))  # the test can tell


def test_accel_bias_is_estimated(hover_traj: Trajectory) -> None:
    """Vertical accelerometer bias at hover is observable through GNSS position: ba_hat_z -> ba_z with k_ba > 0."""
    bias_z = 0.1  # physical specific force bias; the MATLAB-sign reading carries -0.1
    imu_cfg = IMUConfig(accelerometer=AccelerometerParams(constant_bias=(0.0, 0.0, -bias_z)))
    run = simulate(hover_traj, EstimatorConfig(k_ba=0.3), 4, imu_config=imu_cfg)
    assert run.accel_bias[-1, 2] == pytest.approx(bias_z, abs=0.01)
    assert abs(run.position_error[-1, 2]) < 0.05


def test_determinism(hover_traj: Trajectory) -> None:
    short = Trajectory(*(getattr(hover_traj, f)[:2000] for f in ("t", "p", "v", "a", "rotation", "omega")))
    a, b = simulate(short, EstimatorConfig(), 9), simulate(short, EstimatorConfig(), 9)
    np.testing.assert_array_equal(a.body_error, b.body_error)
    np.testing.assert_array_equal(a.position_error, b.position_error)


def test_outputs_and_free_fall_guard() -> None:
    """Pure inertial prediction is exact for constant inputs; omega_hat = w_m - b_hat; R_hat stays orthonormal;
    a_m ~ 0 (free fall) skips the attitude innovation (|a_m| guard, docs/estimation.md#normalise-the-innovation)."""
    nav = NavigationFilter(
        EstimatorConfig(), IMU_RATE, GNSS_RATE, np.eye(3), np.zeros(3), np.zeros(3), gyro_bias0=[0.01, 0.0, 0.0]
    )
    w = np.array([0.2, -0.1, 0.3])
    n = 401
    for _ in range(n):
        nav.step(np.zeros(3), w)  # MATLAB-sign reading 0: free fall
    t = (n - 1) / IMU_RATE
    np.testing.assert_allclose(nav.velocity, [0.0, 0.0, -GRAVITY * t], atol=1e-12)
    np.testing.assert_allclose(nav.position, [0.0, 0.0, -0.5 * GRAVITY * t**2], atol=1e-12)
    np.testing.assert_allclose(nav.angular_velocity, w - [0.01, 0.0, 0.0])
    np.testing.assert_allclose(nav.rotation.T @ nav.rotation, np.eye(3), atol=1e-12)
    rotation_before = nav.rotation
    nav.update_gnss(np.ones(3), np.ones(3))
    np.testing.assert_array_equal(nav.rotation, rotation_before)
    np.testing.assert_array_equal(nav.gyro_bias, [0.01, 0.0, 0.0])
    assert np.all(np.isfinite(nav.position))


# --- Configuration ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"k_R": 0.0}, "k_R"),
        ({"k_v": -0.3}, "k_v"),
        ({"k_pv": -1.0}, "k_pv"),
        ({"k_b": -0.02}, "k_b"),
        ({"k_ba": -1.0}, "k_ba"),
        ({"reference": "magnetometer"}, "reference"),
        ({"k_r": 1.0}, "k_r"),
        ({"k_p": 0.0, "k_v": 0.0}, "k_p"),
        ({"reorthonormalize_every": 0}, "reorthonormalize_every"),
    ],
)
def test_bad_estimator_config(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ValidationError) as excinfo:
        EstimatorConfig(**kwargs)  # type: ignore[arg-type]
    assert field in str(excinfo.value)


def test_discrete_gain_guard() -> None:
    with pytest.raises(ValueError, match="k_pv"):
        NavigationFilter(EstimatorConfig(k_pv=20.0), IMU_RATE, GNSS_RATE, np.eye(3), np.zeros(3), np.zeros(3))
