"""Several runs at once, each into its own run directory, in worker processes."""

from __future__ import annotations

import multiprocessing
import shutil
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING
from pathlib import Path

from aeroarm.errors import SimulationError
from aeroarm.sim.scenario import Scenario

if TYPE_CHECKING:
    from aeroarm.sim.runner import Setup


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
    from aeroarm.experiments.run_dir import simulate_into  # in the worker: the command's imports stay light

    if job.directory.exists():  # a job rerun after its worker died: start from an empty folder again
        shutil.rmtree(job.directory)
    job.directory.mkdir(parents=True)
    return job.key, simulate_into(job.directory, job.scenario, job.setup)


ATTEMPTS = 2
"""A job whose worker process died (killed from outside, out of memory) is run again once in a new pool; the
runs are deterministic, so a rerun gives what the first would have given."""


def run_jobs(jobs: Sequence[Job], workers: int = 2,
             done: Callable[[str, dict], None] | None = None) -> dict[str, dict]:
    """Metrics by job key, in the order of ``jobs``; ``done(key, metrics)`` is called as each finishes. The
    scenarios were built (and so checked) before: no worker starts on bad input. A :class:`SimulationError`
    names the jobs when their worker died twice."""
    results: dict[str, dict] = {}
    for attempt in range(1, ATTEMPTS + 1):
        pending = [job for job in jobs if job.key not in results]
        try:
            _run_pool(pending, workers, results, done)
            break
        except BrokenProcessPool as exc:
            if attempt == ATTEMPTS:
                lost = ", ".join(job.key for job in jobs if job.key not in results)
                raise SimulationError(f"a worker process died while running {lost} ({exc}), {ATTEMPTS} times") \
                    from None
    return {job.key: results[job.key] for job in jobs}


def _run_pool(jobs: Sequence[Job], workers: int, results: dict[str, dict],
              done: Callable[[str, dict], None] | None) -> None:
    # Workers are started with Ctrl-C ignored (an ignored signal stays ignored across exec, so even a worker still
    # importing never prints a traceback); the parent terminates them when it is interrupted.
    interrupt = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        pool = ProcessPoolExecutor(max(1, min(workers, len(jobs))), mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_ignore_interrupt)
        futures = [pool.submit(_run, job) for job in jobs]  # the workers start here
    finally:
        signal.signal(signal.SIGINT, interrupt)
    try:
        for future in as_completed(futures):
            key, metrics = future.result()
            results[key] = metrics
            if done is not None:
                done(key, metrics)
    finally:  # finished, interrupted or broken: no worker outlives the call
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
