"""`aeroarm compare` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, cases, check_case, folder_with

CASES = [
    Case("unknown scenario", ("compare", "s99-nothing"), "s99-nothing: no such scenario file"),
    Case("unknown controller", ("compare", "s1-setpoint", "--controllers", "nope"),
         "--controllers nope: expected distinct names from wbc-qp"),
    Case("no controller", ("compare", "s1-setpoint", "--controllers", ""), "--controllers : expected distinct names"),
    Case("a controller twice", ("compare", "s1-setpoint", "--controllers", "wbc-qp,wbc-qp"),
         "--controllers wbc-qp,wbc-qp: expected distinct names"),
    Case("sets the type it compares", ("compare", "s1-setpoint", "--set", "controller.type=geometric"),
         "--set controller.type=geometric: compare sets the controller type itself"),
    Case("a field no compared type takes", ("compare", "s1-setpoint", "--controllers", "geometric",
                                            "--set", "controller.weights.ee=[1, 1, 1]"), "--set controller.weights.ee"),
    Case("bad value", ("compare", "s1-setpoint", "--set", "controller.gains.kp_base=[1, 2]"),
         "--set controller.gains.kp_base=[1, 2]: controller.gains.kp_base.2: Field required"),
    Case("zero workers", ("compare", "s1-setpoint", "--workers", "0"), "aeroarm compare: argument --workers"),
    Case("seed not a number", ("compare", "s1-setpoint", "--seed", "x"), "aeroarm compare: argument --seed"),
    Case("out is a user's folder", ("compare", "s1-setpoint", "--out", "mine"),
         "--out mine: exists and is not an aeroarm output", setup=folder_with("mine")),
    Case("out is a run", ("compare", "s1-setpoint", "--out", "{run}"),
         "--out {run}: is an aeroarm run output, which a compare does not replace"),
    Case("video size not even", ("compare", "s1-setpoint", "--video", "--size", "641x480"),
         "aeroarm compare: argument --size"),
]


@cases(CASES)
def test_compare_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                         monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
