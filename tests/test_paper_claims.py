"""The paper's Section 4 claims on S1/S2 (full durations; each 40 s run takes a few seconds)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.sim.metrics import compute_metrics
from aeroarm.experiments.reproduce import PAPER_REPORTED
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`


def simulate(name: str, overrides: list[str]) -> dict:
    scenario = load_scenario(name, overrides)
    truth = build(scenario).truth
    return compute_metrics(scenario, truth, run(scenario))


def assert_clean(metrics: dict) -> None:
    assert metrics["status"] == "ok", metrics["cause"]
    assert sum(metrics["violations"].values()) == 0
    assert metrics["qp"]["failures"] == 0 and metrics["qp"]["fallbacks"] == 0


@pytest.fixture(scope="module")
def s2_paper() -> dict[bool, dict]:
    return {integral: simulate("s2-tracking", [f"controller.integral={str(integral).lower()}"])
            for integral in (True, False)}


def test_s2_paper_gains_integral_removes_the_model_error(s2_paper: dict[bool, dict]) -> None:
    with_integral, without = s2_paper[True], s2_paper[False]
    for metrics in (with_integral, without):
        assert_clean(metrics)
        assert metrics["qp"]["iterations_mean"] <= 3.0  # DAQP's own count
    ee_on, ee_off = np.array(with_integral["rmse_ee_base_m"]), np.array(without["rmse_ee_base_m"])
    assert ee_off.max() >= 5.0 * ee_on.max()
    assert np.all(np.array(without["rmse_base_m"]) > np.array(with_integral["rmse_base_m"]))
    assert without["final_base_error_m"] >= 5.0 * with_integral["final_base_error_m"]


def test_s2_tuned_profile_reaches_the_papers_integral_column() -> None:
    metrics = simulate("s2-tracking", ["controller.profile=tuned"])
    assert_clean(metrics)
    paper = PAPER_REPORTED[("s2-tracking", True)]
    assert np.all(np.array(metrics["rmse_base_m"]) <= paper["rmse_base_m"])
    assert np.all(np.array(metrics["rmse_ee_base_m"]) <= paper["rmse_ee_base_m"])
    assert metrics["mean_abs_yaw_error_rad"] <= paper["mean_abs_yaw_error_rad"]


def test_quadprog_counts_the_two_equalities() -> None:
    """quadprog's iteration count includes the 2 underactuation equality rows; with no active inequality the
    paper's "three iterations" is 2 + 1; DAQP's count of the same problems is 1."""
    quadprog = simulate("s2-tracking", ["controller.solver=quadprog", "duration_s=3"])
    daqp = simulate("s2-tracking", ["duration_s=3"])
    assert quadprog["qp"]["iterations_mean"] <= 3.0 and quadprog["qp"]["iterations_max"] == 3
    assert daqp["qp"]["iterations_mean"] == pytest.approx(1.0)
    np.testing.assert_allclose(quadprog["rmse_base_m"], daqp["rmse_base_m"], rtol=1e-6, atol=1e-9)
