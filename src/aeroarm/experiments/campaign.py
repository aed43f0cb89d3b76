"""Run a campaign on Dask and stream one row per run to Parquet; resume an interrupted one.

One execution path: every run is a Dask future (:func:`execute_run`), on a local cluster started here
(``workers`` processes, one thread each) or on an existing scheduler (``scheduler`` address). A worker is a
long-lived process: the interpreter and the imports are paid once per worker, not per run, and runs write no
figures. Rows reach ``DIR/results.parquet`` (a Parquet dataset: a folder of part files that pyarrow, pandas,
polars or DuckDB read as one table) as runs finish, at most a second apart; a run that raises is a row with
status ``failed`` and its error. The same command on the same ``DIR`` resumes: runs with a row are not rerun.
"""

from __future__ import annotations

import json
import logging
import math
import os
import time
import traceback
import uuid
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import Any, TextIO

import pyarrow as pa
import pyarrow.parquet as pq

from aeroarm.errors import InputError
from aeroarm.experiments.campaign_spec import (CampaignRun, CampaignRuns, CampaignSpec, base_scenario, campaign_runs,
                                               run_scenario)
from aeroarm.sim.runner import BuildCache, build

RESULTS = "results.parquet"
SPEC_COPY = "campaign.json"
"""The spec a results folder belongs to (written at its first run): resuming with another spec is refused."""
WALL_CLOCK_COLUMNS = ("wall_time_s", "metric.wall_time_s", "metric.real_time_factor", "metric.control_step_us.median",
                      "metric.control_step_us.p99", "metric.qp.solve_time_us_median")
"""Columns that depend on the machine, not on the campaign (left out when two campaigns are compared)."""
FLUSH_EVERY_S = 1.0
TIMINGS = "timings.jsonl"
"""One line per invocation that ran runs: its timing (what the summary reports)."""


def execute_run(base: str, run: CampaignRun) -> dict[str, Any]:
    """One campaign run in a worker: build, simulate (log in memory, no figures), its row. Never raises: an
    exception becomes status ``failed`` with the error."""
    from aeroarm.sim.metrics import compute_metrics
    from aeroarm.sim.runner import run as simulate
    from aeroarm.sim.scenario import load_scenario

    start = time.perf_counter()
    row = _run_columns(run)
    try:
        scenario = load_scenario(base, run.overrides)
        setup = build(scenario)
        metrics = compute_metrics(scenario, setup.truth, simulate(scenario, None, None, setup))
        row.update(status=metrics["status"], cause=metrics["cause"], error="",
                   warnings=len(metrics["warnings"]), **flat_metrics(metrics))
    except Exception as exc:  # recorded, never lost: the row says what went wrong
        row.update(status="failed", cause=f"{type(exc).__name__}: {exc}", error=traceback.format_exc(limit=3),
                   warnings=0)
    row["wall_time_s"] = time.perf_counter() - start
    return row


def _run_columns(run: CampaignRun) -> dict[str, Any]:
    """What identifies a run in its row: index, scenario seed, and its grid and drawn values as ``param.COLUMN``."""
    return {"run": run.index, "seed": run.seed, **{f"param.{key}": value for key, value in run.columns.items()}}


def flat_metrics(metrics: Mapping[str, Any], prefix: str = "metric.") -> dict[str, float | None]:
    """Every number of ``metrics`` as a column: nested keys joined by dots, per-axis lists of three with
    _x/_y/_z, other lists by index; text and the warnings left out (they have their own columns)."""
    out: dict[str, float | None] = {}
    for key, value in metrics.items():
        if key in ("warnings", "status", "cause", "scenario", "seed"):
            continue
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flat_metrics(value, f"{name}."))
        elif isinstance(value, list) and all(isinstance(v, Mapping) for v in value):  # per disturbance entry
            for k, entry in enumerate(value):
                out.update(flat_metrics(entry, f"{name}.{k}."))
        elif isinstance(value, list):
            labels = ("x", "y", "z") if len(value) == 3 and key.startswith("rmse") else range(len(value))
            out.update({f"{name}_{label}": _number(v) for label, v in zip(labels, value)})
        elif isinstance(value, bool) or isinstance(value, (int, float)) or value is None:
            out[name] = _number(value)
    return out


def _number(value: Any) -> float | None:
    if value is None or isinstance(value, (str, list, dict)):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def read_results(directory: Path) -> pa.Table | None:
    """Every row written so far (None when there is none); part files with columns of their own are merged
    (missing columns null)."""
    parts = sorted((directory / RESULTS).glob("part-*.parquet")) if (directory / RESULTS).is_dir() else []
    if not parts:
        return None
    tables = [pq.read_table(part) for part in parts]
    schema = pa.unify_schemas([t.schema for t in tables], promote_options="permissive")
    return pa.concat_tables([_conform(t, schema) for t in tables])


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    columns = [table.column(f.name).cast(f.type) if f.name in table.column_names else pa.nulls(len(table), f.type)
               for f in schema]
    return pa.table(columns, schema=schema)


class ResultWriter:
    """Appends rows to ``DIR/results.parquet`` as part files, each written whole and then renamed into place (a
    killed client leaves no half-written file)."""

    def __init__(self, directory: Path) -> None:
        self.folder = directory / RESULTS
        self.folder.mkdir(parents=True, exist_ok=True)
        self._pending: list[dict[str, Any]] = []
        self._last = time.monotonic()
        self._parts = len(list(self.folder.glob("part-*.parquet")))

    def add(self, row: dict[str, Any]) -> None:
        self._pending.append(row)
        if time.monotonic() - self._last >= FLUSH_EVERY_S:
            self.flush()

    def flush(self) -> None:
        self._last = time.monotonic()
        if not self._pending:
            return
        columns = dict.fromkeys(key for row in self._pending for key in row)  # every row's, in order
        table = pa.Table.from_pydict({key: [row.get(key) for row in self._pending] for key in columns})
        final = self.folder / f"part-{self._parts:05d}-{uuid.uuid4().hex[:8]}.parquet"
        staging = final.with_suffix(".tmp")
        pq.write_table(table, staging)
        os.replace(staging, final)
        self._parts += 1
        self._pending = []


def prepare(spec: CampaignSpec, folder: Path, done: Collection[int] = frozenset(),
            checked: Callable[[int, int], None] | None = None) -> tuple[str, CampaignRuns]:
    """The base scenario as workers load it and the campaign's runs (built when asked for). Every run without a
    row yet (``done``: the indices of those with one) is checked before any starts, one after another: its
    scenario's fields, then the pre-flight of :func:`~aeroarm.sim.runner.build` with its log in memory (as a
    worker keeps it); InputError naming the run otherwise. What runs share is checked once (a
    :class:`~aeroarm.sim.runner.BuildCache`: the robot, a feasibility verdict, the size of a logged row).
    ``checked(count, total)`` is called after each run checked."""
    base = base_scenario(spec, folder)
    runs = campaign_runs(spec)
    cache = BuildCache()
    todo = [index for index in range(len(runs)) if index not in done]
    for count, index in enumerate(todo, 1):
        run = runs[index]
        try:
            build(run_scenario(spec, base, run), log_in_memory=True, cache=cache)
        except InputError as exc:
            raise InputError(f"campaign {spec.name}, run {run.index}: {exc}") from None
        if checked is not None:
            checked(count, len(todo))
    return base, runs


def checking_lines(name: str, stream: TextIO) -> Callable[[int, int], None]:
    """Progress of :func:`prepare` as lines on ``stream``: one per tenth of the runs checked (a log file reads it
    as a terminal does)."""
    start = time.monotonic()

    def line(count: int, total: int) -> None:
        if count == total or (10 * count) // total != (10 * (count - 1)) // total:
            print(f"{name}: {count}/{total} scenarios checked, {time.monotonic() - start:.0f} s", file=stream,
                  flush=True)

    return line


def run_campaign(spec: CampaignSpec, folder: Path, out: Path, workers: int | None = None,
                 scheduler: str | None = None, on_row: Callable[[dict[str, Any], int, int], None] | None = None,
                 ) -> dict[str, Any]:
    """Run every run of ``spec`` that has no row in ``out`` yet; ``on_row(row, done, total)`` after each. Returns
    the campaign's timing: runs done now and before, wall time, workers, serial-equivalent time (also appended
    to ``out/timings.jsonl`` when runs ran)."""
    from distributed import Client, LocalCluster, as_completed

    base, runs = prepare(spec, folder)
    _claim(out, spec)
    existing = read_results(out)
    done_before = set(existing.column("run").to_pylist()) if existing is not None else set()
    pending = [run for run in runs if run.index not in done_before]
    writer = ResultWriter(out)
    serial, ran = 0.0, 0
    with _client(Client, LocalCluster, workers, scheduler) as client:
        n_workers = len(client.scheduler_info()["workers"])
        start = time.perf_counter()  # the campaign's wall time, from the moment its workers are there
        futures = {client.submit(execute_run, base, run, key=f"aeroarm-{spec.name}-{run.index}-{uuid.uuid4().hex[:8]}",
                                 pure=False): run for run in pending}
        try:
            for future in as_completed(list(futures)):
                row = _row_of(future, futures[future])
                serial += row["wall_time_s"]
                ran += 1
                writer.add(row)
                if on_row is not None:
                    on_row(row, len(done_before) + ran, len(runs))
        finally:  # interrupted or not: the rows so far, and the timing of the runs they hold
            writer.flush()
            for future in futures:
                future.cancel()
            wall = time.perf_counter() - start
            timing = {"runs": len(runs), "ran": ran, "before": len(done_before), "wall_time_s": wall,
                      "workers": n_workers, "serial_time_s": serial,
                      "parallel_efficiency": serial / (n_workers * wall) if ran and wall > 0 else None}
            if ran:
                with (out / TIMINGS).open("a") as file:
                    file.write(json.dumps(timing) + "\n")
    return timing


def _claim(out: Path, spec: CampaignSpec) -> None:
    """``out`` holds this campaign's rows (or none yet): InputError when it holds another campaign's."""
    copy = out / SPEC_COPY
    text = spec.model_dump_json(indent=2)
    if copy.is_file():
        if copy.read_text() != text:
            raise InputError(f"{out}: holds the rows of another campaign spec ({copy} differs); choose another --out")
        return
    if (out / RESULTS).exists():
        raise InputError(f"{out}: has {RESULTS} but no {SPEC_COPY}: not this campaign's folder")
    out.mkdir(parents=True, exist_ok=True)
    copy.write_text(text)


def _row_of(future: Any, run: CampaignRun) -> dict[str, Any]:
    """The future's row; a future that erred (its worker died more often than the scheduler retries) is a
    ``failed`` row with the error."""
    try:
        return future.result()
    except Exception as exc:
        return {**_run_columns(run), "status": "failed", "cause": f"{type(exc).__name__}: {exc}", "error": repr(exc),
                "warnings": 0, "wall_time_s": 0.0}


class _client:
    """A Dask client on ``scheduler``, or on a local cluster of ``workers`` processes (default: one per core)."""

    def __init__(self, client: type, cluster: type, workers: int | None, scheduler: str | None) -> None:
        self._make = lambda: client(scheduler) if scheduler is not None else client(cluster(
            n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
            dashboard_address=":0", silence_logs=logging.ERROR))

    def __enter__(self) -> Any:
        self.client = self._make()
        return self.client

    def __exit__(self, *exc: object) -> None:
        cluster = getattr(self.client, "cluster", None)
        self.client.close()
        if cluster is not None:
            cluster.close()

