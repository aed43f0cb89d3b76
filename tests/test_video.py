"""Videos of runs: an MP4 replayed from the log decodes with the stated frame count, its frames show something and
change, and the robot's pixels move where the logged base moves (checked against a pinhole projection of the
logged base through the camera, computed here from MuJoCo's free-camera convention)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aeroarm.io.log import read_log

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

LATERAL_MOVE = ["duration_s=2", "reference.base.segments=[{target: [0.6, 0.0, 1.0], t_start: 0.3, t_end: 1.5}]",
                "reference.yaw.segments=[]", "reference.end_effector.segments=[]"]
WIDTH, HEIGHT, FPS = 320, 240, 15.0


def _aeroarm(*args: str) -> subprocess.CompletedProcess:
    # A process of its own: MuJoCo fixes its GL backend when first imported, which the test process already did.
    return subprocess.run([sys.executable, "-m", "aeroarm", *args], capture_output=True, text=True, timeout=600)


def _frames(path: Path) -> tuple[dict, np.ndarray]:
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    return meta, np.array([np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader])


@pytest.fixture(scope="module")
def rendered(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("video")
    run = folder / "run"
    done = _aeroarm("run", "s1-setpoint", *(a for o in LATERAL_MOVE for a in ("--set", o)), "--out", str(run),
                    "--quiet")
    assert done.returncode == 0, done.stderr
    video = folder / "fixed.mp4"
    done = _aeroarm("render", str(run), "--out", str(video), "--camera", "fixed", "--fps", str(FPS),
                    "--size", f"{WIDTH}x{HEIGHT}", "--quiet")
    if "no offscreen OpenGL backend" in done.stderr:
        pytest.skip(done.stderr.strip())
    assert done.returncode == 0, done.stderr
    return run, video


def test_the_video_decodes_with_one_frame_per_period_and_shows_a_moving_picture(rendered) -> None:
    run, video = rendered
    meta, frames = _frames(video)
    assert meta["fps"] == FPS and meta["size"] == (WIDTH, HEIGHT)
    duration = float(read_log(run / "log.h5", ["time"])["time"][-1])
    assert abs(len(frames) - FPS * duration) <= 1
    assert all(frame.std() > 10.0 for frame in frames)  # not blank
    changes = [np.abs(a.astype(int) - b).mean() for a, b in zip(frames[:-1], frames[1:])]
    assert np.mean(np.array(changes) > 0.05) > 0.5  # most frames differ from the one before


def test_the_robot_moves_in_the_picture_where_the_logged_base_moves(rendered) -> None:
    from aeroarm.viz.replay import load_replay
    from aeroarm.viz.scene import camera_pose, visual_model
    from aeroarm.viz.video import CAPTION_HEIGHT, frame_times

    run, video = rendered
    _, frames = _frames(video)
    replay = load_replay(run)
    steps = [replay.sample(float(t)) for t in frame_times(float(replay.times[-1]), FPS, 1.0)]
    pose = camera_pose("fixed", replay.frame(steps[0]), replay.extent())
    # MuJoCo's free camera looks along (cos el cos az, cos el sin az, sin el) from lookat - distance * that.
    az, el = math.radians(pose.azimuth), math.radians(pose.elevation)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    eye = pose.lookat - pose.distance * forward
    fovy = math.radians(visual_model(replay.robot).vis.global_.fovy)
    focal = 0.5 * HEIGHT / math.tan(0.5 * fovy)
    up = np.cross(right, forward)
    base = replay.columns["base_position"][steps]
    depth = (base - eye) @ forward
    projected = 0.5 * WIDTH + focal * ((base - eye) @ right) / depth
    row = 0.5 * HEIGHT - focal * ((base - eye) @ up) / depth

    picture = frames[:, CAPTION_HEIGHT + 2:].astype(int)
    background = np.median(picture, axis=0)
    robot = np.abs(picture - background).sum(axis=-1) > 60
    rows = np.arange(CAPTION_HEIGHT + 2, HEIGHT)[None, :, None]
    robot &= np.abs(rows - row[:, None, None]) < 0.15 * HEIGHT  # the robot's band of rows, not its shadow below
    columns = np.arange(WIDTH)
    centroid = np.array([(mask.sum(axis=0) * columns).sum() / mask.sum() for mask in robot])
    assert robot.sum(axis=(1, 2)).min() > 50  # the robot is in every frame, on its projected row
    moved, expected = centroid[-1] - centroid[0], projected[-1] - projected[0]
    assert expected > 40.0  # a lateral move to the right of the picture (world x runs left to right)
    assert abs(moved - expected) < 0.2 * expected  # the centroid also holds the arm, trails and markers (12 % here)
    assert np.corrcoef(centroid, projected)[0, 1] > 0.97


def test_a_bad_run_is_one_line_and_exit_2(tmp_path: Path) -> None:
    truncated = tmp_path / "cut"
    truncated.mkdir()
    (truncated / "log.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(2000))
    for run in (tmp_path / "missing", tmp_path, truncated):
        done = _aeroarm("render", str(run), "--quiet")
        assert done.returncode == 2 and done.stderr.count("\n") == 1 and str(run) in done.stderr
        assert not list(tmp_path.rglob("*.mp4"))


def test_compare_video_puts_the_controllers_side_by_side_and_the_page_shows_it(tmp_path: Path) -> None:
    out = tmp_path / "compare"
    done = _aeroarm("compare", "s1-setpoint", "--set", "duration_s=0.5", "--controllers", "wbc-qp,geometric",
                    "--video", "--size", "160x120", "--fps", "10", "--out", str(out), "--quiet")
    if "no offscreen OpenGL backend" in done.stderr:
        pytest.skip(done.stderr.strip())
    assert done.returncode == 0, done.stderr
    meta, frames = _frames(out / "video.mp4")
    assert meta["size"] == (320, 120) and len(frames) == 6
    left, right = frames[:, :, :160], frames[:, :, 160:]
    assert left.std() > 10.0 and right.std() > 10.0  # both panels drawn
    assert 'src="video.mp4"' in (out / "report.html").read_text()
    manifest = (out / ".aeroarm.json").read_text()
    assert '"video.mp4"' in manifest  # part of the output: replaced with it, never left behind
