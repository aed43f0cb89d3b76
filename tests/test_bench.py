"""`aeroarm bench` reports every number it promises (their values are machine-dependent: never asserted), and
refuses, before benchmarking, a `--out` it may not write (the rule of every single-file output)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from aeroarm.experiments.bench import bench, table
from test_inputs import _without_root_override, assert_one_line_error, run_cli


def test_bench_reports_every_key_as_a_finite_positive_number() -> None:
    result = bench(repeat=1, duration_s=1.0)
    numbers = [result["floor_us"], result["step_us"]["median"], result["step_us"]["p99"], result["step_over_floor"],
               result["hqp_step_us"]["median"], result["hqp_step_us"]["p99"], result["hqp_over_step"],
               *result["rtf"].values(), result["loop_over_plant"], result["sensing_us"], result["qp_iterations_mean"]]
    assert sorted(result["rtf"]) == ["plant_only", "s2_truth", "s3_sensing"]
    assert all(math.isfinite(x) and x > 0 for x in numbers)
    assert result["states"] == 201 and result["machine"]["packages"]["mujoco"]
    assert "floor" in table(result) and "wbc-hqp" in table(result)


@pytest.fixture()
def outputs(tmp_path: Path) -> Path:
    """A user's JSON, a folder, a symlink, an earlier bench result in a read-only folder."""
    (tmp_path / "user.json").write_text('{"mine": 1}')
    (tmp_path / "deep.json").write_text("[" * 100_000)
    (tmp_path / "folder.json").mkdir()
    (tmp_path / "link.json").symlink_to("user.json")
    (tmp_path / "locked").mkdir()
    (tmp_path / "locked" / "bench.json").write_text(json.dumps({"kind": "aeroarm bench", "floor_us": 18.0}))
    return tmp_path


@pytest.mark.parametrize(("out", "expected"), [
    ("missing/bench.json", "the folder missing does not exist"),
    ("", "expected a file path"),
    ("user.json", "not an aeroarm output of this kind"),
    ("deep.json", "not an aeroarm output of this kind"),
    ("folder.json", "not a file"),
    ("link.json", "symbolic link"),
    ("locked/new.json", "cannot write in"),
    ("locked/bench.json", "cannot write in"),  # an earlier result, which it may replace, but not there
])
def test_bench_refuses_an_output_it_may_not_write_before_benchmarking(outputs: Path, out: str,
                                                                      expected: str) -> None:
    before = {p: p.read_bytes() if p.is_file() else None for p in outputs.rglob("*")}
    (outputs / "locked").chmod(0o555)
    try:
        result = run_cli("bench", "--out", out, cwd=outputs, prefix=_without_root_override())
    finally:
        (outputs / "locked").chmod(0o755)
    assert_one_line_error(result, "--out", expected)
    assert {p: p.read_bytes() if p.is_file() else None for p in outputs.rglob("*")} == before
