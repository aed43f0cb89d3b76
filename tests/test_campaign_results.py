"""A campaign's results and signals: every part file of DIR/results.parquet has one schema (pyarrow, pandas,
polars and DuckDB read it whole, with ok, lost and failed rows), a column the probes missed and the parts of
an earlier version are conformed; Ctrl-C and SIGTERM to the process group give one line, 130/143, no process
left and a folder that resumes, and an interrupt before any row names no folder; an unreachable scheduler is bad
input."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import duckdb
import pandas
import polars
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from aeroarm.cli import main
from aeroarm.experiments.campaign import RESULTS, ResultWriter, read_results, results_schema
from aeroarm.experiments.campaign_spec import CampaignRun

pytestmark = pytest.mark.slow  # campaigns on Dask clusters, subprocesses: not in `-m "not slow"`

MIXED = {
    "name": "mixed",
    "base": "s1-setpoint",
    "overrides": ["duration_s=0.5", "controller.type=geometric", "health.warn_base_error_m=5e-5",
                  "health.lost_after_s=0.01"],
    "grid": {
        # A known loss of a quadrotor's rotor at t = 0: a run that fails at its first step, with no metrics.
        "disturbances": [[], [{"type": "rotor_fault", "rotor": 3, "efficiency": 0.0, "t_start": 0.0,
                               "known_to_controller": True}]],
        # A lost-tracking threshold that any base error exceeds: a lost run; an integer and a real, which one
        # column holds.
        "health.lost_base_error_m": [1, 1e-4],
    },
}


def _write_spec(tmp_path: Path, spec: dict) -> Path:
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


def _rows(table: pa.Table) -> list[dict]:
    return sorted(table.to_pylist(), key=lambda row: row["run"])


def test_every_reader_opens_ok_lost_and_failed_rows_whole(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["campaign", str(_write_spec(tmp_path, MIXED)), "--workers", "1", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines() + captured.err.splitlines()
    assert "on 1 worker," in captured.out and "its 4 runs" in captured.err and "1 run of 4 done" in captured.err
    assert not [line for line in lines if re.search(r"\b1 (runs|workers)\b", line)]
    expected = read_results(out)
    assert sorted(expected.column("status").to_pylist()) == ["failed", "failed", "lost", "ok"]

    folder = out / RESULTS
    parts = sorted(folder.glob("part-*.parquet"))
    # The first row (a failed run: no metrics) is written at once, the others after it: parts of different rows
    # (before, readers took the first part's columns, or refused the integer and real values of one column).
    assert len(parts) >= 2 and pq.read_metadata(parts[0]).num_rows == 1
    schemas = [pq.read_schema(part) for part in parts]
    assert all(schema.equals(schemas[0]) for schema in schemas)
    types = dict(zip(schemas[0].names, schemas[0].types))
    assert (types["run"], types["seed"], types["status"], types["cause"], types["error"], types["warnings"],
            types["wall_time_s"]) == (pa.int64(), pa.int64(), pa.string(), pa.string(), pa.string(), pa.int64(),
                                      pa.float64())
    metrics = [name for name in types if name.startswith("metric.")]
    assert "metric.peak_base_error_m" in metrics and {types[name] for name in metrics} == {pa.float64()}
    assert types["param.health.lost_base_error_m"] == pa.float64() and types["param.disturbances.0"] == pa.string()

    readers = {
        "pyarrow": pq.read_table(folder),
        "pandas": pa.Table.from_pandas(pandas.read_parquet(folder), preserve_index=False),
        "polars": polars.read_parquet(folder).to_arrow(),
        "duckdb": duckdb.sql(f"select * from read_parquet('{folder}/*.parquet')").to_arrow_table(),
    }
    for name, table in readers.items():
        assert table.column_names == expected.column_names, name
        assert _rows(table) == _rows(expected), name


def _run(index: int, **columns: object) -> CampaignRun:
    return CampaignRun(index, {}, {}, index, [], columns)


def test_parts_agree_when_a_row_brings_a_column_and_when_an_old_version_wrote_them(tmp_path: Path) -> None:
    runs = [_run(0, mass=1.0, integral=True, label="a", count=1, unset=None),
            _run(1, mass=2, integral=False, label=3, count=2, unset=None)]
    schema = results_schema(runs, ["metric.a"])
    assert [schema.field(f"param.{name}").type for name in ("mass", "integral", "label", "count", "unset")] == \
        [pa.float64(), pa.bool_(), pa.string(), pa.int64(), pa.float64()]
    row = {"seed": 0, "status": "ok", "cause": "", "error": "", "warnings": 0, "wall_time_s": 0.1}
    writer = ResultWriter(tmp_path, schema)
    writer.add({"run": 0, "param.mass": 1.0, "param.integral": True, "param.label": "a", **row})  # no metrics
    writer.flush()
    writer.add({"run": 1, "param.mass": 2, "param.integral": False, "param.label": 3, **row, "metric.a": 0.5,
                "metric.b": 1.5})  # a column the probes did not see: the first part is rewritten with it
    writer.flush()
    parts = sorted((tmp_path / RESULTS).glob("part-*.parquet"))
    assert len(parts) == 2 and all(pq.read_schema(part).equals(writer.schema) for part in parts)
    assert not list(tmp_path.glob(".part-*"))  # nothing left beside the folder
    rows = _rows(pq.read_table(tmp_path / RESULTS))
    assert [(r["param.mass"], r["param.label"], r["metric.a"], r["metric.b"]) for r in rows] == \
        [(1.0, "a", None, None), (2.0, "3", 0.5, 1.5)]

    # Parts as the version before wrote them (each its rows' own columns and types), and a half-written one.
    old = tmp_path / "old"
    (old / RESULTS).mkdir(parents=True)
    pq.write_table(pa.Table.from_pylist([{"run": 0, "param.shape": {"a": 1}, "status": "failed", "metric.a": None}]),
                   old / RESULTS / "part-00000-aaaaaaaa.parquet")
    pq.write_table(pa.Table.from_pylist([{"run": 1, "param.shape": "box", "status": "ok", "metric.a": 0.5,
                                          "metric.c": 2.0}]), old / RESULTS / "part-00001-bbbbbbbb.parquet")
    (old / RESULTS / "part-00002-cccccccc.tmp").write_bytes(b"half")  # where that version staged its parts
    with pytest.raises(pa.ArrowInvalid):  # what made the issue: the first part's schema for all
        pq.read_table(old / RESULTS)
    ResultWriter(old, results_schema([_run(0, shape={"a": 1}), _run(1, shape="box")], ["metric.a"]))
    assert not (old / RESULTS / "part-00002-cccccccc.tmp").exists()
    table = pq.read_table(old / RESULTS)
    assert table.schema.field("metric.c").type == pa.float64() and table.schema.field("seed").type == pa.int64()
    assert [(r["run"], r["param.shape"], r["metric.a"], r["metric.c"]) for r in _rows(table)] == \
        [(0, '{"a": 1}', None, None), (1, "box", 0.5, 2.0)]


def _group_alive(group: int) -> list[str]:
    """The processes of process group ``group`` that have not exited (zombies aside)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:  # exited meanwhile
                continue
            if int(fields[2]) == group and fields[0] != "Z":
                alive.append(entry.name)
    return alive


def _signalled(spec: Path, out: Path, signum: int) -> tuple[int, str]:
    """Run the campaign command in a process group of its own, send ``signum`` to the group once a new part
    file exists, and return its exit code and stderr, after every process of the group is gone."""
    folder = out / RESULTS
    before = len(list(folder.glob("part-*.parquet")))
    process = subprocess.Popen([sys.executable, "-m", "aeroarm", "campaign", str(spec), "--workers", "2", "--out",
                                str(out), "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               start_new_session=True)
    deadline = time.monotonic() + 60
    while len(list(folder.glob("part-*.parquet"))) == before and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert process.poll() is None, process.communicate()[1].decode()  # a new row, and the campaign still runs
    os.killpg(process.pid, signum)
    _, err = process.communicate(timeout=60)
    deadline = time.monotonic() + 10
    while _group_alive(process.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _group_alive(process.pid)  # the workers, the fork server: all gone
    return process.returncode, err.decode()


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process groups from /proc")
def test_a_signal_to_the_process_group_gives_one_line_and_a_folder_that_resumes(tmp_path: Path) -> None:
    total = 40
    # Runs enough for the campaign to go on for seconds after its first row, even on an idle machine.
    spec = _write_spec(tmp_path, {"name": "signals", "base": "s1-setpoint", "overrides": ["duration_s=1.0"],
                                  "runs": total, "seed": 2})
    out = tmp_path / "out"
    results = out / RESULTS

    def line(what: str, rows: int) -> str:
        left = total - rows
        return (f"aeroarm: {what}; {results} has the rows of {rows} of the {total} runs: the same command runs the "
                f"{left} other run{'' if left == 1 else 's'}\n")

    code, err = _signalled(spec, out, signal.SIGINT)
    first = read_results(out).num_rows
    assert code == 130 and err == line("interrupted", first) and 1 <= first < total

    code, err = _signalled(spec, out, signal.SIGTERM)  # the same command: it resumes
    second = read_results(out)
    assert code == 143 and err == line("terminated", second.num_rows) and second.num_rows > first
    indices = second.column("run").to_pylist()
    assert len(set(indices)) == len(indices)  # no run twice
    timings = [json.loads(text) for text in (out / "timings.jsonl").read_text().splitlines()]
    assert [(t["before"], t["ran"]) for t in timings] == [(0, first), (first, second.num_rows - first)]
    assert pq.read_table(results).num_rows == second.num_rows and not list(out.glob(".part-*"))


def test_an_interrupt_before_any_row_names_no_folder(tmp_path: Path, capsys) -> None:
    # Seconds of checking scenarios (short runs: should the signal be lost, the test still ends soon).
    spec = _write_spec(tmp_path, {"name": "early", "base": "s1-setpoint", "overrides": ["duration_s=0.3"],
                                  "runs": 300})
    out = tmp_path / "out"
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        code = main(["campaign", str(spec), "--workers", "1", "--out", str(out), "--quiet"])
    finally:
        timer.cancel()
    assert code == 130 and not (out / RESULTS).exists()
    assert capsys.readouterr().err == \
        "aeroarm: interrupted before any run had finished: the same command starts the campaign\n"


def test_a_scheduler_that_does_not_answer_is_bad_input(tmp_path: Path, capsys) -> None:
    spec = str(_write_spec(tmp_path, {**MIXED, "grid": {}}))
    out = tmp_path / "out"
    for address in ("tcp://127.0.0.1:1", "no-port"):  # nothing listening; not an address
        assert main(["campaign", spec, "--scheduler", address, "--out", str(out), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"aeroarm: error: --scheduler {address}: ")
        assert not out.exists()
