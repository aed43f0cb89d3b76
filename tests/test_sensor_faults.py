"""Sensor faults (GNSS outage, RTK float, IMU outliers) and the navigation filter's answers to them: coasting,
anchored float fixes and the reset when the fix is regained, innovation gates (docs/disturbances.md#sensor-faults,
docs/estimation.md#sensor-faults).

The sensing loop runs with the s3-sensing sensor and estimator configuration on a synthetic truth (level hover
at 1 m), so that the errors are the estimator's alone; one test closes the loop on s3-sensing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from pydantic import ValidationError

from aeroarm.conventions import GRAVITY, so3_log
from aeroarm.estimation import EstimatorConfig, NavigationFilter
from aeroarm.estimation.gates import MAX_HELD_SAMPLES, SampleGate
from aeroarm.robot.loader import load_robot
from aeroarm.seeding import rng
from aeroarm.sensors import GNSS, GNSSConfig, GnssAccuracy
import aeroarm.sim.runner as runner
from aeroarm.sim.scenario import load_scenario
from aeroarm.sim.sensing import SensingConfig, SensingLoop
from aeroarm.state import RobotState
from aeroarm.world.sensor_faults import GnssOutage, ImuOutliers, RtkFloat, SpikeTrain
from aeroarm.world.world import World

IMU_RATE = 200.0
ROBOT = load_robot()
S3 = load_scenario("s3-sensing").sensing


class _AtRest:
    """Stands in for the MuJoCo plant: the base does not accelerate."""

    def base_acceleration(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(3), np.zeros(3)


@dataclass(frozen=True)
class Run:
    """Per-IMU-tick estimation errors at hover (truth: p = (0, 0, 1) m, v = 0, R = I)."""

    t: np.ndarray
    position_error: np.ndarray  # p_hat - p [m]
    velocity_error: np.ndarray  # v_hat - v [m/s]
    tilt_error: np.ndarray  # |x, y components of so3_log(R^T R_hat)| [rad]
    gyro_bias: np.ndarray
    time_since_fix: np.ndarray
    loop: SensingLoop
    probe: np.ndarray | None


def simulate(faults: tuple = (), duration: float = 20.0, seed: int = 0, config: SensingConfig = S3,
             probe=None) -> Run:
    """Hover at (0, 0, 1) m, level; ``probe(loop)`` is recorded at every tick."""
    world = World.of(list(faults), ROBOT, seed, 1e-3, duration, 1.0, config)  # the faults' effects
    loop = SensingLoop(config, seed, 1.0 / IMU_RATE, world)
    plant = _AtRest()
    n = int(round(duration * IMU_RATE)) + 1
    t = np.arange(n) / IMU_RATE
    truth = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(11), np.zeros(5))
    rows, probed = [], []
    for k in range(n):
        loop.imu_tick(plant, truth, t[k])
        nav = loop.navigation
        rows.append((nav.position - truth.position, nav.velocity, np.linalg.norm(so3_log(nav.rotation)[:2]),
                     nav.gyro_bias, nav.time_since_fix))
        if probe is not None:
            probed.append(probe(loop))
    columns = [np.array(c) for c in zip(*rows)]
    return Run(t, *columns, loop, np.array(probed) if probe is not None else None)


@pytest.fixture(scope="module")
def nominal() -> Run:
    return simulate()


# --- GNSS outage ------------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_outage_coasts_within_the_inertial_bound_and_recovers(nominal: Run) -> None:
    """3 s outage at hover: no fix, prediction only (b_hat frozen), and the position error grows no more than
    double integration allows: |e(t) - e(t0) - e_v(t0) T| <= g theta_max T^2 / 2 + 4 sigma_a sqrt(dt) T^1.5
    (about 4 sigma of the noise's double integral, 3-D), with t0 the last fix, T = t - t0, theta_max the
    largest tilt error over the outage (gravity leaks into the horizontal through it) and sigma_a = 7.3e-3
    m/s^2 the accelerometer's per-sample noise (white, bias instability at its DC gain 2, quantisation); the
    first fix after it is accepted and the error is back to its nominal level 5 s later."""
    outage = GnssOutage(t_start=10.0, t_end=13.0)
    faulty = simulate((outage,))
    inside = (faulty.t >= 10.0) & (faulty.t < 13.0)
    assert faulty.time_since_fix[inside].max() == pytest.approx(3.095)  # last fix at 9.9 s, none until 13.0 s
    assert faulty.time_since_fix[faulty.t == 13.0] == 0.0
    k0 = int(np.flatnonzero(faulty.t == 9.9)[0])
    np.testing.assert_array_equal(faulty.gyro_bias[inside], np.broadcast_to(faulty.gyro_bias[k0], (inside.sum(), 3)))

    span = (faulty.t >= 9.9) & (faulty.t < 13.0)
    T = faulty.t[span] - 9.9
    drift = faulty.position_error[span] - faulty.position_error[k0] - np.outer(T, faulty.velocity_error[k0])
    theta_max = faulty.tilt_error[span].max()
    bound = 0.5 * GRAVITY * theta_max * T**2 + 4.0 * 7.3e-3 * math.sqrt(1.0 / IMU_RATE) * T**1.5
    assert np.all(np.linalg.norm(drift, axis=1) <= bound + 1e-4)
    assert np.linalg.norm(faulty.position_error[span][-1] - nominal.position_error[span][-1]) > 1e-3  # it coasted

    assert faulty.loop.navigation.rejected_gnss_fixes == 0
    late = faulty.t >= 18.0
    before = np.abs(nominal.position_error[(nominal.t >= 5.0) & (nominal.t < 10.0)]).max()
    assert np.abs(faulty.position_error[late]).max() <= before + 0.01


# --- RTK float --------------------------------------------------------------------------------------------------


def test_float_fixes_scatter_as_reported() -> None:
    """An ensemble of float receivers: position errors with the reported 1-sigma from the first fix on (stationary
    start) and 5 s later, vertical velocity error with the reported sAcc; the fixes say so."""
    entry = RtkFloat(t_start=1.0)
    config = GNSSConfig(horizontal_position_accuracy=entry.horizontal_position_accuracy,
                        vertical_position_accuracy=entry.vertical_position_accuracy,
                        velocity_accuracy=entry.velocity_accuracy)
    receivers = GNSS(config, np.random.default_rng(5), batch_size=20_000, carrier_solution="float")
    stationary = math.sqrt(2.0 / (1.0 + config.decay_factor))
    expected = stationary * np.array([0.3, 0.3, 0.5])
    for n in range(51):
        fix = receivers.fix(np.zeros(3), np.zeros(3))
        if n in (0, 50):
            np.testing.assert_allclose(fix.position.std(axis=0), expected, rtol=0.03)
            assert abs(fix.position.mean()) < 0.01
    assert fix.velocity[:, 2].std() == pytest.approx(0.1, rel=0.03)
    assert fix.carrier_solution == "float" and fix.accuracy == GnssAccuracy(0.3, 0.5, 0.1)


def test_float_window_fixes_and_the_rest_unchanged(monkeypatch: pytest.MonkeyPatch) -> None:
    """Inside the window the fixes are float and report its accuracy; outside they are the fault-free run's."""
    def record(fault: tuple) -> list:
        fixes: list = []
        original = NavigationFilter.step

        def step(self, accel, gyro, gnss_fix=None):
            if gnss_fix is not None:
                fixes.append(gnss_fix)
            original(self, accel, gyro, gnss_fix)

        monkeypatch.setattr(NavigationFilter, "step", step)
        simulate(fault, duration=4.0)
        monkeypatch.undo()
        return fixes

    clean, faulty = record(()), record((RtkFloat(t_start=1.0, t_end=2.0),))
    assert len(faulty) == len(clean) == 41
    for k, fix in enumerate(faulty):
        t = round(0.1 * k, 1)
        if 1.0 <= t < 2.0:
            assert fix.carrier_solution == "float" and fix.accuracy == GnssAccuracy(0.3, 0.5, 0.1)
            assert np.linalg.norm(fix.position - clean[k].position) > 0.01
        else:
            assert fix.carrier_solution == "fixed" and fix.accuracy == GnssAccuracy(0.02, 0.02, 0.05)
            np.testing.assert_array_equal(fix.position, clean[k].position)
            np.testing.assert_array_equal(fix.velocity, clean[k].velocity)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.slow
def test_float_solution_is_used_for_its_changes_and_reacquisition_resets(seed: int) -> None:
    """10 s of RTK float at hover: the float solution's jump when the fix is lost does not reach the estimate,
    whose error stays within its value then plus 1.3x (overshoot of the error dynamics) the float error's change
    since then, plus 1 cm; the first fixed fix after the window puts the estimate back within 3 cm (the velocity
    error taken up from the float solution's wander then costs less than 12 cm over the next second); no fix is
    rejected."""
    window = RtkFloat(t_start=5.0, t_end=15.0)
    result = simulate((window,), duration=16.0, seed=seed,
                      probe=lambda loop: loop.world.effects[0].receiver.position_error)
    inside = (result.t >= 5.0) & (result.t < 15.0)
    float_error = result.probe[inside]
    change = np.maximum.accumulate(np.linalg.norm(float_error - float_error[0], axis=1))
    estimate_error = np.linalg.norm(result.position_error[inside], axis=1)
    assert np.linalg.norm(float_error[0]) > 0.15  # the jump the estimate must not take
    assert np.all(estimate_error <= estimate_error[0] + 1.3 * change + 0.01)
    after = np.linalg.norm(result.position_error[result.t >= 15.0], axis=1)
    assert after[0] < 0.03 and after.max() < 0.12
    assert result.loop.navigation.rejected_gnss_fixes == 0


# --- IMU outliers and the gates ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_spike_arrivals_are_poisson() -> None:
    """200 s at 5 Hz: a sample spikes when an arrival fell in its period, p = 1 - exp(-rate dt); each spike has
    the configured magnitudes, in isotropic directions; nothing outside the window."""
    entry = ImuOutliers(t_start=10.0, t_end=210.0, rate_hz=5.0, accel_magnitude=20.0, gyro_magnitude=5.0)
    train = SpikeTrain(entry, rng(3, "imu_outliers", 0))
    t = np.arange(int(220 * IMU_RATE)) / IMU_RATE
    spikes = [(tk, train.spike(tk)) for tk in t]
    hits = [(tk, s) for tk, s in spikes if s is not None]
    n_samples = int(200 * IMU_RATE)
    p = 1.0 - math.exp(-entry.rate_hz / IMU_RATE)
    assert abs(len(hits) - n_samples * p) < 4.0 * math.sqrt(n_samples * p)
    assert train.count == len(hits)
    assert all(10.0 < tk <= 210.0 for tk, _ in hits)
    accel = np.array([s[0] for _, s in hits])
    gyro = np.array([s[1] for _, s in hits])
    np.testing.assert_allclose(np.linalg.norm(accel, axis=1), 20.0)
    np.testing.assert_allclose(np.linalg.norm(gyro, axis=1), 5.0)
    assert np.abs((accel / 20.0).mean(axis=0)).max() < 4.0 / math.sqrt(3.0 * len(hits))


def test_sample_gate_rules() -> None:
    """An isolated spike and two spikes in a row are held; a step is taken at its second sample; faster motion
    than the bound is never held more than MAX_HELD_SAMPLES samples in a row."""
    gate, zero = SampleGate(1.0), np.zeros(3)
    assert gate.accept(np.full(3, 0.3), zero)
    assert not gate.accept(np.array([20.0, 0.0, 0.0]), zero)
    assert not gate.accept(np.array([0.0, -20.0, 0.0]), zero)
    assert gate.accept(np.full(3, 0.1), zero)
    step = np.array([0.0, 0.0, 3.0])
    assert not gate.accept(step, zero) and gate.accept(step + 0.1, zero)
    held, accepted = [], zero
    for k in range(1, 10):  # a ramp of 2 per sample
        sample = np.array([2.0 * k, 0.0, 0.0])
        held.append(not gate.accept(sample, accepted))
        accepted = accepted if held[-1] else sample
    assert held == ([True] * MAX_HELD_SAMPLES + [False]) * 3


@pytest.mark.slow
def test_outliers_are_rejected_and_the_gate_matters(nominal: Run) -> None:
    """Spikes at 5 Hz on both triads during 15 s of a 20 s hover: with the gate every spike is rejected (no other
    sample is) and the tilt error stays within 0.2 mrad of the fault-free run; without it, at least 10x worse."""
    faults = (ImuOutliers(t_start=5.0, rate_hz=5.0),)
    gated = simulate(faults)
    spikes = gated.loop.imu_spikes
    assert 50 < spikes < 110
    assert gated.loop.navigation.rejected_imu_samples == spikes
    assert nominal.loop.navigation.rejected_imu_samples == 0
    late = gated.t >= 5.0

    def rms(run: Run) -> float:
        return float(np.sqrt(np.mean(run.tilt_error[late] ** 2)))

    assert rms(gated) <= rms(nominal) + 2e-4
    config = S3.model_copy(update={"estimator": S3.estimator.model_copy(update={"imu_gate_sigma": None})})
    ungated = simulate(faults, config=config)
    assert ungated.loop.navigation.rejected_imu_samples == 0
    assert rms(ungated) > 10.0 * rms(nominal)


def test_gnss_gate_drops_a_glitch_and_reopens_while_coasting() -> None:
    """A fix 2 m off that reports 2 cm is dropped (the estimate does not move); without the gate it is taken.
    After 10 s without fixes the filter's expected error (a_u tau^2 / 2 = 5 m) admits the same offset."""
    accuracy = GnssAccuracy(0.02, 0.02, 0.05)
    glitch = np.array([2.0, 0.0, 1.0])

    def at_rest(config: EstimatorConfig, seconds: float) -> NavigationFilter:
        nav = NavigationFilter(config, IMU_RATE, 10.0, np.eye(3), [0.0, 0.0, 1.0], np.zeros(3))
        for _ in range(int(round(seconds * IMU_RATE))):
            nav.step([0.0, 0.0, -GRAVITY], np.zeros(3))  # level at rest, no fix
        return nav

    for config, used in ((EstimatorConfig(), False), (EstimatorConfig(gnss_gate=None), True)):
        nav = at_rest(config, 0.1)
        before = nav.position
        assert nav.update_gnss(glitch, np.zeros(3), accuracy) is used
        assert nav.rejected_gnss_fixes == (0 if used else 1)
        assert np.array_equal(nav.position, before) is not used
    coasting = at_rest(EstimatorConfig(), 10.0)
    assert coasting.time_since_fix == pytest.approx(10.0)
    assert coasting.update_gnss(glitch, np.zeros(3), accuracy)


@pytest.mark.slow
def test_fault_free_s3_rejects_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """The closed loop on s3-sensing through its first move (5-9 s) and arm motion start: no IMU sample and no
    fix is rejected."""
    loops: list[SensingLoop] = []

    class Recording(SensingLoop):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            loops.append(self)

    monkeypatch.setattr(runner, "SensingLoop", Recording)
    log = runner.run(load_scenario("s3-sensing", ["duration_s=11", "controller.profile=tuned"]))
    assert log.status == "ok"
    assert loops[0].navigation.rejected_imu_samples == 0 and loops[0].navigation.rejected_gnss_fixes == 0


# --- Determinism and validation ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_same_seed_same_estimates_and_faults_act_only_in_their_windows(nominal: Run) -> None:
    """All three faults: the same seed gives bit-identical estimates, another seed others; before the first
    window the run is bit-identical to the fault-free one."""
    faults = (GnssOutage(t_start=3.0, t_end=4.0), RtkFloat(t_start=6.0, t_end=8.0),
              ImuOutliers(t_start=10.0, t_end=12.0, rate_hz=10.0))
    a, b = simulate(faults, duration=14.0), simulate(faults, duration=14.0)
    np.testing.assert_array_equal(a.position_error, b.position_error)
    np.testing.assert_array_equal(a.tilt_error, b.tilt_error)
    early = a.t < 3.0
    np.testing.assert_array_equal(a.position_error[early], nominal.position_error[: early.sum()])
    other = simulate(faults, duration=14.0, seed=1)
    assert not np.array_equal(a.position_error, other.position_error)


@pytest.mark.parametrize(
    ("model", "kwargs", "field"),
    [
        (ImuOutliers, {"rate_hz": -1.0}, "rate_hz"),
        (ImuOutliers, {"rate_hz": 0.0}, "rate_hz"),
        (ImuOutliers, {}, "rate_hz"),
        (ImuOutliers, {"rate_hz": 5.0, "accel_magnitude": -1.0}, "accel_magnitude"),
        (ImuOutliers, {"rate_hz": 5.0, "accel_magnitude": 0.0, "gyro_magnitude": 0.0}, "both 0"),
        (ImuOutliers, {"rate_hz": True}, "rate_hz"),
        (GnssOutage, {"t_start": 0.0, "t_end": 2.0}, "t = 0"),
        (GnssOutage, {"t_start": 3.0, "t_end": 2.0}, "t_end"),
        (GnssOutage, {"t_start": 1.0, "duration": 2.0}, "duration"),
        (RtkFloat, {"horizontal_position_accuracy": 0.0}, "horizontal_position_accuracy"),
        (RtkFloat, {"velocity_accuracy": float("nan")}, "velocity_accuracy"),
        (RtkFloat, {"type": "gnss_outage"}, "type"),
        (EstimatorConfig, {"imu_gate_sigma": 0.0}, "imu_gate_sigma"),
        (EstimatorConfig, {"gnss_gate": -1.0}, "gnss_gate"),
        (EstimatorConfig, {"max_jerk": -1.0}, "max_jerk"),
        (EstimatorConfig, {"accel_noise_std": 0.0}, "accel_noise_std"),
        (EstimatorConfig, {"gnss_gate_acceleration": 0.0}, "gnss_gate_acceleration"),
    ],
)
def test_bad_entries_are_rejected(model: type, kwargs: dict, field: str) -> None:
    with pytest.raises(ValidationError, match=field):
        model(**kwargs)
