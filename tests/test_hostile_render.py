"""`aeroarm render` against hostile input: each case one line, exit 2, nothing written (:mod:`hostile`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hostile import Case, bad_runs, cases, check_case, folder_with

CASES = [
    *bad_runs("render", "RUN"),
    Case("zero frame rate", ("render", "{run}", "--fps", "0"), "aeroarm render: argument --fps"),
    Case("unbounded frame rate", ("render", "{run}", "--fps", "1e9"), "aeroarm render: argument --fps"),
    Case("negative speed", ("render", "{run}", "--speed", "-1"), "aeroarm render: argument --speed"),
    Case("unbounded speed", ("render", "{run}", "--speed", "1e12"), "aeroarm render: argument --speed"),
    Case("tiny picture", ("render", "{run}", "--size", "1x1"), "aeroarm render: argument --size"),
    Case("unknown camera", ("render", "{run}", "--camera", "top"), "aeroarm render: argument --camera"),
    Case("out not an MP4", ("render", "{run}", "--out", "x.txt"), "--out x.txt: expected a .mp4 file"),
    Case("out is a folder", ("render", "{run}", "--out", "mine.mp4"), "--out mine.mp4: ",
         setup=folder_with("mine.mp4")),
    Case("out is a user's video", ("render", "{run}", "--out", "keep.mp4"), "--out keep.mp4: ",
         setup=lambda tmp: (tmp / "keep.mp4").write_bytes(b"\x00\x00\x00\x18ftypisom" + bytes(100))),
    Case("out in a file", ("render", "{run}", "--out", "notes.txt/video.mp4"), "--out notes.txt/video.mp4: ",
         setup=lambda tmp: (tmp / "notes.txt").write_text("mine")),
]


@cases(CASES)
def test_render_refuses(case: Case, tmp_path: Path, short_run: Path, capsys: pytest.CaptureFixture[str],
                        monkeypatch: pytest.MonkeyPatch) -> None:
    check_case(case, tmp_path, short_run, capsys, monkeypatch)
