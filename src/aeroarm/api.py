"""The Python API beside the command line: load a scenario, change it, run it, get its metrics and log back.

    import aeroarm
    scenario = aeroarm.load_scenario("s2-tracking", ["duration_s=10", "controller.type=geometric"])
    result = aeroarm.simulate(scenario)
    result.status, result.metrics["rmse_base_m"], result.arrays["base_position"]

``simulate`` checks the scenario before it runs (:class:`aeroarm.errors.InputError` naming the field). A run
that goes wrong — the physics, the tracking, the limits, or a controller raising
:class:`aeroarm.errors.SimulationError` — is not an exception: its ``status`` says so (``ok``, ``lost``,
``diverged`` or ``failed``) with ``cause``. Any other exception from a controller of one's own propagates: it
is a bug in that controller. Frames and units of every array: :mod:`aeroarm.conventions` (world ENU, base FLU, SI).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from aeroarm.control.controller import Controller
from aeroarm.errors import InputError
from aeroarm.experiments.run_dir import simulate_into
from aeroarm.io.log import read_log
from aeroarm.io.run_dir import staged_directory
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.status import RunStatus
from aeroarm.sim.runner import Setup, build, run
from aeroarm.sim.scenario import Scenario, load_scenario
from aeroarm.world.effect import Effect

__all__ = ["ControllerFactory", "Result", "load_scenario", "simulate"]

ControllerFactory = Callable[[Scenario, Setup], Controller]
"""Makes a controller of one's own for a run: from the scenario (its control period is
``scenario.control_period``) and what it built (``setup.model``, the controller's model of the robot)."""


@dataclass(frozen=True)
class Result:
    """A finished run: its scenario, metrics (a typed :class:`~aeroarm.sim.records.RunMetrics`, also readable by
    the keys of metrics.json), log columns and, when written, its run directory (config.yaml, log.h5,
    metrics.json, figures/)."""

    scenario: Scenario
    metrics: RunMetrics
    directory: Path | None
    _columns: dict[str, np.ndarray] | None = None

    @property
    def status(self) -> RunStatus:
        return self.metrics.status

    @property
    def cause(self) -> str:
        return self.metrics.cause

    @cached_property
    def arrays(self) -> dict[str, np.ndarray]:
        """Every logged column by name, one row per control step (read from log.h5 for a written run)."""
        return self._columns if self._columns is not None else read_log(self.directory / "log.h5")


def simulate(scenario: str | Path | Scenario, overrides: Sequence[str] = (), out: str | Path | None = None,
             controller: ControllerFactory | None = None,
             progress: Callable[[float], None] | None = None, effects: Sequence[Effect] = ()) -> Result:
    """Run ``scenario`` (a bundled name, a YAML path or a :class:`Scenario`, with ``key=value`` overrides) and
    return its :class:`Result`. With ``out`` the run is written into that folder as ``aeroarm run`` writes one
    (atomically; an earlier run there is replaced); otherwise the log stays in memory. ``controller`` replaces the
    configured controller by one of one's own (see :data:`ControllerFactory`); ``effects`` add effects of one's
    own to the world (:class:`aeroarm.world.effect.Effect`: what they do to the plant, the sensors and what the
    controller is told; their own log columns); ``progress(t)`` is called with the simulated time [s]."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(str(scenario), list(overrides))
    elif overrides:
        raise InputError("overrides apply to a scenario name or file: pass those, or give load_scenario(name, "
                         "overrides) to simulate")
    setup = build(scenario, log_in_memory=out is None)
    own = controller(scenario, setup) if controller is not None else None
    if out is None:
        log = run(scenario, None, progress, setup, own, effects)
        return Result(scenario, compute_metrics(scenario, setup.truth, log), None, log.read())
    out = Path(out)
    with staged_directory(out, "run") as staging:
        metrics = simulate_into(staging, scenario, setup, progress, own, effects)
    return Result(scenario, metrics, out)
