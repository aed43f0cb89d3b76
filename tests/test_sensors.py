"""Sensor models against MATLAB semantics and theory: docs/sensing.md#verification (T2.1-T2.4), encoders and the
joint-velocity filter, config validation."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from pydantic import ValidationError

from aeroarm.conventions import GRAVITY, rpy_to_matrix
from aeroarm.sensors import (
    GNSS,
    IMU,
    AccelerometerParams,
    Encoder,
    EncoderConfig,
    GNSSConfig,
    GyroscopeParams,
    IMUConfig,
    JointVelocityFilter,
    JointVelocityFilterConfig,
    check_rates,
    quantize,
    specific_force,
)

N_STATIC = 120_000
FS = 200.0


def _static_readings(config: IMUConfig, seed: int, n: int = N_STATIC) -> tuple[np.ndarray, np.ndarray]:
    """Readings of a level IMU at rest (R = I, omega = 0, pddot = 0)."""
    imu = IMU(config, np.random.default_rng(seed))
    return imu.measure_sequence(np.broadcast_to(np.eye(3), (n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3)))


def _quantized_gaussian_std(sigma: float, step: float, mean: float = 0.0) -> float:
    """Exact std of step*round(X/step), X ~ N(mean, sigma^2)."""
    phi = lambda x: 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))  # noqa: E731
    centre, half_width = round(mean / step), int(10 * sigma / step) + 3
    m1 = m2 = 0.0
    for k in range(centre - half_width, centre + half_width + 1):
        p = phi(((k + 0.5) * step - mean) / sigma) - phi(((k - 0.5) * step - mean) / sigma)
        m1 += k * step * p
        m2 += (k * step) ** 2 * p
    return math.sqrt(m2 - m1 * m1)


def _lag1(x: np.ndarray) -> float:
    x = x - x.mean()
    return float(np.dot(x[1:], x[:-1]) / np.dot(x, x))


def _noise_free_imu_config(mount: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> IMUConfig:
    quiet = dict(noise_density=0.0, bias_instability=0.0, resolution=0.0)
    return IMUConfig(
        accelerometer=AccelerometerParams(**quiet), gyroscope=GyroscopeParams(**quiet), mount_position=mount
    )


# --- IMU ---------------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_t21_static_noise_statistics() -> None:
    """T2.1: per-axis std within 2 % of sqrt(sigma_W^2 + 4/3 B^2 + Delta^2/12); accel-z mean -9.81 +- 1e-4."""
    cfg = IMUConfig()
    accel, gyro = _static_readings(cfg, seed=21)
    for params, readings in ((cfg.accelerometer, accel), (cfg.gyroscope, gyro)):
        sigma_white = params.noise_density * math.sqrt(FS / 2.0)  # double-sided bandwidth
        sigma_pre = math.hypot(sigma_white, math.sqrt(4.0 / 3.0) * params.bias_instability)
        sheppard = math.sqrt(sigma_pre**2 + params.resolution**2 / 12.0)
        exact = _quantized_gaussian_std(sigma_pre, params.resolution)
        std = readings.std(axis=0)
        assert np.all(np.abs(std / sheppard - 1.0) < 0.02), (std, sheppard)
        # Tighter: the pre-quantisation signal is Gaussian, so its quantised std is known exactly.
        assert np.all(np.abs(std / exact - 1.0) < 0.005), (std, exact)
    assert abs(accel[:, 2].mean() + GRAVITY) < 1e-4
    assert np.all(np.abs(accel[:, :2].mean(axis=0)) < 1e-4)


@pytest.mark.parametrize("sensor", ["accelerometer", "gyroscope"])
@pytest.mark.slow
def test_t22_bias_instability_is_ar1(sensor: str) -> None:
    """T2.2: BI-only triad, std = 1.155 B +- 2 %, lag-1 autocorrelation 0.5 +- 0.01."""
    bias_instability = 1e-3 if sensor == "accelerometer" else 2e-4
    params = dict(noise_density=0.0, resolution=0.0, bias_instability=bias_instability)
    cfg = IMUConfig(**{sensor: (AccelerometerParams if sensor == "accelerometer" else GyroscopeParams)(**params)})
    accel, gyro = _static_readings(cfg, seed=22)
    readings = accel if sensor == "accelerometer" else gyro
    readings = readings - readings.mean(axis=0)
    std = readings.std(axis=0)
    assert np.all(np.abs(std / (math.sqrt(4.0 / 3.0) * bias_instability) - 1.0) < 0.02), std
    for axis in range(3):
        assert abs(_lag1(readings[:, axis]) - 0.5) < 0.01


def test_t23_resolution_and_saturation() -> None:
    """T2.3: outputs are integer multiples of Resolution; saturate before quantising."""
    cfg = IMUConfig()
    rng = np.random.default_rng(23)
    imu = IMU(cfg, rng)
    n = 2000
    rotations = np.stack([rpy_to_matrix(rng.uniform(-0.5, 0.5, 3)) for _ in range(n)])
    accel, gyro = imu.measure_sequence(rotations, rng.normal(0.0, 2.0, (n, 3)), rng.normal(0.0, 3.0, (n, 3)))
    for readings, res in ((accel, cfg.accelerometer.resolution), (gyro, cfg.gyroscope.resolution)):
        lsb = readings / res
        assert np.max(np.abs(lsb - np.round(lsb))) < 1e-9
    # Over range: pddot_x = -200 -> specific force -200 -> MATLAB-sign input +200 -> +156.908286 (> range).
    accel_hi, gyro_lo = imu.measure(np.eye(3), np.array([-40.0, 40.0, 0.0]), np.array([-200.0, 200.0, 0.0]))
    assert accel_hi[0] == pytest.approx(156.908286, abs=1e-9)
    assert accel_hi[1] == pytest.approx(-156.908286, abs=1e-9)
    assert gyro_lo[0] == pytest.approx(-34.90644, abs=1e-9)
    assert gyro_lo[1] == pytest.approx(34.90644, abs=1e-9)


def test_frames_accel_sign_and_body_rate() -> None:
    """Noise-free IMU: accel = -R^T (pddot + g e3) (MATLAB sign), gyro = omega_B unrotated
    (docs/sensing.md#orientation-and-rate-inputs)."""
    imu = IMU(_noise_free_imu_config(), np.random.default_rng(0))
    r = rpy_to_matrix([0.3, -0.2, 1.1])
    omega, pddot = np.array([0.1, -0.4, 0.7]), np.array([0.5, -1.0, 2.0])
    accel, gyro = imu.measure(r, omega, pddot)
    np.testing.assert_allclose(accel, -r.T @ (pddot + [0.0, 0.0, GRAVITY]), atol=1e-12)
    np.testing.assert_allclose(gyro, omega, atol=1e-15)
    np.testing.assert_allclose(specific_force(imu.measure(np.eye(3), np.zeros(3), np.zeros(3))[0]), [0, 0, GRAVITY])


def test_mount_offset_lever_arm() -> None:
    """Accelerometer at r (base frame) sees pddot_B + R (omegadot x r + omega x (omega x r))."""
    r_mount = np.array([0.1, -0.05, 0.02])
    imu = IMU(_noise_free_imu_config(tuple(r_mount)), np.random.default_rng(0))
    rot = rpy_to_matrix([0.1, 0.2, -0.3])
    omega, omega_dot = np.array([0.5, -1.0, 3.0]), np.array([2.0, 0.0, -1.0])
    accel, _ = imu.measure(rot, omega, np.zeros(3), omega_dot)
    expected = rot.T @ [0.0, 0.0, GRAVITY] + np.cross(omega_dot, r_mount) + np.cross(omega, np.cross(omega, r_mount))
    np.testing.assert_allclose(-accel, expected, atol=1e-12)


def test_imu_determinism_and_sequence_equals_steps() -> None:
    """Same seed -> same readings; measure_sequence over T samples == T calls of measure."""
    rng_traj = np.random.default_rng(5)
    n = 300
    rotations = np.stack([rpy_to_matrix(rng_traj.uniform(-1, 1, 3)) for _ in range(n)])
    omegas, accs = rng_traj.normal(size=(n, 3)), rng_traj.normal(size=(n, 3))
    cfg = IMUConfig(accelerometer=AccelerometerParams(random_walk=1e-3), gyroscope=GyroscopeParams(random_walk=1e-4))
    seq_a, seq_g = IMU(cfg, np.random.default_rng(7)).measure_sequence(rotations, omegas, accs)
    again_a, again_g = IMU(cfg, np.random.default_rng(7)).measure_sequence(rotations, omegas, accs)
    np.testing.assert_array_equal(seq_a, again_a)
    np.testing.assert_array_equal(seq_g, again_g)
    imu = IMU(cfg, np.random.default_rng(7))
    steps = [imu.measure(rotations[k], omegas[k], accs[k]) for k in range(n)]
    np.testing.assert_allclose(np.array([s[0] for s in steps]), seq_a, atol=1e-12)
    np.testing.assert_allclose(np.array([s[1] for s in steps]), seq_g, atol=1e-12)
    other_a, _ = IMU(cfg, np.random.default_rng(8)).measure_sequence(rotations, omegas, accs)
    assert not np.array_equal(other_a, seq_a)


@pytest.mark.slow
def test_random_walk_variance_grows_linearly() -> None:
    """RandomWalk K: cumulative sum with step std K / sqrt(Fs/2) (double-sided), docs/sensing.md#noise-terms."""
    k_rw, n_steps, n_runs = 1e-3, 400, 300
    quiet = dict(noise_density=0.0, bias_instability=0.0, resolution=0.0)
    cfg = IMUConfig(gyroscope=GyroscopeParams(**quiet, random_walk=k_rw))
    rng = np.random.default_rng(11)
    finals = np.array(
        [
            IMU(cfg, rng).measure_sequence(
                np.broadcast_to(np.eye(3), (n_steps, 3, 3)), np.zeros((n_steps, 3)), np.zeros((n_steps, 3))
            )[1][-1]
            for _ in range(n_runs)
        ]
    )
    expected = k_rw / math.sqrt(FS / 2.0) * math.sqrt(n_steps)
    assert abs(finals.std() / expected - 1.0) < 0.06  # 900 samples: relative SE of the std ~2.4 %


# --- GNSS --------------------------------------------------------------------------------------------------


def test_t24_gauss_markov_white_limit() -> None:
    """T2.4a: DecayFactor = 0 -> stationary position std sqrt(2) sigma = 0.0283 +- 3 %."""
    gnss = GNSS(GNSSConfig(decay_factor=0.0), np.random.default_rng(24), batch_size=5000)
    errors = np.concatenate([gnss.measure(np.zeros(3), np.zeros(3))[0] for _ in range(4)])
    std = errors.std(axis=0)
    assert np.all(np.abs(std / (math.sqrt(2.0) * 0.02) - 1.0) < 0.03), std


@pytest.mark.slow
def test_t24_gauss_markov_ensemble_growth() -> None:
    """T2.4b: 400 receivers from e_0 = 0; ensemble std at 60 s = 0.0167 +- 10 % (sigma sqrt(2/(1+k)(1-k^2n)))."""
    cfg = GNSSConfig()
    gnss = GNSS(cfg, np.random.default_rng(240), batch_size=400)
    n_fixes = int(round(60.0 * cfg.rate_hz)) + 1  # fixes at t = 0, 0.1, ..., 60 s
    for _ in range(n_fixes):
        p_meas, _ = gnss.measure(np.array([1.0, 2.0, 3.0]), np.zeros(3))
    std = (p_meas - [1.0, 2.0, 3.0]).std(axis=0)
    k = cfg.decay_factor
    theory = 0.02 * math.sqrt(2.0 / (1.0 + k) * (1.0 - k ** (2 * n_fixes)))
    assert theory == pytest.approx(0.0167, abs=2e-4)
    assert np.all(np.abs(std / 0.0167 - 1.0) < 0.10), std
    np.testing.assert_allclose(gnss.position_error, p_meas - [1.0, 2.0, 3.0])


def test_t24_velocity_speed_course_model() -> None:
    """T2.4c: v = [0, 2, 0] (north) -> mean v_N = 2.063 +- 0.003, std 0.033; tiny cross-track; v_z Gaussian."""
    gnss = GNSS(GNSSConfig(), np.random.default_rng(241), batch_size=20_000)
    _, v_meas = gnss.measure(np.zeros(3), np.array([0.0, 2.0, 0.0]))
    assert abs(v_meas[:, 1].mean() - 2.063) < 0.003
    assert v_meas[:, 1].std() == pytest.approx(0.05 * math.sqrt(2.0 - math.pi / 2.0), rel=0.05)  # 0.0328
    assert v_meas[:, 0].std() < 2e-3  # course sigma = 0.025 deg -> ~0.9 mm/s cross-track
    assert v_meas[:, 2].std() == pytest.approx(0.05, rel=0.03)
    assert abs(v_meas[:, 2].mean()) < 3 * 0.05 / math.sqrt(20_000)


def test_gnss_zero_speed_uniform_course() -> None:
    """At zero ground speed the course is uniform: no preferred direction; |v_h| is Rayleigh(sigma_v)."""
    gnss = GNSS(GNSSConfig(), np.random.default_rng(242), batch_size=20_000)
    _, v_meas = gnss.measure(np.zeros(3), np.zeros(3))
    speed = np.hypot(v_meas[:, 0], v_meas[:, 1])
    assert speed.mean() == pytest.approx(0.05 * math.sqrt(math.pi / 2.0), rel=0.02)
    assert np.all(np.abs(v_meas[:, :2].mean(axis=0)) < 4 * 0.05 / math.sqrt(20_000))  # each axis has std sigma_v
    quadrant = np.floor(np.arctan2(v_meas[:, 0], v_meas[:, 1]) / (np.pi / 2)).astype(int) % 4
    quadrant_counts = np.bincount(quadrant, minlength=4)
    np.testing.assert_allclose(quadrant_counts / 20_000, 0.25, atol=0.015)


def test_gnss_gaussian_model() -> None:
    """model="gaussian": white position noise (0.02, 0.02, vert) and white velocity noise, zero mean."""
    cfg = GNSSConfig(model="gaussian", vertical_position_accuracy=0.04)
    gnss = GNSS(cfg, np.random.default_rng(243), batch_size=20_000)
    p_meas, v_meas = gnss.measure(np.array([1.0, 0.0, 0.0]), np.array([0.0, 2.0, 0.0]))
    np.testing.assert_allclose((p_meas - [1.0, 0.0, 0.0]).std(axis=0), [0.02, 0.02, 0.04], rtol=0.03)
    np.testing.assert_allclose((v_meas - [0.0, 2.0, 0.0]).std(axis=0), [0.05] * 3, rtol=0.03)
    assert np.all(np.abs((v_meas - [0.0, 2.0, 0.0]).mean(axis=0)) < 4 * 0.05 / math.sqrt(20_000))


def test_gnss_determinism() -> None:
    def run(seed: int) -> np.ndarray:
        gnss = GNSS(GNSSConfig(), np.random.default_rng(seed))
        return np.array([np.concatenate(gnss.measure([0.0, k * 0.1, 1.0], [0.0, 1.0, 0.0])) for k in range(50)])

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


# --- Encoders and joint-velocity filter ----------------------------------------------------------------------


def test_encoder_quantization_half_away_from_zero() -> None:
    enc = Encoder(EncoderConfig())
    assert enc.step == pytest.approx(2 * math.pi / 4096)
    np.testing.assert_array_equal(quantize([0.5, -0.5, 1.5, -2.5, 0.49], 1.0), [1.0, -1.0, 2.0, -3.0, 0.0])
    q = np.random.default_rng(1).uniform(-math.pi, math.pi, 10_000)
    q_m = enc.measure(q)
    assert np.max(np.abs(q_m - q)) <= enc.step / 2 + 1e-15
    assert np.max(np.abs(q_m / enc.step - np.round(q_m / enc.step))) < 1e-9
    assert (q_m - q).std() == pytest.approx(enc.step / math.sqrt(12.0), rel=0.03)


def test_joint_velocity_filter_noise_and_lag() -> None:
    """Raw finite-difference noise Delta/(sqrt(6) dt) = 0.125 rad/s; filtered (tau_f = 20 ms) noise of the
    low-passed *differenced* quantisation error, (Delta/sqrt(12)/dt)(1-alpha)sqrt(2/(1+alpha)) = 0.0208 rad/s."""
    dt = 1.0 / FS
    enc = Encoder(EncoderConfig())
    t = np.arange(40_000) * dt
    q = 0.8 * np.sin(1.3 * t) + 0.3 * np.sin(0.37 * t + 0.2)
    qd0 = 0.8 * 1.3 + 0.3 * 0.37 * math.cos(0.2)
    for tau, theory in (
        (0.0, enc.step / (math.sqrt(6.0) * dt)),
        (0.02, None),
    ):
        cfg = JointVelocityFilterConfig(time_constant_s=tau)
        measured, ideal = JointVelocityFilter(cfg, dt, qd0), JointVelocityFilter(cfg, dt, qd0)
        noise = np.array([measured.update(enc.measure(x)) - ideal.update(x) for x in q])[100:]
        alpha = measured.alpha
        if theory is None:
            theory = enc.step / math.sqrt(12.0) / dt * (1.0 - alpha) * math.sqrt(2.0 / (1.0 + alpha))
        assert noise.std() == pytest.approx(theory, rel=0.03), (tau, noise.std(), theory)
    # First sample initialises with zero velocity; a ramp converges to its slope (first-order lag).
    filt = JointVelocityFilter(JointVelocityFilterConfig(), dt)
    out = [filt.update(np.array([0.1, -0.2]) + 0.5 * k * dt) for k in range(200)]
    np.testing.assert_array_equal(out[0], [0.0, 0.0])
    assert out[1] == pytest.approx((1 - math.exp(-dt / 0.02)) * 0.5)
    np.testing.assert_allclose(filt.velocity, [0.5, 0.5], atol=1e-9)


# --- Configuration validation ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: AccelerometerParams(noise_density=-1e-4), "noise_density"),
        (lambda: GyroscopeParams(bias_instability=-1.0), "bias_instability"),
        (lambda: GyroscopeParams(random_walk=-1.0), "random_walk"),
        (lambda: AccelerometerParams(resolution=-0.1), "resolution"),
        (lambda: AccelerometerParams(measurement_range=0.0), "measurement_range"),
        (lambda: IMUConfig(rate_hz=0.0), "rate_hz"),
        (lambda: IMUConfig(rate_hz=-200.0), "rate_hz"),
        (lambda: GNSSConfig(rate_hz=0.0), "rate_hz"),
        (lambda: GNSSConfig(horizontal_position_accuracy=-0.02), "horizontal_position_accuracy"),
        (lambda: GNSSConfig(vertical_position_accuracy=-0.02), "vertical_position_accuracy"),
        (lambda: GNSSConfig(velocity_accuracy=-0.05), "velocity_accuracy"),
        (lambda: GNSSConfig(decay_factor=1.5), "decay_factor"),
        (lambda: GNSSConfig(model="rtk"), "model"),
        (lambda: EncoderConfig(bits=0), "bits"),
        (lambda: JointVelocityFilterConfig(time_constant_s=-0.01), "time_constant_s"),
        (lambda: IMUConfig(sample_rate=100.0), "sample_rate"),
        (lambda: GyroscopeParams(bias_instability_denominator=(0.0, 1.0)), "bias_instability_denominator"),
    ],
)
def test_bad_config_names_the_field(factory: Callable[[], object], field: str) -> None:
    with pytest.raises(ValidationError) as excinfo:
        factory()
    assert field in str(excinfo.value)


def test_check_rates() -> None:
    check_rates(IMUConfig(), GNSSConfig(), 200.0)
    check_rates(IMUConfig(rate_hz=400.0), GNSSConfig(rate_hz=8.0), 200.0)
    with pytest.raises(ValueError, match=r"gnss\.rate_hz") as excinfo:
        check_rates(IMUConfig(), GNSSConfig(rate_hz=30.0), 200.0)
    assert "\n" not in str(excinfo.value)
    with pytest.raises(ValueError, match=r"gnss\.rate_hz"):
        check_rates(IMUConfig(), GNSSConfig(rate_hz=400.0), 200.0)
    with pytest.raises(ValueError, match=r"imu\.rate_hz .* control_rate_hz"):
        check_rates(IMUConfig(), GNSSConfig(), 150.0)
    with pytest.raises(ValueError, match="control_rate_hz"):
        check_rates(IMUConfig(), GNSSConfig(), 0.0)
