"""The streamed log (same content as in memory, bounded memory while it grows) and atomic output directories."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from aeroarm.errors import InputError
from aeroarm.io.log import CHUNK_STEPS, Columns, StepLog, read_log
from aeroarm.io.run_dir import staged_directory
from aeroarm.sim.runner import run
from aeroarm.sim.scenario import load_scenario


@pytest.mark.slow
def test_streamed_log_equals_the_in_memory_log(tmp_path: Path) -> None:
    """A run long enough for several chunks, logged to a file and kept in memory: the same columns, bit for bit."""
    scenario = load_scenario("s3-sensing", ["duration_s=12"])  # 2401 control steps: 2 full chunks and a part
    path = tmp_path / "log.h5"
    streamed, kept = run(scenario, path), run(scenario)
    on_file, in_memory = read_log(path, attrs=True), kept.arrays
    attrs = on_file.pop("attrs")
    assert set(on_file) == set(in_memory) and len(on_file["time"]) == 2401 > 2 * CHUNK_STEPS
    for name, values in in_memory.items():
        if not name.endswith("_us"):  # wall-clock timings are measurements
            np.testing.assert_array_equal(on_file[name], values, err_msg=name)
    assert attrs["status"] == streamed.status == "ok" and attrs["seed"] == scenario.seed
    assert attrs["qp_active_rows"].split(",").count("thrust") == 8
    assert set(Columns(path)) == set(in_memory)


@pytest.mark.slow
def test_log_memory_stays_bounded_while_it_grows(tmp_path: Path) -> None:
    """30 000 steps of ~1 kB rows (30 MB) appended to a file log: Python-side memory never exceeds a few chunks."""
    rng = np.random.default_rng(0)
    row = {"time": 0.0, "rotation": rng.normal(size=(3, 3)), "nu": rng.normal(size=11), "q": rng.normal(size=5),
           "thrusts": rng.normal(size=4), "qp_active": rng.normal(size=22) > 0, "qp_status": "solved",
           "qp_iterations": 1, **{f"extra_{i}": rng.normal(size=11) for i in range(8)}}
    log = StepLog(tmp_path / "log.h5")
    log.attrs["config_yaml"] = ""
    tracemalloc.start()
    for k in range(30_000):
        log.add(**(row | {"time": 0.005 * k}))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    log.close()
    row_bytes = sum(np.asarray(v).nbytes for k, v in row.items() if k != "qp_status") + 8
    assert 30_000 * row_bytes > 25e6
    assert peak < 4 * CHUNK_STEPS * row_bytes
    data = read_log(tmp_path / "log.h5", ["time", "qp_status", "rotation"])
    assert data["time"][-1] == pytest.approx(0.005 * 29_999) and data["qp_status"][-1] == "solved"
    np.testing.assert_array_equal(data["rotation"][12_345], row["rotation"])


def test_staged_directory_keeps_the_old_output_until_the_new_one_is_complete(tmp_path: Path) -> None:
    out = tmp_path / "run"
    with staged_directory(out, "run") as staging:
        (staging / "metrics.json").write_text("old")
        (staging / "log.h5").write_text("old log")
    with pytest.raises(RuntimeError), staged_directory(out, "run") as staging:
        (staging / "metrics.json").write_text("new, half written")
        raise RuntimeError("the simulation failed")
    assert (out / "metrics.json").read_text() == "old" and (out / "log.h5").read_text() == "old log"
    assert [p.name for p in tmp_path.iterdir()] == ["run"]
    with staged_directory(out, "run") as staging:
        (staging / "metrics.json").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == [".aeroarm.json", "metrics.json"]
    assert (out / "metrics.json").read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["run"]
    with pytest.raises(InputError, match="is an aeroarm run output, which an export does not replace"):
        staged_directory(out, "export").__enter__()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(InputError, match=r"holds entries aeroarm did not write \(thesis.tex\)"):
        staged_directory(out, "run").__enter__()


def test_a_file_of_ones_own_at_any_depth_keeps_an_output_from_being_replaced(tmp_path: Path) -> None:
    out = tmp_path / "compare"
    with staged_directory(out, "compare") as staging:
        (staging / "runs" / "wbc-qp").mkdir(parents=True)
        (staging / "runs" / "wbc-qp" / "metrics.json").write_text("{}")
    (out / "runs" / "wbc-qp" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match=r"did not write \(runs/wbc-qp/notes.txt\)"):
        staged_directory(out, "compare").__enter__()
    (out / "runs" / "wbc-qp" / "notes.txt").unlink()
    (out / "runs" / "mine").mkdir()
    with pytest.raises(InputError, match=r"did not write \(runs/mine/\)"):
        staged_directory(out, "compare").__enter__()
    (out / "runs" / "mine").rmdir()
    with staged_directory(out / "runs" / "wbc-qp" / "csv", "export") as staging:  # a nested aeroarm output
        (staging / "time.csv").write_text("t")
    with staged_directory(out, "compare") as staging:  # replaces the output with what is nested in it
        (staging / "table.md").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == [".aeroarm.json", "table.md"]


def test_staged_directory_refuses_an_unwritable_place_before_any_work(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("a file, not a folder")
    with pytest.raises(InputError, match="is a file, not a folder"), staged_directory(blocker / "run", "run"):
        raise AssertionError("the body must not run")


@pytest.mark.parametrize(("scenario", "overrides"), [
    ("s1-setpoint", []), ("s1-setpoint", ["controller.type=geometric"]),
    ("s1-setpoint", ["controller.type=wbc-unconstrained"]), ("s3-sensing", []), ("s9-hex-rotor-loss", ["disturbances=[]"]),
    ("s1-setpoint", ["disturbances=[{type: wind, mean: [2, 0, 0]}, {type: payload, mass: 0.05, t_start: 0.1}]"]),
])
def test_every_logged_column_says_what_it_holds(tmp_path: Path, scenario: str, overrides: list[str]) -> None:
    """Each producer of log columns (the step's state and command, each controller's diagnostics, the
    estimators, the world) declares its columns in one place: every column of the file has its description."""
    import h5py

    import aeroarm

    aeroarm.simulate(scenario, ["duration_s=0.2", *overrides], out=tmp_path / "run")
    with h5py.File(tmp_path / "run" / "log.h5") as log:
        undescribed = [name for name, dataset in log.items() if not dataset.attrs.get("description")]
    assert not undescribed
