"""`aeroarm bench` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hostile import Case, cases, check_case, folder_with

CASES = [
    Case("zero repeats", ("bench", "--repeat", "0"), "aeroarm bench: argument --repeat"),
    Case("repeats not a number", ("bench", "--repeat", "many"), "aeroarm bench: argument --repeat"),
    Case("out in a missing folder", ("bench", "--out", "nowhere/bench.json"), "--out nowhere/bench.json: "),
    Case("out is a user's file", ("bench", "--out", "notes.txt"), "--out notes.txt: ",
         setup=lambda tmp: (tmp / "notes.txt").write_text("mine")),
    Case("out is a user's JSON", ("bench", "--out", "results.json"), "--out results.json: ",
         setup=lambda tmp: (tmp / "results.json").write_text(json.dumps({"step_us": 1}))),
    Case("out is a folder", ("bench", "--out", "mine"), "--out mine: ", setup=folder_with("mine")),
    Case("empty out", ("bench", "--out", ""), "--out: "),
]


@cases(CASES)
def test_bench_refuses(case: Case, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                       monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, None, capsys, monkeypatch)
