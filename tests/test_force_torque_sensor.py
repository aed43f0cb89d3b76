"""The wrist F/T sensor against its theory: white noise of density N at rate f_s has sigma = N sqrt(f_s / 2)
(double-sided), a first-order low-pass y_k = a y_(k-1) + (1 - a) x_k scales its variance by (1 - a) / (1 + a) and
reaches 1 - 1/e of a step after 1 / (2 pi f_c); the bias adds, the range clips, the resolution quantises; in a run
with surfaces the measured wrench is logged next to the true one and reads the sensor's noise about it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroarm.seeding import rng
from aeroarm.sensors import ForceTorqueConfig, ForceTorqueSensor
from aeroarm.sim.runner import run
from aeroarm.sim.scenario import load_scenario

SAMPLES = 20000


def readings(config: ForceTorqueConfig, wrench, samples: int = SAMPLES, seed: int = 0) -> np.ndarray:
    sensor = ForceTorqueSensor(config, rng(seed, "force_torque"))
    return np.array([sensor.measure(wrench).copy() for _ in range(samples)])


def noise_only(cutoff_hz: float, **force) -> ForceTorqueConfig:
    return ForceTorqueConfig(cutoff_hz=cutoff_hz, force={"resolution": 0.0, **force}, torque={"resolution": 0.0})


@pytest.mark.parametrize("cutoff_hz", [0.0, 50.0, 200.0])
def test_noise_std_is_the_density_through_the_low_pass(cutoff_hz) -> None:
    config = noise_only(cutoff_hz)
    wrench = np.array([1.0, -2.0, 3.0, 0.01, -0.02, 0.03])
    y = readings(config, wrench)[200:]  # after the filter's start
    a = math.exp(-2.0 * math.pi * cutoff_hz / config.rate_hz) if cutoff_hz else 0.0
    shrink = math.sqrt((1.0 - a) / (1.0 + a))
    density = np.repeat([config.force.noise_density, config.torque.noise_density], 3)
    expected = density * math.sqrt(config.rate_hz / 2) * shrink
    # the sample std of filtered noise: its effective sample count is SAMPLES (1 - a) / (1 + a) at worst
    tolerance = 4.0 / math.sqrt(2.0 * SAMPLES * (1.0 - a) / (1.0 + a))
    np.testing.assert_allclose(y.std(axis=0), expected, rtol=tolerance)
    effective_samples = SAMPLES * (1 - a) / (1 + a)
    np.testing.assert_allclose(y.mean(axis=0), wrench, atol=6.0 * expected.max() / math.sqrt(effective_samples))


def test_bias_adds_range_clips_resolution_quantises() -> None:
    config = ForceTorqueConfig(cutoff_hz=0.0, force={"constant_bias": (0.2, 0.0, -0.1), "noise_density": 0.0},
                               torque={"noise_density": 0.0})
    y = readings(config, np.array([1.0, 30.0, 2.0, 0.05, -0.5, 0.0]), samples=3)
    np.testing.assert_allclose(y[-1, :3], [1.2, config.force.measurement_range, 1.9], atol=config.force.resolution / 2)
    assert y[-1, 4] == -config.torque.measurement_range
    steps = y[:, :3] / config.force.resolution
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)


def test_a_step_reaches_one_minus_one_over_e_after_the_time_constant() -> None:
    config = ForceTorqueConfig(cutoff_hz=20.0, force={"noise_density": 0.0, "resolution": 0.0},
                               torque={"noise_density": 0.0, "resolution": 0.0})
    sensor = ForceTorqueSensor(config, rng(0, "force_torque"))
    sensor.measure(np.zeros(6))
    tau_samples = config.rate_hz / (2.0 * math.pi * config.cutoff_hz)  # 7.96 samples
    y = [sensor.measure(np.array([2.0, 0, 0, 0, 0, 0]))[0] for _ in range(40)]
    k = int(np.searchsorted(np.array(y) / 2.0, 1.0 - math.exp(-1.0)))
    assert abs(k + 1 - tau_samples) <= 1.0, (k, tau_samples)


def test_same_seed_same_readings_other_seed_other() -> None:
    config = ForceTorqueConfig()
    wrench = np.array([0.5, 0.0, 1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(readings(config, wrench, 50), readings(config, wrench, 50))
    assert not np.array_equal(readings(config, wrench, 50), readings(config, wrench, 50, seed=1))


def test_a_run_with_surfaces_logs_the_measured_wrench_about_the_true_one() -> None:
    floor = "surfaces=[{type: plane, position: [0.0, 0.0, 0.0], size: [2.0, 2.0, 0.05]}]"
    log = run(load_scenario("s1-setpoint", ["duration_s=2", floor]))
    columns = log.read(["contact_wrench_tool", "contact_wrench_measured"])
    true, measured = columns["contact_wrench_tool"], columns["contact_wrench_measured"]
    assert not true.any() and "contact_wrench_measured" in log.steps.descriptions
    config = ForceTorqueConfig()
    a = math.exp(-2.0 * math.pi * config.cutoff_hz / config.rate_hz)
    sigma = config.force.noise_density * math.sqrt(config.rate_hz / 2.0 * (1.0 - a) / (1.0 + a))
    std = measured[:, :3].std()
    assert 0.5 * sigma < std < 2.0 * sigma, (std, sigma)  # the noise, quantised to the resolution
