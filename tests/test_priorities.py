"""``wbc-hqp`` in closed loop: on s2-tracking (both profiles) it ends ok within 1.5x of ``wbc-qp``'s base and
end-effector RMSE per axis; on s4-limits the recommended (tuned) profile ends ok within every limit, never clipped,
its end effector no worse than ``wbc-qp (paper)``'s on any axis; it keeps flying through the rotor faults of s6 and
s9 (fault known). The levels' diagnostics are logged and summarised."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from aeroarm.experiments.execution import checked_jobs, run_jobs
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs in subprocesses: not in `-m "not slow"`

HQP = "controller.type=wbc-hqp"
RUNS = {
    **{f"s2/{kind}/{profile}": ("s2-tracking", [f"controller.type={kind}", f"controller.profile={profile}"])
       for kind in ("wbc-qp", "wbc-hqp") for profile in ("paper", "tuned")},
    "s4/wbc-qp/paper": ("s4-limits", []),
    "s4/wbc-hqp/tuned": ("s4-limits", [HQP, "controller.profile=tuned"]),
    "s4/wbc-hqp-exact/tuned": ("s4-limits", [HQP, "controller.profile=tuned", "controller.level_damping=0"]),
    **{f"s10/{kind}/{profile}": ("s10-saturation", [f"controller.type={kind}", f"controller.profile={profile}"])
       for kind in ("wbc-qp", "wbc-hqp") for profile in ("paper", "tuned")},
    "s6/wbc-hqp": ("s6-rotor-fault", [HQP]),
    "s9/wbc-hqp": ("s9-hex-rotor-loss", [HQP]),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> tuple[dict[str, dict], object]:
    out = tmp_path_factory.mktemp("priorities")
    scenarios = {key: load_scenario(name, overrides) for key, (name, overrides) in RUNS.items()}
    return run_jobs(lambda: checked_jobs(out, scenarios), workers=2)[1], out


@pytest.mark.parametrize("profile", ["paper", "tuned"])
def test_unsaturated_tracking_is_within_1_5x_of_the_weighted_qp(runs, profile: str) -> None:
    metrics = runs[0]
    hqp, qp = metrics[f"s2/wbc-hqp/{profile}"], metrics[f"s2/wbc-qp/{profile}"]
    assert hqp["status"] == "ok", hqp["cause"]
    for key in ("rmse_base_m", "rmse_ee_base_m"):
        assert np.all(np.array(hqp[key]) <= 1.5 * np.array(qp[key])), (key, hqp[key], qp[key])


def test_the_tuned_profile_survives_s4_within_its_limits_and_keeps_the_end_effector(runs) -> None:
    metrics = runs[0]
    hqp, paper = metrics["s4/wbc-hqp/tuned"], metrics["s4/wbc-qp/paper"]
    assert hqp["status"] == "ok", hqp["cause"]
    assert hqp["violations"] == {"thrust": 0, "joint_torque": 0, "joint_position": 0}
    assert hqp["clipped_steps"] == {"thrust": 0, "joint_torque": 0}
    assert np.all(np.array(hqp["rmse_ee_base_m"]) <= np.array(paper["rmse_ee_base_m"])), \
        (hqp["rmse_ee_base_m"], paper["rmse_ee_base_m"])
    levels = hqp["hqp"]["levels"]
    assert list(levels) == ["thrust_direction", "end_effector", "posture", "base_position", "yaw_vector+regularisation"]
    assert levels["base_position"]["residual_max"] > 1.0  # the rotors saturated: the collective gave way
    # damped levels give up a little of each target; the top two gave way by at most 2 % of what the collective did
    for top in ("thrust_direction", "end_effector"):
        assert levels[top]["residual_max"] < 0.02 * levels["base_position"]["residual_max"], (top, levels[top])
    assert any(level["iterations_max"] > 0 for level in levels.values())  # some level needed its QP


def test_the_exact_hierarchy_never_gives_way_at_the_top_on_s4(runs) -> None:
    """controller.level_damping = 0: the strict lexicographic solution, the top levels met exactly all along."""
    exact = runs[0]["s4/wbc-hqp-exact/tuned"]
    assert exact["status"] == "ok", exact["cause"]
    levels = exact["hqp"]["levels"]
    assert levels["thrust_direction"]["residual_max"] < 1e-6 and levels["end_effector"]["residual_max"] < 1e-6
    assert levels["base_position"]["residual_max"] > 1.0


def test_the_levels_residuals_are_logged_per_step_and_match_the_summary(runs) -> None:
    metrics, out = runs
    summary = metrics["s4/wbc-hqp/tuned"]["hqp"]["levels"]
    with h5py.File(out / "runs" / "s4/wbc-hqp/tuned" / "log.h5") as f:
        residual = f["hqp_residual"][:]
        assert f.attrs["hqp_levels"] == ";".join(name.replace("+", ",") for name in summary)
        assert residual.shape[1] == len(summary)
        assert np.allclose(residual.max(axis=0), [level["residual_max"] for level in summary.values()])


@pytest.mark.parametrize("profile", ["paper", "tuned"])
def test_at_saturation_the_hierarchy_gives_up_yaw_not_the_altitude_or_the_end_effector(runs, profile: str) -> None:
    """s10-saturation asks more yaw torque than the rotors have during a climb: the weighted QP trades altitude
    (and, tuned, the arm swung as a reaction wheel) for yaw; the hierarchy keeps both and lets yaw lag."""
    metrics = runs[0]
    hqp, qp = metrics[f"s10/wbc-hqp/{profile}"], metrics[f"s10/wbc-qp/{profile}"]
    assert hqp["status"] == "ok", hqp["cause"]
    assert sum(hqp["violations"].values()) == 0 and sum(hqp["clipped_steps"].values()) == 0
    assert hqp["rmse_base_m"][2] < 0.2 * qp["rmse_base_m"][2], (hqp["rmse_base_m"], qp["rmse_base_m"])
    assert np.all(np.array(hqp["rmse_ee_base_m"]) <= np.array(qp["rmse_ee_base_m"]))
    assert hqp["mean_abs_yaw_error_rad"] > qp["mean_abs_yaw_error_rad"]
    assert hqp["hqp"]["levels"]["yaw_vector+regularisation"]["iterations_max"] > 0  # the limits bound its level


@pytest.mark.parametrize("key", ["s6/wbc-hqp", "s9/wbc-hqp"])
def test_the_hierarchy_flies_through_known_rotor_faults(runs, key: str) -> None:
    m = runs[0][key]
    assert m["status"] == "ok", m["cause"]
    assert sum(m["violations"].values()) == 0
