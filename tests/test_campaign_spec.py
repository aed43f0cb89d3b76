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
])
def test_a_bad_spec_names_its_field(tmp_path: Path, change: dict, named: str) -> None:
    with pytest.raises(InputError, match=named):
        load_campaign(_write(tmp_path, {**SPEC, **change}))


def test_a_distribution_on_a_field_that_does_not_exist_names_it_before_any_run(tmp_path: Path) -> None:
    spec, folder = load_campaign(_write(tmp_path, {**SPEC, "runs": 2,
                                                   "parameters": {"uncertainty.mass_scael": {"uniform": [0.8, 1.2]}}}))
    with pytest.raises(InputError, match=r"run 0: .*mass_scael"):
        run_scenarios(spec, folder, campaign_runs(spec))
