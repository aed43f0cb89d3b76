"""`aeroarm view` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, cases, check_case
from test_hostile_reproduce import folder_with

CASES = [
    Case("no such run", ("view", "nope"), "nope: no such run folder"),
    Case("not HDF5", ("view", "fake.h5"), "fake.h5: not a readable aeroarm log",
         setup=lambda tmp: (tmp / "fake.h5").write_text("not HDF5 at all")),
    Case("a folder without a log", ("view", "mine"), "mine: not an aeroarm run folder (no log.h5)",
         setup=folder_with("mine")),
    Case("no run", ("view",), "aeroarm view: the following arguments are required: run"),
]


@cases(CASES)
def test_view_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                      monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)


def test_view_without_a_display_says_how_to_see_the_run(tmp_path: Path, short_run: Path,
                                                        capsys: pytest.CaptureFixture[str],
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    line = check_case(Case("no display", ("view", "{run}"), "view needs a display"), tmp_path, short_run, capsys,
                      monkeypatch)
    assert f"aeroarm render {short_run}" in line
