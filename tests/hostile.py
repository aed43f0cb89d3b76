"""Hostile input for every command: a case is the command line, the exit code it must give and the first words of
its one-line error; :func:`check_case` runs it through the real CLI in this process and checks that nothing was
written or changed. Each command has its own ``test_hostile_<command>.py`` with a ``CASES`` list
(``test_hostile_coverage.py`` fails for a command without one)."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import pytest

from aeroarm.cli import main

ERROR = "aeroarm: error: "


class Case(NamedTuple):
    """``argv`` (and ``words``) with ``{tmp}`` (the case's own empty folder, also the current directory) and
    ``{run}`` (a finished run's folder) filled in; ``setup(tmp)`` prepares the folder first. The command must exit with ``code`` and,
    for exit 2, print one line that starts with ``aeroarm: error: `` and then ``words``."""

    id: str
    argv: tuple[str, ...]
    words: str
    code: int = 2
    setup: Callable[[Path], None] | None = None


def folder_with(name: str, text: str = "mine") -> Callable[[Path], None]:
    """A setup: ``tmp/NAME`` a folder holding a user's file."""

    def setup(tmp: Path) -> None:
        (tmp / name).mkdir()
        (tmp / name / "thesis.tex").write_text(text)

    return setup


def bad_runs(*command: str) -> list[Case]:
    """The cases of a command that reads a run (``command`` with RUN where the run goes): no such folder, a file
    that is not HDF5, a folder without a log."""
    def at(run: str) -> tuple[str, ...]:
        return tuple(run if word == "RUN" else word for word in command)

    return [
        Case("no such run", at("nope"), "nope: no such run folder"),
        Case("not HDF5", at("fake.h5"), "fake.h5: not a readable aeroarm log",
             setup=lambda tmp: (tmp / "fake.h5").write_text("not HDF5 at all")),
        Case("a folder without a log", at("mine"), "mine: not an aeroarm run folder (no log.h5)",
             setup=folder_with("mine")),
    ]


def tree(*folders: Path) -> dict[str, tuple[int, int]]:
    """Every entry below ``folders`` with its size and modification time: what must not change."""
    entries = {}
    for folder in folders:
        for root, dirs, files in os.walk(folder):
            for name in dirs + files:
                path = Path(root, name)
                stat = path.lstat()
                entries[str(path)] = (stat.st_size if name in files else 0, stat.st_mtime_ns)
    return entries


def check_case(case: Case, tmp: Path, run: Path | None, capsys: pytest.CaptureFixture[str],
               monkeypatch: pytest.MonkeyPatch) -> str:
    """Run ``case`` in ``tmp`` and check its exit code, its one line and that nothing was written; returns the
    line."""
    if case.setup is not None:
        case.setup(tmp)
    def fill(text: str) -> str:
        return text.replace("{tmp}", str(tmp)).replace("{run}", str(run))

    argv = [fill(arg) for arg in case.argv]
    monkeypatch.chdir(tmp)
    watched = [tmp] + ([run] if run is not None else [])
    before = tree(*watched)
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own exits (usage errors, --version)
        code = exc.code
    out, err = capsys.readouterr()
    assert code == case.code, (code, err)
    assert tree(*watched) == before, "the command wrote or changed something"
    lines = err.strip().splitlines()
    if case.code != 2:
        return err
    assert len(lines) == 1, err
    assert lines[0].startswith(ERROR + fill(case.words)), lines[0]
    return lines[0]


def cases(listed: list[Case]) -> pytest.MarkDecorator:
    """``@cases(CASES)``: one test per case, named by its id."""
    return pytest.mark.parametrize("case", listed, ids=[case.id for case in listed])
