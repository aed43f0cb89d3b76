"""`aeroarm view` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, bad_runs, cases, check_case

CASES = [
    *bad_runs("view", "RUN"),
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
