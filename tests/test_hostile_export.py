"""`aeroarm export` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, bad_runs, cases, check_case, folder_with

CASES = [
    *bad_runs("export", "RUN", "--csv"),
    Case("no format", ("export", "{run}"), "aeroarm export: the following arguments are required: --csv"),
    Case("out is a file", ("export", "{run}", "--csv", "--out", "notes.txt"),
         "--out notes.txt: exists and is not a directory", setup=lambda tmp: (tmp / "notes.txt").write_text("mine")),
    Case("out is the run", ("export", "{run}", "--csv", "--out", "{run}"),
         "--out {run}: is an aeroarm run output, which an export does not replace"),
    Case("out is a user's folder", ("export", "{run}", "--csv", "--out", "mine"),
         "--out mine: exists and is not an aeroarm output", setup=folder_with("mine")),
    Case("empty out", ("export", "{run}", "--csv", "--out", ""), "--out: expected a folder path"),
]


@cases(CASES)
def test_export_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                        monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
