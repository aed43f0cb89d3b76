"""One run into a run directory: log.h5 (streamed while it runs), config.yaml, metrics.json and figures/."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

from aeroarm.control.controller import Controller
from aeroarm.io.figures import write_figures
from aeroarm.io.report import write_run_report
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.runner import Setup, run
from aeroarm.sim.scenario import Scenario, disturbance_windows, scenario_yaml
from aeroarm.world.effect import Effect


def simulate_into(directory: Path, scenario: Scenario, setup: Setup,
                  progress: Callable[[float], None] | None = None, controller: Controller | None = None,
                  effects: Sequence[Effect] = ()) -> RunMetrics:
    """Run ``scenario`` (built as ``setup``; with ``controller`` instead of the configured one when given, and the
    world's ``effects`` added to its disturbances) with its log streamed to ``directory/log.h5`` (an existing,
    empty folder), then write config.yaml, metrics.json and figures/ beside it, and the page report.html; return
    the metrics."""
    log = run(scenario, directory / "log.h5", progress, setup, controller, effects)
    metrics = compute_metrics(scenario, setup.truth, log)
    (directory / "config.yaml").write_text(scenario_yaml(scenario))
    (directory / "metrics.json").write_text(json.dumps(metrics.to_json(), indent=2, allow_nan=False))
    if log.steps.n_steps:  # a run that stopped before its first control step has nothing to plot
        levels = [name.replace(",", "+") for name in str(log.attrs.get("hqp_levels", "")).split(";") if name]
        write_figures(directory / "figures", log.columns(), setup.truth, disturbance_windows(scenario), levels)
    write_run_report(directory)
    return metrics
