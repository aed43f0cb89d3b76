"""One way to run many runs, for ``reproduce``, ``compare`` and ``campaign`` alike: every run a Dask future, on a
local cluster started here or on a running scheduler (``--scheduler ADDRESS``).

A local cluster is ``workers`` processes (one thread each) forked from a server that imports aeroarm once and
ignores SIGINT and SIGTERM, so that a terminal's Ctrl-C stops the command alone, which shuts the cluster down.
A worker that dies (killed from outside, out of memory) is restarted by its nanny and its run is given to a
worker again, once (:data:`ALLOWED_FAILURES`; a running scheduler keeps its own setting); a second death is the
run's error: a failed row in a campaign, a :class:`~aeroarm.errors.SimulationError` naming the runs in
:func:`run_jobs`. Runs are deterministic, so a rerun gives what the first would have given.

:func:`run_jobs` runs whole runs into run folders: the worker simulates into a folder of its own and sends the
folder's files back, so that a scheduler on other machines needs no shared file system.
"""

from __future__ import annotations

import logging
import os
import shutil
import signal
import tempfile
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aeroarm import interrupts
from aeroarm.errors import InputError, SimulationError
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.scenario import Scenario

if TYPE_CHECKING:
    from aeroarm.sim.runner import Setup

SCHEDULER_TIMEOUT_S = 5.0
"""How long a ``scheduler`` address has to answer."""
ALLOWED_FAILURES = 1
"""Worker deaths a run survives on a local cluster (it is run again that many times)."""
FORK_SERVER_IMPORTS = ("distributed", "aeroarm.experiments.campaign", "aeroarm.experiments.run_dir",
                       "aeroarm.sim.metrics", "aeroarm.sim.runner")
"""What the server that forks the local workers imports, once: no worker pays for it."""


@dataclass(frozen=True)
class Job:
    """One run into its folder: ``directory`` (made by :func:`run_jobs`), the scenario and what :func:`build`
    made of it (the checks done before any run starts)."""

    key: str
    directory: Path
    scenario: Scenario
    setup: Setup


def checked_jobs(out: Path, scenarios: dict[str, Scenario]) -> list[Job]:
    """One job per scenario, into ``out/runs/KEY``, each built (its pre-flight) and all their folders' disk
    checked, before any runs."""
    from aeroarm.sim.preflight import check_disk
    from aeroarm.sim.runner import build  # here: a command chooses its video backend before MuJoCo loads

    jobs = [Job(key, out / "runs" / key, scenario, build(scenario)) for key, scenario in scenarios.items()]
    check_disk([job.setup.footprint for job in jobs], out)
    return jobs


def run_jobs(make_jobs: Callable[[], Sequence[Job]], workers: int = 2,
             done: Callable[[str, RunMetrics], None] | None = None,
             scheduler: str | None = None) -> tuple[list[Job], dict[str, RunMetrics]]:
    """The jobs ``make_jobs`` builds (after ``scheduler``, if given, has answered: bad input fails first) and
    their metrics by key, in their order; ``done(key, metrics)`` as each finishes, its folder written. A
    :class:`SimulationError` names the runs whose worker died more than :data:`ALLOWED_FAILURES` times (the others
    are done)."""
    from distributed import as_completed

    with ExitStack() as stack:
        remote = None if scheduler is None else stack.enter_context(remote_client(scheduler))
        jobs = list(make_jobs())
        interrupts.check()
        client = remote if remote is not None else stack.enter_context(local_client(min(workers, len(jobs))))
        futures = {client.submit(_simulate, job.scenario, job.setup, key=f"aeroarm-{job.key}-{uuid.uuid4().hex[:8]}",
                                 pure=False): job for job in jobs}
        results: dict[str, RunMetrics] = {}
        lost: list[str] = []
        try:
            for future in as_completed(list(futures)):
                job = futures[future]
                try:
                    metrics, files = future.result()
                except Exception as exc:  # its worker died every time (KilledWorker), or the run raised
                    if type(exc).__name__ != "KilledWorker":
                        raise
                    lost.append(job.key)
                    continue
                _write_files(job.directory, files)
                results[job.key] = metrics
                if done is not None:
                    done(job.key, metrics)
        finally:
            with interrupts.deferred():
                client.cancel(list(futures))
    if lost:
        raise SimulationError(f"a worker process died while running {', '.join(lost)}, "
                              f"{ALLOWED_FAILURES + 1} times")
    return jobs, {job.key: results[job.key] for job in jobs}


def _simulate(scenario: Scenario, setup: Setup) -> tuple[RunMetrics, dict[str, bytes]]:
    """In a worker: the run into a folder of its own; its metrics and its files by relative path."""
    from aeroarm.experiments.run_dir import simulate_into

    folder = Path(tempfile.mkdtemp(prefix="aeroarm-run-"))
    try:
        metrics = simulate_into(folder, scenario, setup)
        return metrics, {path.relative_to(folder).as_posix(): path.read_bytes()
                         for path in sorted(folder.rglob("*")) if path.is_file()}
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _write_files(directory: Path, files: dict[str, bytes]) -> None:
    """A run's folder from its files (relative POSIX paths)."""
    for name, data in files.items():
        path = directory / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)


@contextmanager
def remote_client(address: str) -> Iterator[Any]:
    """A client of the Dask scheduler at ``address``; InputError naming it when none answers within
    :data:`SCHEDULER_TIMEOUT_S` or the address is malformed."""
    from distributed import Client

    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, ValueError, TypeError) as exc:  # nothing there, or not an address: bad input
        raise InputError(f"{address}: expected the address of a running Dask scheduler, e.g. "
                         f"tcp://host:8786 ({exc})", option="--scheduler") from None
    try:
        yield client
    finally:
        with interrupts.deferred():
            client.close()


@contextmanager
def local_client(workers: int | None) -> Iterator[Any]:
    """A client of a local cluster of ``workers`` processes (default: one per core), forked from a server that
    ignores SIGINT and SIGTERM (a worker that the nanny restarts too): the signals of the process group stop this
    process alone, which shuts the cluster down; its log is silent (a run whose worker died twice is its caller's
    error). A signal while the cluster starts is delivered once it is up (a cluster stopped half started
    leaves its workers to print their errors)."""
    import dask
    from distributed import Client, LocalCluster

    config = {"distributed.worker.multiprocessing-method": "forkserver",
              "distributed.scheduler.allowed-failures": ALLOWED_FAILURES}
    with dask.config.set(config), ExitStack() as stack:
        with interrupts.deferred():
            _start_fork_server()
            cluster = stack.enter_context(LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                dashboard_address=":0", silence_logs=logging.CRITICAL))
            client = stack.enter_context(Client(cluster))
        try:
            yield client
        finally:  # nor shut down halfway (the rest would wait for the interpreter's exit)
            with interrupts.deferred():
                stack.close()


def _start_fork_server() -> None:
    """Start multiprocessing's fork server with SIGINT and SIGTERM ignored (from the main thread), which its
    children inherit, and :data:`FORK_SERVER_IMPORTS` imported. Once per process (a server already running is
    kept)."""
    import multiprocessing
    from multiprocessing import forkserver

    multiprocessing.get_context("forkserver").set_forkserver_preload(list(FORK_SERVER_IMPORTS))
    try:
        previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in interrupts.SIGNALS}
    except ValueError:  # not the main thread: the workers get the default handlers
        previous = {}
    try:
        forkserver.ensure_running()  # a fork and an exec: a signal in these milliseconds is lost
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
