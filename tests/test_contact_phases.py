"""The contact plan's phases: their transitions from a synthetic F/T reading (touch above detect_n, loss below lost_n,
the hysteresis between), and in closed loop s11-wall-push (approach, touch, 3 N held, release, retreat) and an approach
that touches nothing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aeroarm.control.contact_phases import ContactPhases, Phase
from aeroarm.io.figures import write_figures
from aeroarm.reference.contact_plan import ContactPlan
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario
from aeroarm.state import RobotState

DT = 0.005


def stepped(measured: list[float]) -> tuple[ContactPhases, list[Phase], list[float]]:
    plan = ContactPlan(start_s=0.0, force=3.0, ramp_s=1.0, hold_s=100.0)
    phases = ContactPhases(plan, np.array([-1.0, 0.0, 0.0]), 0.5, DT, kp=0.0, ki=0.0)
    state = RobotState(np.zeros(3), np.eye(3), np.zeros(11), np.zeros(5))
    ref = build(load_scenario("s11-wall-push")).reference.at(0.0)
    seen, sets = [], []
    for k, f in enumerate(measured):
        contact, sample = phases.step(k * DT, state, np.array([0.3, 0.0, -0.3]), f, ref)
        seen.append(phases.phase)
        sets.append(phases.set_force)
        assert (contact is None) == (phases.phase is not Phase.CONTACT)
        if phases.phase is Phase.APPROACH:  # the tool's target moves into the surface (+x here) at the speed
            assert sample.ee_vel[0] == pytest.approx(plan.approach_speed)
    return phases, seen, sets


def test_touch_above_detect_loss_below_lost_and_the_hysteresis_between() -> None:
    forces = [0.0] * 3 + [0.6] * 3 + [0.3] * 3 + [0.1] * 2 + [0.3] * 2 + [0.7] * 3
    phases, seen, sets = stepped(forces)
    assert seen[:3] == [Phase.APPROACH] * 3
    assert seen[3:9] == [Phase.CONTACT] * 6  # 0.3 N is between lost_n and detect_n: still in contact
    assert seen[9:13] == [Phase.APPROACH] * 4  # lost below 0.2 N, and 0.3 N does not detect again
    assert seen[13:] == [Phase.CONTACT] * 3
    assert phases.losses == 1 and phases.lost_time_s == pytest.approx(4 * DT)
    assert sets[3] == pytest.approx(0.5) and sets[5] > sets[4] > sets[3]  # the ramp from detect_n
    assert [name for _, name in phases.transitions] == ["approach", "contact", "approach", "contact"]


def test_s11_pushes_the_wall_and_holds_the_set_force(tmp_path) -> None:
    scenario = load_scenario("s11-wall-push")
    setup = build(scenario)
    log = run(scenario, setup=setup)
    metrics = compute_metrics(scenario, setup.truth, log)
    assert log.status == "ok", log.cause
    contact = metrics.contact
    assert 3.0 < contact.touched_at_s < 4.5 and contact.released_at_s == pytest.approx(contact.touched_at_s + 14.0)
    assert abs(contact.force_mean_error_n) <= 0.1 and contact.force_rmse_n <= 0.3
    assert contact.losses == 0 and contact.peak_force_n <= 2.0 * scenario.contact.force
    phase = log.read(["contact_phase"])["contact_phase"]
    changes = [int(p) for k, p in enumerate(phase) if k == 0 or p != phase[k - 1]]
    assert changes == [0, 1, 2, 3, 0]
    transitions = json.loads(log.steps.attrs["contact_transitions"])  # written with the log, with their times
    assert [name for _, name in transitions] == ["approach", "contact", "release", "free"]
    assert transitions[1][0] == pytest.approx(contact.touched_at_s) and transitions[0][0] == scenario.contact.start_s
    columns = log.read(None)
    true = columns["contact_force_true"]
    np.testing.assert_allclose(columns["contact_force_true_normal"], -true[:, 0], atol=1e-12)  # the wall's normal: -x
    assert (tmp_path / "contact.png") in write_figures(tmp_path, columns, setup.truth)


def test_an_approach_that_touches_nothing_ends_lost() -> None:
    far = "surfaces=[{type: plane, position: [1.5, 0.0, 1.0], rpy: [0.0, -1.5707963267948966, 0.0]}]"
    log = run(load_scenario("s11-wall-push", [far, "duration_s=10", "contact.approach_timeout_s=2"]))
    assert log.status == "lost" and "contact: the approach of surfaces.0 touched nothing within 2.0 s" in log.cause
