"""Output directories (a run's config.yaml, log.h5, metrics.json, figures/; reproduce's table; an export's CSVs),
written atomically: the new output is staged in a hidden sibling folder and swapped in by renames, so an earlier
output stays intact until the new one is complete, and nothing is left half-written when anything fails."""

from __future__ import annotations

import json
import os
import sys
import tempfile
import shutil
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from aeroarm.errors import InputError
from aeroarm.io.figures import write_figures
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import Setup, run
from aeroarm.sim.scenario import Scenario, scenario_yaml

MARKERS = ("metrics.json", "table.md", "export.json")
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
        raise InputError(f"--out {out}: exists and is not an aeroarm output directory (no metrics.json, "
                         "table.md or export.json); give a new or empty folder")
    return resolved


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """Yield a new hidden sibling of ``out`` to fill. On success the old ``out`` (if any) is renamed aside, the
    staging folder renamed to ``out``, and the old one deleted; on any error (Ctrl-C included) the staging folder
    is deleted and ``out`` is untouched. Checks ``out`` first (:func:`check_output_directory`) and fails with an
    :class:`InputError` when its folder is not writable, before the caller does any work."""
    out = check_output_directory(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}-new-", dir=out.parent))
    except OSError as exc:
        raise InputError(f"--out {out}: cannot write in {out.parent} ({exc.strerror or exc})") from exc
    try:
        yield staging
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private; the result is an ordinary folder
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}-old-", dir=out.parent))
            os.replace(out, old / out.name)
        os.replace(staging, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
            if old.exists():
                print(f"aeroarm: warning: the previous output, moved to {old}, could not be deleted", file=sys.stderr)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)


def simulate_into(directory: Path, scenario: Scenario, setup: Setup,
                  progress: Callable[[float], None] | None = None) -> dict:
    """Run ``scenario`` (built as ``setup``) with its log streamed to ``directory/log.h5`` (an existing, empty
    folder), then write config.yaml, metrics.json and figures/ beside it; return the metrics."""
    log = run(scenario, directory / "log.h5", progress, setup)
    metrics = compute_metrics(scenario, setup.truth, log)
    (directory / "config.yaml").write_text(scenario_yaml(scenario))
    (directory / "metrics.json").write_text(json.dumps(metrics, indent=2))
    if log.steps.n_steps:  # a run that stopped before its first control step has nothing to plot
        write_figures(directory / "figures", log.columns(), setup.truth)
    return metrics
