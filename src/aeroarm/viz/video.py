"""Runs rendered offscreen to one MP4: each run a panel (side by side when several), a caption on each.

Frames are taken every ``speed / fps`` seconds of simulated time from the start of the log: a run of duration T
gives round(T fps / speed) + 1 frames. Each frame shows the last logged control step at or before its time.
ffmpeg comes from the ``imageio-ffmpeg`` wheel (H.264, yuv420p: the size must be even). The file is written
beside its target and renamed into place when complete (nothing half-written on an error or Ctrl-C).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from aeroarm.viz.replay import Replay
from aeroarm.viz.scene import Camera, add_markers, apply_camera, camera_pose, visual_model

CAPTION_HEIGHT = 34
"""Caption band [px] at the top of each panel."""


class VideoInfo(NamedTuple):
    """What was written: the file, its frame count, rate [1/s], panel size [px] and the time rendering took [s]."""

    path: Path
    frames: int
    fps: float
    size: tuple[int, int]
    seconds: float


def frame_times(duration_s: float, fps: float, speed: float) -> np.ndarray:
    """Simulated times [s] of the frames of a replay of ``duration_s`` at ``fps``, ``speed`` × real time."""
    return np.arange(int(round(duration_s * fps / speed)) + 1) * speed / fps


class _Panel:
    """One run's model, data and renderer; :meth:`render` gives the picture of a simulated time."""

    def __init__(self, replay: Replay, width: int, height: int, camera: Camera) -> None:
        import mujoco

        self.replay, self.camera = replay, camera
        self.model = visual_model(replay.robot)
        self.data = mujoco.MjData(self.model)
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.view = mujoco.MjvCamera()
        self.extent = replay.extent()

    def render(self, t: float) -> np.ndarray:
        import mujoco

        k = self.replay.sample(self.replay.times[0] + t)
        self.data.qpos[:] = self.replay.qpos(k)
        mujoco.mj_forward(self.model, self.data)
        frame = self.replay.frame(k)
        apply_camera(self.view, camera_pose(self.camera, frame, self.extent))
        self.renderer.update_scene(self.data, camera=self.view)
        add_markers(self.renderer.scene, frame)
        image = self.renderer.render()
        return _caption(image, self.replay, float(self.replay.times[k]))

    def close(self) -> None:
        self.renderer.close()


def _caption(image: np.ndarray, replay: Replay, t: float) -> np.ndarray:
    """The image with a caption band: scenario, controller, time and the run's status (its cause once it
    happened)."""
    from PIL import Image, ImageDraw

    picture = Image.fromarray(image)
    draw = ImageDraw.Draw(picture, "RGBA")
    draw.rectangle([0, 0, picture.width, CAPTION_HEIGHT], fill=(0, 0, 0, 150))
    status = replay.status if replay.status == "ok" else f"{replay.status}: {replay.cause}"
    draw.text((6, 3), f"{replay.scenario.name} | {replay.controller} | t = {t:6.2f} s", fill=(255, 255, 255, 255))
    draw.text((6, 18), f"status: {status}"[:120], fill=(255, 255, 255, 255) if replay.status == "ok"
              else (255, 120, 120, 255))
    return np.asarray(picture)


def render_video(replays: Sequence[Replay], out: Path, fps: float = 30.0, size: tuple[int, int] = (640, 480),
                 camera: Camera = "follow", speed: float = 1.0,
                 progress: Callable[[int, int], None] | None = None) -> VideoInfo:
    """Write the MP4 of ``replays`` (side by side, each ``size`` = (width, height) px) to ``out``;
    ``progress(done, total)`` after each frame."""
    import imageio_ffmpeg

    width, height = size
    duration = max(float(r.times[-1] - r.times[0]) for r in replays)
    times = frame_times(duration, fps, speed)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = out.with_name(f".{out.stem}.partial{out.suffix or '.mp4'}")
    start = time.perf_counter()
    panels = [_Panel(r, width, height, camera) for r in replays]
    try:
        writer = imageio_ffmpeg.write_frames(str(staging), (width * len(panels), height), fps=fps, codec="libx264",
                                             pix_fmt_in="rgb24", pix_fmt_out="yuv420p", quality=None,
                                             macro_block_size=1, output_params=["-crf", "20", "-preset", "veryfast"],
                                             ffmpeg_log_level="error")
        writer.send(None)
        try:
            for done, t in enumerate(times, start=1):
                writer.send(np.ascontiguousarray(np.hstack([panel.render(float(t)) for panel in panels])))
                if progress is not None:
                    progress(done, times.size)
        finally:
            writer.close()
        os.replace(staging, out)
    finally:
        for panel in panels:
            panel.close()
        staging.unlink(missing_ok=True)
    return VideoInfo(out, int(times.size), fps, size, time.perf_counter() - start)
