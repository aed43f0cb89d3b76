"""Several runs at once, each into its own run directory, in worker processes."""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from aeroarm.experiments.run_dir import simulate_into
from aeroarm.sim.runner import Setup
from aeroarm.sim.scenario import Scenario


@dataclass(frozen=True)
class Job:
    """One run: its key, its run directory (created by the worker), the scenario and what it built."""

    key: str
    directory: Path
    scenario: Scenario
    setup: Setup


def _ignore_interrupt() -> None:
    """Workers leave Ctrl-C to the parent, which terminates them (also for a worker the pool starts later)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run(job: Job) -> tuple[str, dict]:
    job.directory.mkdir(parents=True)
    return job.key, simulate_into(job.directory, job.scenario, job.setup)


def run_jobs(jobs: Sequence[Job], workers: int = 2,
             done: Callable[[str, dict], None] | None = None) -> dict[str, dict]:
    """Metrics by job key, in the order of ``jobs``; ``done(key, metrics)`` is called as each finishes. The
    scenarios were built (and so checked) before: no worker starts on bad input."""
    results = {}
    # Workers are started with Ctrl-C ignored (an ignored signal stays ignored across exec, so even a worker still
    # importing never prints a traceback); the parent terminates them when it is interrupted.
    interrupt = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        pool = multiprocessing.get_context("spawn").Pool(max(1, min(workers, len(jobs))), initializer=_ignore_interrupt)
    finally:
        signal.signal(signal.SIGINT, interrupt)
    with pool:
        for key, metrics in pool.imap_unordered(_run, jobs):  # leaving the block terminates the workers
            results[key] = metrics
            if done is not None:
                done(key, metrics)
    return {job.key: results[job.key] for job in jobs}
