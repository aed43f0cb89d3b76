"""Run a campaign on Dask and stream one row per run to Parquet; resume an interrupted one.

One execution path: every run is a Dask future (:func:`execute_run`), on a local cluster started here
(``workers`` processes, one thread each) or on an existing scheduler (``scheduler`` address). A worker is a
long-lived process (local ones are forked from a server that has imported aeroarm: the imports are paid once),
and runs write no figures. Rows reach ``DIR/results.parquet`` (a Parquet dataset: a folder of part files that
all have one schema, :func:`results_schema`, so that pyarrow, pandas, polars and DuckDB read it whole) as runs
finish, the first at once, then at most a second apart; a run that raises is a row with status ``failed`` and
its error. The same command on the same ``DIR`` resumes: runs with a row are not rerun.

Local workers ignore SIGINT and SIGTERM (they are forked from a server that ignores them): a Ctrl-C or a
SIGTERM sent to the process group reaches this process alone, which writes the rows so far and shuts the
workers down; a worker whose client dies exits with it.
"""

from __future__ import annotations

import json
import math
import os
import time
import traceback
import uuid
from collections.abc import Callable, Collection, Iterable, Sequence
from contextlib import ExitStack
from pathlib import Path
from typing import Any, TextIO

import pyarrow as pa
import pyarrow.parquet as pq

from aeroarm import interrupts
from aeroarm.errors import InputError
from aeroarm.experiments.execution import local_client, remote_client
from aeroarm.io.run_dir import PARTIAL, adopt_directory, register_file
from aeroarm.experiments.campaign_spec import (CampaignRun, CampaignRuns, CampaignSpec, base_scenario, campaign_runs,
                                               run_scenario)
from aeroarm.sim.runner import BuildCache, build

RESULTS = "results.parquet"
PARTS = "part-*.parquet"
"""The part files of ``DIR/results.parquet``."""
STAGING = (f"{PARTIAL}part-*", f"{RESULTS}/part-*.tmp")
"""Part files being written: in ``DIR`` beside the results folder (which holds whole part files only), and in the
folder, where the version before wrote them; a killed client's are removed by the next invocation."""
SPEC_COPY = "campaign.json"
"""The spec a results folder belongs to (written at its first run): resuming with another spec is refused."""
WALL_CLOCK_COLUMNS = ("wall_time_s", "metric.wall_time_s", "metric.real_time_factor", "metric.control_step_us.median",
                      "metric.control_step_us.p99", "metric.qp.solve_time_us_median")
"""Columns that depend on the machine, not on the campaign (left out when two campaigns are compared)."""
FLUSH_EVERY_S = 1.0
TIMINGS = "timings.jsonl"
"""One line per invocation that ran runs: its timing (what the summary reports)."""
ENTRIES = frozenset({SPEC_COPY, RESULTS, TIMINGS, "summary.md", "figures", "reruns", "report.html"})
"""What a campaign folder holds."""
PROBE_S = 0.02
"""Simulated time [s] of the probe runs that find a campaign's metric columns before its first part is written."""


def execute_run(base: str, run: CampaignRun, probe_s: float | None = None) -> dict[str, Any]:
    """One campaign run in a worker: build, simulate (log in memory, no figures), its row. Never raises: an
    exception becomes status ``failed`` with the error. A probe (``probe_s`` [s]) builds the scenario whole and
    simulates its first ``probe_s`` only: a row with the columns of the run, found the way every run finds them."""
    from aeroarm.sim.metrics import compute_metrics
    from aeroarm.sim.runner import run as simulate
    from aeroarm.sim.scenario import load_scenario

    start = time.perf_counter()
    row = _run_columns(run)
    try:
        scenario = load_scenario(base, run.overrides)
        setup = build(scenario, log_in_memory=True)
        if probe_s is not None:
            scenario = scenario.model_copy(update={"duration_s": min(probe_s, scenario.duration_s)})
        metrics = compute_metrics(scenario, setup.truth, simulate(scenario, None, None, setup))
        row.update(status=metrics.status.value, cause=metrics.cause, error="",
                   warnings=len(metrics.warnings), **metrics.columns())
    except Exception as exc:  # recorded, never lost: the row says what went wrong
        row.update(status="failed", cause=f"{type(exc).__name__}: {exc}", error=traceback.format_exc(limit=3),
                   warnings=0)
    row["wall_time_s"] = time.perf_counter() - start
    return row


def _run_columns(run: CampaignRun) -> dict[str, Any]:
    """What identifies a run in its row: index, scenario seed, and its grid and drawn values as ``param.COLUMN``."""
    return {"run": run.index, "seed": run.seed, **{f"param.{key}": value for key, value in run.columns.items()}}


def results_schema(runs: Sequence[CampaignRun], metric_columns: Iterable[str]) -> pa.Schema:
    """The one schema of every part file of a campaign's results, known before the first is written: ``run``
    and ``seed`` int64, each ``param.COLUMN`` typed from its values in all ``runs`` (:func:`param_type`),
    ``status``, ``cause`` and ``error`` string, ``warnings`` int64, each of ``metric_columns`` float64,
    ``wall_time_s`` float64; any value may be null."""
    values: dict[str, list[Any]] = {}
    for run in runs:
        for key, value in _run_columns(run).items():
            values.setdefault(key, []).append(value)
    return pa.schema([
        ("run", pa.int64()), ("seed", pa.int64()),
        *((name, param_type(column)) for name, column in values.items() if name.startswith("param.")),
        ("status", pa.string()), ("cause", pa.string()), ("error", pa.string()), ("warnings", pa.int64()),
        *((name, pa.float64()) for name in dict.fromkeys(metric_columns)),
        ("wall_time_s", pa.float64()),
    ])


def param_type(values: Iterable[Any]) -> pa.DataType:
    """A parameter column's type from its values in every run, nulls aside: bool when all are booleans, int64
    when all are integers, float64 when all are numbers (integers and reals mixed) or all are null, string
    otherwise: text, and values of mixed kinds (text and numbers, booleans and numbers, lists, mappings) as their
    JSON text."""
    present = [value for value in values if value is not None]
    numbers = [value for value in present if isinstance(value, (int, float)) and not isinstance(value, bool)]
    if present and all(isinstance(value, bool) for value in present):
        return pa.bool_()
    if len(numbers) == len(present) and all(isinstance(value, int) for value in numbers) and present:
        return pa.int64()
    if len(numbers) == len(present):
        return pa.float64()
    return pa.string()


def probe_metric_columns(base: str, runs: Iterable[CampaignRun]) -> list[str]:
    """The metric columns of the rows of ``runs``, each simulated for :data:`PROBE_S` here by
    :func:`execute_run`: those of a campaign, given one run per grid point (a grid may change the controller, the
    robot, the sensing)."""
    return list(dict.fromkeys(name for run in runs for name in execute_run(base, run, PROBE_S)
                              if name.startswith("metric.")))


def read_results(directory: Path) -> pa.Table | None:
    """Every row written so far (None when there is none); part files with columns of their own are merged
    (missing columns null)."""
    parts = sorted((directory / RESULTS).glob(PARTS)) if (directory / RESULTS).is_dir() else []
    if not parts:
        return None
    tables = [pq.read_table(part) for part in parts]
    schema = pa.unify_schemas([t.schema for t in tables], promote_options="permissive")
    return pa.concat_tables([_conform(t, schema) for t in tables])


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    columns = [_cast(table.column(f.name), f.type) if f.name in table.column_names else pa.nulls(len(table), f.type)
               for f in schema]
    return pa.table(columns, schema=schema)


def _cast(column: pa.ChunkedArray, kind: pa.DataType) -> pa.ChunkedArray:
    """``column`` as ``kind``; into a string column, values that are not text as their JSON text (as rows have
    them: a part of an earlier version may hold a number or a mapping there)."""
    if kind == pa.string() and not (pa.types.is_string(column.type) or pa.types.is_null(column.type)):
        return pa.chunked_array([pa.array([_text(value) for value in column.to_pylist()], kind)])
    return column.cast(kind)


def _text(value: Any) -> str | None:
    """A value of a string column: text as itself, anything else as its JSON text, null as null."""
    return value if value is None or isinstance(value, str) else json.dumps(value)


class ResultWriter:
    """Appends rows to ``DIR/results.parquet`` as part files that all have one schema: ``schema`` and the
    ``metric.*`` columns (float64) that the parts already there, or a row, bring beyond it; when it grows, every
    part is rewritten to it. Each file is written beside the folder, then renamed into it (a killed client
    leaves no half-written part in it; the next writer removes what it left beside)."""

    def __init__(self, directory: Path, schema: pa.Schema) -> None:
        self.directory = directory
        self.folder = directory / RESULTS
        for staged in (path for pattern in STAGING for path in directory.glob(pattern)):
            staged.unlink()
        self.parts = sorted(self.folder.glob(PARTS))
        self.schema = _extended(schema, (field.name for part in self.parts for field in pq.read_schema(part)))
        self._conform_parts()  # those of an earlier invocation (or of a version that wrote parts of their own)
        self._pending: list[dict[str, Any]] = []
        self._last = -math.inf  # the first row at once, then at most FLUSH_EVERY_S apart

    def add(self, row: dict[str, Any]) -> None:
        extended = _extended(self.schema, row)
        if len(extended) > len(self.schema):  # a column the probes did not see
            self.schema = extended
            self._conform_parts()
        self._pending.append(row)
        if time.monotonic() - self._last >= FLUSH_EVERY_S:
            self.flush()

    def flush(self) -> None:
        self._last = time.monotonic()
        if not self._pending:
            return
        self.folder.mkdir(exist_ok=True)
        part = self.folder / f"part-{len(self.parts):05d}-{uuid.uuid4().hex[:8]}.parquet"
        self._write(_rows_table(self._pending, self.schema), part)
        self.parts.append(part)
        self._pending = []

    def _conform_parts(self) -> None:
        for part in self.parts:
            if not pq.read_schema(part).equals(self.schema):
                self._write(_conform(pq.read_table(part), self.schema), part)

    def _write(self, table: pa.Table, part: Path) -> None:
        staged = self.directory / f"{PARTIAL}{part.name}"
        pq.write_table(table, staged)
        register_file(part)  # listed before it is in place: the folder stays the campaign's whatever happens
        os.replace(staged, part)


def _extended(schema: pa.Schema, names: Iterable[str]) -> pa.Schema:
    """``schema`` with the columns of ``names`` it lacks, float64 (metric columns: no other can be missing)."""
    known = set(schema.names)
    for name in dict.fromkeys(names):
        if name not in known:
            if not name.startswith("metric."):
                raise ValueError(f"{name}: not a column of a campaign's results")
            schema = schema.append(pa.field(name, pa.float64()))
    return schema


def _rows_table(rows: list[dict[str, Any]], schema: pa.Schema) -> pa.Table:
    """``rows`` as a table of ``schema``: a column that a row lacks is null there; a string column's values that
    are not text are their JSON text."""
    def cells(name: str, kind: pa.DataType) -> list[Any]:
        values = [row.get(name) for row in rows]
        return [_text(value) for value in values] if kind == pa.string() else values

    return pa.table([pa.array(cells(field.name, field.type), field.type) for field in schema], schema=schema)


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
                 checked: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Run every run of ``spec`` that has no row in ``out`` yet (an aeroarm campaign folder:
    :func:`~aeroarm.io.run_dir.grown_directory`); ``checked(count, total)`` as the scenarios of the runs to do are
    checked, ``on_row(row, done, total)`` after each run. Returns the campaign's timing: runs done now and before,
    wall time, workers, serial-equivalent time (also appended to ``out/timings.jsonl`` when runs ran). A
    ``scheduler`` that does not answer is an InputError, before the scenarios are checked."""
    from distributed import as_completed

    with ExitStack() as stack:
        remote = None if scheduler is None else stack.enter_context(remote_client(scheduler))
        existing = read_results(out)
        done_before = set(existing.column("run").to_pylist()) if existing is not None else set()
        base, runs = prepare(spec, folder, done_before, checked)
        _claim(out, spec)
        # The metric columns, from one short probe per grid point (runs are grid point by grid point).
        writer = ResultWriter(out, results_schema(runs, probe_metric_columns(base, runs[::spec.runs])))
        pending = [run for run in runs if run.index not in done_before]
        interrupts.check()
        client = remote if remote is not None else stack.enter_context(local_client(workers))
        n_workers = len(client.scheduler_info()["workers"])
        serial, ran = 0.0, 0
        start = time.perf_counter()  # the campaign's wall time, from the moment its workers are there
        futures = {client.submit(execute_run, base, run, key=f"aeroarm-{spec.name}-{run.index}-{uuid.uuid4().hex[:8]}",
                                 pure=False): run for run in pending}
        try:
            for future in as_completed(list(futures)):
                row = _row_of(future, futures[future])
                interrupts.check()
                with interrupts.deferred():  # a row is counted in the timing when, and only when, it is written
                    writer.add(row)
                    serial += row["wall_time_s"]
                    ran += 1
                if on_row is not None:
                    on_row(row, len(done_before) + ran, len(runs))
        finally:  # interrupted or not (a second signal waits): the rows so far, the timing of the runs they hold
            with interrupts.deferred():
                writer.flush()
                client.cancel(list(futures))
                wall = time.perf_counter() - start
                timing = {"runs": len(runs), "ran": ran, "before": len(done_before), "wall_time_s": wall,
                          "workers": n_workers, "serial_time_s": serial,
                          "parallel_efficiency": serial / (n_workers * wall) if ran and wall > 0 else None}
                if ran:
                    register_file(out / TIMINGS)
                    with (out / TIMINGS).open("a") as file:
                        file.write(json.dumps(timing) + "\n")
    return timing


def adopt_earlier_folder(out: Path) -> None:
    """A campaign folder the version before wrote (no manifest: its spec copy and nothing but a campaign's
    entries) becomes an aeroarm campaign output, so that the same command resumes it."""
    if (out / SPEC_COPY).is_file():
        adopt_directory(out, "campaign", ENTRIES)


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
    register_file(copy)
    copy.write_text(text)


def _row_of(future: Any, run: CampaignRun) -> dict[str, Any]:
    """The future's row; a future that erred (its worker died more often than the scheduler retries) is a
    ``failed`` row with the error."""
    try:
        return future.result()
    except Exception as exc:
        return {**_run_columns(run), "status": "failed", "cause": f"{type(exc).__name__}: {exc}", "error": repr(exc),
                "warnings": 0, "wall_time_s": 0.0}


