"""Run directories: config.yaml, log.h5, metrics.json, figures/ — written atomically (never half-written)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from aeroarm.errors import InputError
from aeroarm.io.figures import write_figures
from aeroarm.io.log import write_log
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.runner import RunLog
from aeroarm.sim.scenario import Scenario, scenario_yaml


MARKERS = ("metrics.json", "table.md")
"""A directory holding one of these was written by aeroarm and may be replaced."""


def check_output_directory(out: Path) -> Path:
    """``out`` resolved; an :class:`InputError` if writing there could destroy something not ours: the current
    directory or one of its parents, a file, or an existing directory that is not an aeroarm output."""
    resolved = out.resolve()
    if resolved == Path.cwd().resolve() or resolved in Path.cwd().resolve().parents:
        raise InputError(f"--out {out}: is the current directory or one of its parents; give a new folder")
    if resolved.exists() and not resolved.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")
    if resolved.is_dir() and any(resolved.iterdir()) and not any((resolved / m).is_file() for m in MARKERS):
        raise InputError(f"--out {out}: exists and is not an aeroarm output directory (no metrics.json or "
                         "table.md); give a new or empty folder")
    return resolved


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """Yield a temporary sibling of ``out`` to fill; on success it replaces ``out``, on error it is removed.
    Call :func:`check_output_directory` first."""
    out = check_output_directory(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    try:
        yield staging
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private; the result is an ordinary folder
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
    if log.arrays:  # a run that stopped before its first control step has nothing to plot
        write_figures(directory / "figures", log.arrays, robot)
