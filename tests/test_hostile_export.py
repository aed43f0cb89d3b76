"""`aeroarm export` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, cases, check_case
from test_hostile_reproduce import folder_with

CASES = [
    Case("no such run", ("export", "nope", "--csv"), "nope: no such run folder"),
    Case("no format", ("export", "{run}"), "aeroarm export: the following arguments are required: --csv"),
    Case("not HDF5", ("export", "fake.h5", "--csv"), "fake.h5: not a readable aeroarm log",
         setup=lambda tmp: (tmp / "fake.h5").write_text("not HDF5 at all")),
    Case("a folder without a log", ("export", "mine", "--csv"), "mine: not an aeroarm run folder (no log.h5)",
         setup=folder_with("mine")),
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
