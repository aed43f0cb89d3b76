"""Run directories: config.yaml, log.h5, metrics.json, figures/ — written atomically (never half-written)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from aeroarm.io.figures import write_figures
from aeroarm.io.log import write_log
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.runner import RunLog
from aeroarm.sim.scenario import Scenario, scenario_yaml


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """Yield a temporary sibling of ``out`` to fill; on success it replaces ``out``, on error it is removed."""
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    try:
        yield staging
        if out.exists():
            shutil.rmtree(out)
        os.replace(staging, out)
    finally:
        if staging.exists():
            shutil.rmtree(staging)


def write_run_files(directory: Path, scenario: Scenario, robot: RobotDescription, log: RunLog, metrics: dict) -> None:
    """The files of one run into an existing ``directory``; ``robot`` is the true (plant) description."""
    config = scenario_yaml(scenario)
    (directory / "config.yaml").write_text(config)
    write_log(directory / "log.h5", log, config, scenario.seed)
    (directory / "metrics.json").write_text(json.dumps(metrics, indent=2))
    write_figures(directory / "figures", log.arrays, robot)
