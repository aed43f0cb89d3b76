"""`aeroarm render` against bad options, outputs it may not replace and machines short of disk or memory, through
the real command: each is exit 2 with one line naming the option, before anything is rendered, and leaves the
folder as it was (no file, no staging file, no folder made). A full disk is a 1 MB tmpfs and a machine short of
memory a /proc/meminfo bind-mounted over, both in a mount namespace of the command's own (`unshare`)."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
from pathlib import Path

import pytest

from test_inputs import _without_root_override, assert_one_line_error, run_cli

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

RENDER = ("--size", "64x64", "--fps", "2", "--quiet")


def _snapshot(folder: Path) -> dict[str, str]:
    """Every entry below ``folder``: a file's digest, a folder, a symlink's target."""
    entries = {}
    for path in sorted(folder.rglob("*")):
        key = path.relative_to(folder).as_posix()
        entries[key] = (f"-> {path.readlink()}" if path.is_symlink() else "folder" if path.is_dir()
                        else hashlib.sha256(path.read_bytes()).hexdigest())
    return entries


def _skip_without_rendering(result: subprocess.CompletedProcess) -> None:
    if "no offscreen OpenGL backend" in result.stderr:
        pytest.skip(result.stderr.strip())


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with a 5 s run (the longest a frame bound needs), a user's files and a read-only folder."""
    folder = tmp_path_factory.mktemp("render")
    result = run_cli("run", "s1-setpoint", "--set", "duration_s=5", "--out", str(folder / "run"), "--quiet")
    assert result.returncode == 0, result.stderr
    (folder / "keep.mp4").write_text("precious")
    (folder / "folder.mp4").mkdir()
    (folder / "link.mp4").symlink_to("keep.mp4")
    (folder / "notes.txt").write_text("notes")
    import imageio_ffmpeg

    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-loglevel", "error", "-f", "lavfi", "-i",
                    "testsrc=size=64x64:rate=2", "-t", "1", "-pix_fmt", "yuv420p", str(folder / "theirs.mp4")],
                   check=True)  # a real MP4, without aeroarm's mark
    (folder / "locked").mkdir()
    return folder


@pytest.mark.parametrize(("options", "expected"), [
    (["--fps", "1e9"], ["argument --fps", "from 1 to 240", "'1e9'"]),
    (["--fps", "0"], ["argument --fps", "from 1 to 240"]),
    (["--fps", "nan"], ["argument --fps", "from 1 to 240"]),
    (["--speed", "1e-9"], ["argument --speed", "from 0.01 to 100"]),
    (["--speed", "inf"], ["argument --speed", "from 0.01 to 100"]),
    (["--fps", "240", "--speed", "0.01"], ["--fps 240 --speed 0.01", "120,001 frames", "at most 108,001"]),
    (["--out", "keep.mp4"], ["--out keep.mp4", "not an aeroarm output of this kind"]),
    (["--out", "theirs.mp4"], ["--out theirs.mp4", "not an aeroarm output of this kind"]),
    (["--out", "folder.mp4"], ["--out folder.mp4", "not a file"]),
    (["--out", "link.mp4"], ["--out link.mp4", "symbolic link"]),
    (["--out", "notes.txt/clip.mp4"], ["--out", "notes.txt is a file, not a folder"]),
    (["--out", "clip.avi"], ["--out clip.avi", "expected a .mp4 file"]),
    (["--out", ""], ["--out", "empty string"]),
])
def test_bad_option_or_output_is_one_line_and_leaves_everything_as_it_was(work: Path, options: list[str],
                                                                         expected: list[str]) -> None:
    before = _snapshot(work)
    result = run_cli("render", "run", *RENDER, *options, cwd=work)
    _skip_without_rendering(result)
    assert_one_line_error(result, *expected)
    assert _snapshot(work) == before


@pytest.mark.parametrize("command", [("run", "s1-setpoint"), ("compare", "s1-setpoint"), ("reproduce",)])
def test_every_video_command_bounds_the_frame_rate(command: tuple[str, ...], tmp_path: Path) -> None:
    assert_one_line_error(run_cli(*command, "--video", "--fps", "1000", cwd=tmp_path), "--fps", "from 1 to 240")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("out", ["locked/clip.mp4", "locked/made/for/it/clip.mp4"])
def test_an_output_in_a_read_only_folder_fails_before_rendering(work: Path, out: str) -> None:
    prefix = _without_root_override()
    before = _snapshot(work)
    (work / "locked").chmod(0o555)
    try:
        result = run_cli("render", "run", *RENDER, "--out", out, cwd=work, prefix=prefix)
    finally:
        (work / "locked").chmod(0o755)
    _skip_without_rendering(result)
    assert_one_line_error(result, "--out", "cannot write in", "Permission denied")
    assert _snapshot(work) == before


def _in_own_mount_namespace(script: str, argument: Path) -> tuple[str, ...]:
    """A command prefix running ``script`` (``$0`` = ``argument``) as root of a user and mount namespace of its
    own, then the command."""
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-rm", "true"], capture_output=True).returncode != 0:
        pytest.skip("no unshare here, or user namespaces are not allowed")
    return ("unshare", "-rm", "sh", "-c", f'{script} && exec "$@"', str(argument))


def test_a_video_that_may_not_fit_on_the_disk_is_refused_before_rendering(work: Path) -> None:
    before = _snapshot(work)
    disk = work / "disk"
    disk.mkdir()
    try:
        prefix = _in_own_mount_namespace('mount -t tmpfs -o size=1m none "$0"', disk)
        result = run_cli("render", "run", "--quiet", "--out", str(disk / "clip.mp4"), cwd=work, prefix=prefix)
    finally:
        disk.rmdir()  # empty: the tmpfs went with the command's namespace
    _skip_without_rendering(result)
    line = assert_one_line_error(result, "--size 640x480 --fps 30 --speed 1", "151 frames", "on disk", "MB free")
    assert str(disk) in line
    assert _snapshot(work) == before


def test_a_video_that_needs_more_memory_than_available_is_refused_before_rendering(work: Path,
                                                                                   tmp_path: Path) -> None:
    meminfo = tmp_path / "meminfo"
    meminfo.write_text("MemTotal:         200000 kB\nMemFree:          100000 kB\nMemAvailable:     100000 kB\n")
    before = _snapshot(work)
    prefix = _in_own_mount_namespace('mount --bind "$0" /proc/meminfo', meminfo)
    result = run_cli("render", "run", *RENDER, "--out", "clip.mp4", cwd=work, prefix=prefix)
    _skip_without_rendering(result)
    assert_one_line_error(result, "--size 64x64", "memory", "102 MB available")
    assert _snapshot(work) == before


def test_an_ffmpeg_failure_is_one_line_exit_1_and_leaves_the_earlier_video(work: Path) -> None:
    result = run_cli("render", "run", *RENDER, cwd=work)
    _skip_without_rendering(result)
    assert result.returncode == 0, result.stderr
    before = _snapshot(work)
    for out in ("run/video.mp4", "made/clip.mp4"):  # a file limit of 2 kB stops ffmpeg (SIGXFSZ) mid-video
        result = run_cli("render", "run", "--size", "320x240", "--fps", "2", "--quiet", "--out", out, cwd=work,
                         prefix=("sh", "-c", 'ulimit -f 2 && exec "$@"', "sh"))
        assert result.returncode == 1, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "ffmpeg failed" in lines[0] and out in lines[0], result.stderr
        assert _snapshot(work) == before


def test_a_render_replaces_its_own_video_but_not_a_users(work: Path, tmp_path: Path) -> None:
    from aeroarm.viz.video import has_mark

    clip = tmp_path / "clip.mp4"
    for fps in ("2", "4"):  # a marked video outside any aeroarm output: replaced
        result = run_cli("render", str(work / "run"), "--size", "64x64", "--fps", fps, "--quiet", "--out", str(clip))
        _skip_without_rendering(result)
        assert result.returncode == 0, result.stderr
        assert has_mark(clip) and f"{5 * int(fps) + 1} frames" in result.stdout
    assert [p.name for p in tmp_path.iterdir()] == ["clip.mp4"]

    run = tmp_path / "run"  # an earlier aeroarm's video (no mark), listed in its run's manifest: replaced
    shutil.copytree(work / "run", run)
    shutil.copy(work / "theirs.mp4", run / "video.mp4")
    manifest = json.loads((run / ".aeroarm.json").read_text())
    manifest["files"] = sorted({*manifest["files"], "video.mp4"})
    (run / ".aeroarm.json").write_text(json.dumps(manifest))
    assert not has_mark(run / "video.mp4")
    result = run_cli("render", str(run), *RENDER)
    assert result.returncode == 0, result.stderr
    assert has_mark(run / "video.mp4")

    shutil.copy(work / "theirs.mp4", run / "theirs.mp4")  # a user's MP4 in the same run folder: kept
    result = run_cli("render", str(run), *RENDER, "--out", str(run / "theirs.mp4"))
    assert_one_line_error(result, "not an aeroarm output of this kind")
    assert (run / "theirs.mp4").read_bytes() == (work / "theirs.mp4").read_bytes()
