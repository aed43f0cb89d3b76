"""Campaign specs: validation naming the field, deterministic draws from the campaign seed
alone, grids, and every sampled scenario validated before any run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from aeroarm.errors import InputError
from aeroarm.experiments.campaign_spec import campaign_runs, load_campaign, run_scenarios

SPEC = {
    "name": "t",
    "base": "s2-tracking",
    "overrides": ["duration_s=2"],
    "runs": 40,
    "seed": 3,
    "grid": {"controller.profile": ["paper", "tuned"]},
    "parameters": {
        "uncertainty.mass_scale": {"uniform": [0.8, 1.2]},
        "uncertainty.inertia_scale": {"log_uniform": [0.5, 2.0]},
        "controller.integral_action.mass_gain": {"normal": {"mean": 10.0, "std": 1.0}},
        "controller.integral": {"bernoulli": 0.3},
        "robot": {"choice": ["default"]},
    },
}


def _write(tmp_path: Path, spec: dict) -> Path:
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def test_draws_follow_their_distributions_and_the_grid(tmp_path: Path) -> None:
    spec, _ = load_campaign(_write(tmp_path, SPEC))
    runs = campaign_runs(spec)
    assert len(runs) == 80 and [r.grid["controller.profile"] for r in runs] == ["paper"] * 40 + ["tuned"] * 40
    mass = np.array([r.parameters["uncertainty.mass_scale"] for r in runs])
    inertia = np.array([r.parameters["uncertainty.inertia_scale"] for r in runs])
    integral = np.array([r.parameters["controller.integral"] for r in runs])
    assert mass.min() >= 0.8 and mass.max() < 1.2 and abs(mass.mean() - 1.0) < 0.04  # sd of the mean 0.013
    assert inertia.min() >= 0.5 and inertia.max() < 2.0 and abs(np.log(inertia).mean()) < 0.15  # sd 0.045
    assert 0.15 < integral.mean() < 0.45  # sd of the mean 0.05
    assert len({r.seed for r in runs}) == 80


def test_same_seed_same_runs_and_a_draw_depends_on_its_own_name_only(tmp_path: Path) -> None:
    spec, _ = load_campaign(_write(tmp_path, SPEC))
    again, _ = load_campaign(_write(tmp_path, SPEC))
    assert campaign_runs(spec) == campaign_runs(again)
    fewer = {**SPEC, "runs": 10, "parameters": {"uncertainty.mass_scale": {"uniform": [0.8, 1.2]}}}
    smaller, _ = load_campaign(_write(tmp_path, fewer))
    runs, some = campaign_runs(spec), campaign_runs(smaller)
    for point in (0, 1):  # the first 10 draws at each grid point are the same
        assert [r.parameters["uncertainty.mass_scale"] for r in some[10 * point:10 * point + 10]] == \
            [r.parameters["uncertainty.mass_scale"] for r in runs[40 * point:40 * point + 10]]
    other, _ = load_campaign(_write(tmp_path, {**SPEC, "seed": 4}))
    assert campaign_runs(other)[0].parameters != runs[0].parameters


def test_every_sampled_scenario_is_validated_and_carries_the_draws(tmp_path: Path) -> None:
    spec, folder = load_campaign(_write(tmp_path, {**SPEC, "runs": 3}))
    runs = campaign_runs(spec)
    scenarios = run_scenarios(spec, folder, runs)
    for run, scenario in zip(runs, scenarios):
        assert scenario.uncertainty.mass_scale == run.parameters["uncertainty.mass_scale"]
        assert scenario.seed == run.seed and scenario.duration_s == 2.0
        assert scenario.controller.profile == run.grid["controller.profile"]


@pytest.mark.parametrize(("change", "named"), [
    ({"runs": 0}, "runs"),
    ({"parameters": {"uncertainty.mass_scale": {"uniform": [1.2, 0.8]}}}, "uniform"),
    ({"parameters": {"uncertainty.mass_scale": {"log_uniform": [0.0, 1.0]}}}, "log_uniform"),
    ({"parameters": {"uncertainty.mass_scale": {"normal": {"mean": 1.0, "std": -1.0}}}}, "std"),
    ({"parameters": {"uncertainty.mass_scale": {"bernoulli": 1.5}}}, "bernoulli"),
    ({"grid": {"controller.profile": []}}, "grid"),
    ({"runs": 1, "spread": 2}, "spread"),
    ({"parameters": {"uncertainty.mass_scale": {"uniform": [0.8, 1.2], "size": 0}}}, "size"),
    ({"parameters": {"disturbances.0.mean": {"horizontal": {"speed": {"uniform": [1.0, 0.0]}}}}},
     r"horizontal\.speed\.uniform"),
    ({"parameters": {"disturbances.0.mean": {"horizontal": {"speed": 3.0}}}}, r"horizontal\.speed"),
    ({"parameters": {"x": {"with_probability": {"p": 1.2, "then": {"bernoulli": 0.5}, "otherwise": 1}}}},
     r"with_probability\.p"),
    ({"parameters": {"x": {"with_probability": {"p": 0.2, "then": {"gauss": 1}, "otherwise": 1}}}},
     r"with_probability\.then"),
])
def test_a_bad_spec_names_its_field(tmp_path: Path, change: dict, named: str) -> None:
    with pytest.raises(InputError, match=named):
        load_campaign(_write(tmp_path, {**SPEC, **change}))


def test_a_distribution_on_a_field_that_does_not_exist_names_it_before_any_run(tmp_path: Path) -> None:
    spec, folder = load_campaign(_write(tmp_path, {**SPEC, "runs": 2,
                                                   "parameters": {"uncertainty.mass_scael": {"uniform": [0.8, 1.2]}}}))
    with pytest.raises(InputError, match=r"run 0: .*mass_scael"):
        run_scenarios(spec, folder, campaign_runs(spec))


WORLD = {
    "name": "w",
    "base": "s2-tracking",
    "runs": 400,
    "seed": 1,
    "overrides": ["duration_s=2", "disturbances=[{type: wind, mean: [0, 0, 0]}, "
                  "{type: rotor_fault, rotor: 1, efficiency: 1.0, t_start: 1.0}]"],
    "parameters": {
        "uncertainty.com_offsets.link2": {"uniform": [-0.01, 0.01], "size": 3},
        "disturbances.0.mean": {"horizontal": {"speed": {"uniform": [0.0, 6.0]}}},
        "disturbances.1.efficiency": {"with_probability": {"p": 0.3, "then": {"uniform": [0.75, 1.0]},
                                                           "otherwise": 1.0}},
    },
}


def test_vector_horizontal_and_mixture_draws_follow_their_definitions(tmp_path: Path) -> None:
    spec, folder = load_campaign(_write(tmp_path, WORLD))
    runs = campaign_runs(spec)
    offsets = np.array([r.parameters["uncertainty.com_offsets.link2"] for r in runs])
    assert offsets.shape == (400, 3) and np.abs(offsets).max() <= 0.01
    assert np.abs(np.corrcoef(offsets.T) - np.eye(3)).max() < 0.15  # independent axes (sd of r 0.05)
    wind = np.array([r.parameters["disturbances.0.mean"] for r in runs])
    speed = np.hypot(wind[:, 0], wind[:, 1])
    assert np.all(wind[:, 2] == 0.0) and speed.max() <= 6.0 and abs(speed.mean() - 3.0) < 0.3  # sd 0.087
    direction = np.arctan2(wind[:, 1], wind[:, 0])
    assert abs(np.mean(np.cos(direction))) < 0.15 and abs(np.mean(np.sin(direction))) < 0.15  # uniform: sd 0.035
    columns = [r.columns for r in runs]
    assert np.allclose([c["disturbances.0.mean.speed"] for c in columns], speed)
    assert np.allclose(np.radians([c["disturbances.0.mean.direction_deg"] for c in columns]) % (2 * np.pi),
                       direction % (2 * np.pi))
    assert [c["uncertainty.com_offsets.link2_y"] for c in columns] == list(offsets[:, 1])
    efficiency = np.array([r.parameters["disturbances.1.efficiency"] for r in runs])
    applied = np.array([c["disturbances.1.efficiency.applied"] for c in columns])
    assert np.all(efficiency[~applied] == 1.0) and np.all((efficiency[applied] >= 0.75) & (efficiency[applied] < 1.0))
    assert abs(applied.mean() - 0.3) < 0.07  # sd of the share 0.023
    scenarios = run_scenarios(spec, folder, runs[:3])
    for run, scenario in zip(runs, scenarios):
        assert list(scenario.disturbances[0].mean) == run.parameters["disturbances.0.mean"]
        assert list(scenario.uncertainty.com_offsets["link2"]) == run.parameters["uncertainty.com_offsets.link2"]


def test_direction_draws_are_uniform_on_the_sphere_with_their_norm(tmp_path: Path) -> None:
    """For a direction u uniform on the unit sphere E[u] = 0 and E[u u^T] = I/3 (each entry's sd over 1000
    draws: about 0.018 for the mean, 0.0095 for the diagonal of the second moment)."""
    spec, folder = load_campaign(_write(tmp_path, {**WORLD, "runs": 1000, "overrides": [
        "duration_s=2", "disturbances=[{type: push, target: end_effector, force: [0, 0, 0], t_start: 1.0, "
        "t_end: 1.3}]"], "parameters": {"disturbances.0.force": {"direction": {"norm": {"uniform": [2.0, 4.0]}}}}}))
    runs = campaign_runs(spec)
    force = np.array([r.parameters["disturbances.0.force"] for r in runs])
    norm = np.linalg.norm(force, axis=1)
    assert np.allclose(norm, [r.columns["disturbances.0.force.norm"] for r in runs])
    assert norm.min() >= 2.0 and norm.max() <= 4.0 and abs(norm.mean() - 3.0) < 0.06  # sd 0.018
    unit = force / norm[:, None]
    assert np.abs(unit.mean(axis=0)).max() < 0.08
    assert np.abs(unit.T @ unit / len(unit) - np.eye(3) / 3).max() < 0.05
    assert [r.columns["disturbances.0.force_z"] for r in runs] == list(force[:, 2])
    scenario = run_scenarios(spec, folder, runs[:1])[0]
    assert list(scenario.disturbances[0].force) == runs[0].parameters["disturbances.0.force"]


def test_paired_runs_meet_the_same_draws_at_every_grid_point(tmp_path: Path) -> None:
    spec, _ = load_campaign(_write(tmp_path, {**SPEC, "runs": 5, "paired": True}))
    runs = campaign_runs(spec)
    assert [(r.parameters, r.seed) for r in runs[:5]] == [(r.parameters, r.seed) for r in runs[5:]]
    independent = campaign_runs(load_campaign(_write(tmp_path, {**SPEC, "runs": 5}))[0])
    assert [r.parameters for r in independent[:5]] != [r.parameters for r in independent[5:]]


def test_the_bundled_robustness_campaign_loads_by_name_and_every_run_is_a_valid_scenario() -> None:
    spec, folder = load_campaign("robustness")
    runs = campaign_runs(spec)
    assert spec.runs == 200 and spec.paired and len(runs) == 400
    assert {r.grid["controller.profile"] for r in runs} == {"tuned", "paper"}
    applied = np.mean([r.columns["disturbances.2.efficiency.applied"] for r in runs[:200]])
    assert 0.2 < applied < 0.4
    for run, scenario in zip(runs[::50], run_scenarios(spec, folder, runs[::50])):
        wind, payload, fault = scenario.disturbances
        assert 0.0 <= np.hypot(*wind.mean[:2]) <= 6.0 and wind.turbulence is not None
        assert 0.0 < payload.mass <= 0.15 and 1 <= fault.rotor <= 4 and 0.75 <= fault.efficiency <= 1.0
        assert scenario.controller.profile == run.grid["controller.profile"]


def test_the_bundled_bumps_campaign_has_every_controller_profile_pair_and_short_runs() -> None:
    spec, folder = load_campaign("bumps")
    runs = campaign_runs(spec)
    assert len(runs) >= 100 and spec.paired
    assert {(r.grid["controller.type"], r.grid["controller.profile"]) for r in runs} == {
        (kind, profile) for kind in ("wbc-qp", "wbc-hqp") for profile in ("paper", "tuned")}
    scenarios = run_scenarios(spec, folder, runs[:: len(runs) // 4])
    for scenario in scenarios:
        assert scenario.duration_s <= 25.0
        pushes = [entry for entry in scenario.disturbances if entry.type == "push"]
        assert len(pushes) == 1 and all(entry.target == "end_effector" for entry in pushes)
        assert all(2.0 <= np.linalg.norm(entry.force) <= 4.0 and entry.end - entry.t_start == pytest.approx(0.3)
                   and 2.0 <= entry.t_start <= 18.0 for entry in pushes)
        assert 0.005 <= scenario.actuators.motor_time_constant <= 0.035
        assert scenario.controller.joint_observer_gain == 100.0
