"""The bundled off-nominal scenarios end as the README says: s5-s8 ok within their limits with both profiles and
the end effector back within 2 mm; the hexarotor keeps tracking through a known rotor loss; the unaware one ends
with an honest status and cause. The runs go through the same run directories as ``aeroarm run`` (two local workers)."""

from __future__ import annotations

import pytest

from aeroarm.experiments.execution import checked_jobs, run_jobs
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

RUNS = {f"{name}/{profile}": (name, [f"controller.profile={profile}"])
        for name in ("s5-wind", "s6-rotor-fault", "s7-payload", "s8-gnss-outage") for profile in ("paper", "tuned")}
RUNS["s9/aware"] = ("s9-hex-rotor-loss", [])
RUNS["s9/unaware"] = ("s9-hex-rotor-loss", ["disturbances.0.known_to_controller=false"])


@pytest.fixture(scope="module")
def metrics(tmp_path_factory) -> dict[str, dict]:
    out = tmp_path_factory.mktemp("offnominal")
    scenarios = {key: load_scenario(name, overrides) for key, (name, overrides) in RUNS.items()}
    return run_jobs(lambda: checked_jobs(out, scenarios), workers=2)[1]


@pytest.mark.parametrize("key", [key for key in RUNS if not key.startswith("s9")])
def test_disturbed_scenarios_end_ok_within_limits_and_recover_the_end_effector(metrics, key: str) -> None:
    m = metrics[key]
    assert m["status"] == "ok", m["cause"]
    assert sum(m["violations"].values()) == 0
    assert m["final_ee_error_m"] < 2e-3
    windows = m["disturbances"]
    assert windows and all(w["peak_base_error_m"] is not None for w in windows)


def test_the_hexarotor_keeps_tracking_through_a_known_rotor_loss(metrics) -> None:
    m = metrics["s9/aware"]
    assert m["status"] == "ok", m["cause"]
    assert sum(m["violations"].values()) == 0
    loss = m["disturbances"][0]
    assert loss["recovered"] and loss["peak_base_error_m"] < 0.1
    assert m["final_base_error_m"] < 0.02 and m["final_ee_error_m"] < 2e-3


def test_the_unaware_hexarotor_ends_with_a_status_and_cause_after_the_loss(metrics) -> None:
    m = metrics["s9/unaware"]
    if m["status"] == "ok":  # an honest answer either way; an ok must then be within limits
        assert sum(m["violations"].values()) == 0
    else:
        assert m["status"] in ("lost", "diverged") and m["cause"].startswith("t = ")
        assert float(m["cause"].split()[2]) >= 20.0
