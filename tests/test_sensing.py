"""Sensors and estimators in the closed loop (S3): the controller really consumes the estimate."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

DOUBLE_NOISE = [
    "sensing.imu.accelerometer.noise_density=1.372e-3",
    "sensing.imu.accelerometer.bias_instability=2.0e-3",
    "sensing.imu.gyroscope.noise_density=9.78e-5",
    "sensing.imu.gyroscope.bias_instability=4.0e-4",
    "sensing.gnss.horizontal_position_accuracy=0.04",
    "sensing.gnss.vertical_position_accuracy=0.04",
    "sensing.gnss.velocity_accuracy=0.1",
]


def simulate(overrides: list[str]) -> tuple[dict, dict]:
    scenario = load_scenario("s3-sensing", overrides)
    truth = build(scenario).truth
    log = run(scenario)
    return compute_metrics(scenario, truth, log), log.arrays


@pytest.mark.parametrize("profile", ["tuned", "paper"])
def test_s3_closed_loop_on_estimates(profile: str) -> None:
    """The issue's S3 acceptance run (40 s): status ok, zero violations; tuned within the stated bounds."""
    metrics, arrays = simulate([f"controller.profile={profile}"])
    assert metrics["status"] == "ok", metrics["cause"]
    assert sum(metrics["violations"].values()) == 0 and metrics["qp"]["fallbacks"] == 0
    estimation = metrics["estimation"]
    assert estimation["rmse_attitude_rad"] < 5e-3
    assert max(estimation["rmse_joint_rad"]) < 2.0 * (2 * np.pi / 4096) / np.sqrt(12)  # quantisation only
    assert not np.array_equal(arrays["est_position"], arrays["base_position"])
    if profile == "tuned":
        assert max(metrics["rmse_base_m"]) <= 0.025
        assert max(metrics["rmse_ee_base_m"]) <= 0.005
        assert metrics["mean_abs_yaw_error_rad"] <= 0.02


def test_gravity_reference_is_at_least_five_times_worse_in_attitude() -> None:
    """Same run, attitude reference a_I = g e3 (Mahony) instead of the GNSS-aided one (docs/estimation.md#idea)."""
    common = ["controller.profile=tuned", "duration_s=15"]
    aided, _ = simulate(common)
    gravity, _ = simulate([*common, "sensing.estimator.reference=gravity"])
    assert gravity["estimation"]["rmse_attitude_rad"] >= 5.0 * aided["estimation"]["rmse_attitude_rad"]


def test_doubled_sensor_noise_changes_the_closed_loop_only_when_fed_back() -> None:
    common = ["controller.profile=tuned", "duration_s=10"]
    nominal, _ = simulate(common)
    noisy, _ = simulate([*common, *DOUBLE_NOISE])
    change = np.abs(np.array(noisy["rmse_base_m"]) / np.array(nominal["rmse_base_m"]) - 1.0)
    assert change.max() > 0.05
    assert noisy["estimation"]["rmse_attitude_rad"] > nominal["estimation"]["rmse_attitude_rad"]
    # With the controller on the true state, the sensors only observe: the noise cannot reach the plant.
    observed, observed_arrays = simulate([*common, "sensing.controller_input=truth"])
    observed_noisy, noisy_arrays = simulate([*common, "sensing.controller_input=truth", *DOUBLE_NOISE])
    np.testing.assert_array_equal(observed_arrays["base_position"], noisy_arrays["base_position"])
    assert not np.array_equal(observed_arrays["est_position"], noisy_arrays["est_position"])


def test_sensor_draws_follow_the_seed() -> None:
    a, arrays_a = simulate(["duration_s=1", "seed=7"])
    b, arrays_b = simulate(["duration_s=1", "seed=7"])
    _, arrays_c = simulate(["duration_s=1", "seed=8"])
    for key in arrays_a:
        if not key.endswith("_us"):
            np.testing.assert_array_equal(arrays_a[key], arrays_b[key])
    assert not np.array_equal(arrays_a["est_position"], arrays_c["est_position"])
    assert not np.array_equal(arrays_a["base_position"], arrays_c["base_position"])
