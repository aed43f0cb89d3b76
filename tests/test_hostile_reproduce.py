"""`aeroarm reproduce` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, cases, check_case, folder_with


CASES = [
    Case("sets the profile it compares", ("reproduce", "--set", "controller.profile=tuned"),
         "--set controller.profile=tuned: reproduce runs the paper's controller"),
    Case("sets the integral it compares", ("reproduce", "--set", "controller.integral=false"),
         "--set controller.integral=false: reproduce runs the paper's controller"),
    Case("unknown field", ("reproduce", "--set", "foo=1"), "--set foo=1: foo: unknown key"),
    Case("set without =", ("reproduce", "--set", "duration_s"), "--set duration_s: expected key=value"),
    Case("bad value", ("reproduce", "--set", "uncertainty.mass_scale=-1"),
         "--set uncertainty.mass_scale=-1: uncertainty.mass_scale: Input should be greater than 0"),
    Case("unflyable everywhere", ("reproduce", "--set", "actuators.thrust_range=[0, 5]"),
         "actuators.thrust_range = [0, 5] N cannot hover"),
    Case("zero workers", ("reproduce", "--workers", "0"), "aeroarm reproduce: argument --workers"),
    Case("empty out", ("reproduce", "--out", ""), "--out: expected a folder path"),
    Case("out is a file", ("reproduce", "--out", "notes.txt"), "--out notes.txt: exists and is not a directory",
         setup=lambda tmp: (tmp / "notes.txt").write_text("mine")),
    Case("out is a user's folder", ("reproduce", "--out", "mine"), "--out mine: exists and is not an aeroarm output",
         setup=folder_with("mine")),
    Case("out is a run", ("reproduce", "--out", "{run}"),
         "--out {run}: is an aeroarm run output, which a reproduce does not replace"),
]


@cases(CASES)
def test_reproduce_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                           monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
