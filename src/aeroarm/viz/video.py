"""Runs rendered offscreen to one MP4: each run a panel (side by side when several), a caption on each.

Frames are taken every ``speed / fps`` seconds of simulated time from the start of the log: a run of duration T
gives round(T fps / speed) + 1 frames, produced one at a time. Each frame shows the last logged control step at
or before its time. ffmpeg comes from the ``imageio-ffmpeg`` wheel (H.264, yuv420p: the size must be even); what
it prints is kept from the terminal, and a failure of it is one line. Before anything is rendered the frame count,
the disk the MP4 may need and the memory rendering needs are checked against bounds and against the machine
(:func:`check_video`). The file is written beside its target and renamed into place when complete (nothing
half-written on an error or Ctrl-C); it carries aeroarm's mark, the MP4 comment tag :data:`MARK`, by which
:func:`has_mark` recognises a video that ``aeroarm render`` may replace.
"""

from __future__ import annotations

import errno
import os
import re
import shutil
import signal
import struct
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, NamedTuple

from aeroarm.errors import InputError
from aeroarm.io.run_dir import staged_file

if TYPE_CHECKING:  # imported where used: the CLI reads the bounds below before MuJoCo may be imported
    import numpy as np

    from aeroarm.viz.replay import Replay
    from aeroarm.viz.scene import Camera

CAPTION_HEIGHT = 34
"""Caption band [px] at the top of each panel."""
FPS_RANGE = (1.0, 240.0)
"""Frames per second of video: 240 Hz is the fastest common display refresh (and phone slow-motion capture);
a player shows at most one frame per refresh, so more frames are never seen. Below 1 fps it is a slide show."""
SPEED_RANGE = (0.01, 100.0)
"""Simulated seconds per video second: 100× slow motion shows each 200 Hz control step for 15 frames at 30 fps
already; at 100× fast a 40 s run lasts 0.4 s."""
MAX_FRAMES = 108_001
"""Frames per video: an hour of run at 30 fps. Rendering them takes 72 min at 640x480 on a 2-core machine with
software OpenGL (40 ms a frame; 30 ms at 64x64, 220 ms at 1920x1080, 0.7-0.9 s at 3840x2160): more is a slip of
--fps or --speed far more often than a wish."""
CRF = 20
"""x264's constant rate factor (lower is better and larger)."""
ENCODER_THREADS = 2
"""x264's threads: its memory grows with them (at 3840x2160, 781 MiB with 1, 1955 MiB with 16), and by default
it takes 1.5 per core of the machine."""
RENDER_BYTES = 700 * 2**20
"""Upper estimate of the memory rendering takes whatever the size [bytes]: the process, MuJoCo and ffmpeg
(measured: 427 MiB at 640x480, up to 584 MiB while the GL backend is probed)."""
RENDER_BYTES_PER_PIXEL = 200
"""Upper estimate of the memory rendering takes per pixel of a frame, all panels [bytes]: the offscreen GL
buffers, the pictures and ffmpeg's frames (measured: 84 to 148 above 400 MiB, from 640x480 to two panels of
3840x2160, peak resident size of aeroarm and ffmpeg together)."""
MARK = "aeroarm video"
"""The MP4 comment tag (moov/udta/meta/ilst/©cmt) of a video aeroarm wrote: such a file may be replaced."""
_MAX_BOXES = 1000
"""Boxes read per level of an MP4 when looking for the mark (ours have a few)."""


class VideoInfo(NamedTuple):
    """What was written: the file, its frame count, rate [1/s], panel size [px] and the time rendering took [s]."""

    path: Path
    frames: int
    fps: float
    size: tuple[int, int]
    seconds: float


def frame_count(duration_s: float, fps: float, speed: float) -> int:
    """Frames of a replay of ``duration_s`` [s] at ``fps`` [1/s], ``speed`` × real time."""
    return int(round(duration_s * fps / speed)) + 1


def frame_times(duration_s: float, fps: float, speed: float) -> Iterator[float]:
    """Simulated times [s] of the frames of a replay of ``duration_s`` at ``fps``, ``speed`` × real time, one at a
    time."""
    return (k * speed / fps for k in range(frame_count(duration_s, fps, speed)))


def mp4_bytes(frames: int, pixels: int) -> float:
    """Upper estimate of the size [bytes] of an MP4 of ``frames`` frames of ``pixels`` each at :data:`CRF`: 2 kB
    a frame of 64x64, growing as pixels^0.66. That is 2.1 to 2.5 times the largest frames measured with every
    frame intra-coded (a frame rate so low that no frame resembles the one before; 0.9 kB at 64x64, 14 kB at
    640x480, 53 kB at 1920x1080, 133 kB at 3840x2160), and 10 to 30 times what a 30 fps video takes."""
    return frames * 2000.0 * (pixels / 4096) ** 0.66


def _available_memory() -> int | None:
    """MemAvailable of /proc/meminfo [bytes]; None where there is none."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_video(duration_s: float, panels: int, fps: float, size: tuple[int, int], speed: float,
                out: Path) -> int:
    """The frame count of a video of ``panels`` runs of up to ``duration_s`` [s], each ``size`` px, at ``fps`` and
    ``speed``, to ``out``; an :class:`InputError` naming the options with the numbers when it exceeds
    :data:`MAX_FRAMES`, when the MP4 may not fit in the free space of ``out``'s filesystem, or when rendering needs
    more memory than the machine has available."""
    frames = frame_count(duration_s, fps, speed)
    options = f"--fps {fps:g} --speed {speed:g}"
    if frames > MAX_FRAMES:
        raise InputError(f"{options}: {frames:,} frames for {duration_s:g} s of run; at most {MAX_FRAMES:,} (an hour "
                         "at 30 fps): lower --fps or raise --speed")
    width, height = size[0] * panels, size[1]
    options, pixels = f"--size {size[0]}x{size[1]} {options}", width * height
    disk = mp4_bytes(frames, pixels)
    folder = next(p for p in (out.parent, *out.parent.parents) if p.is_dir())
    free = shutil.disk_usage(folder).free
    if disk > free:
        raise InputError(f"{options}: {frames:,} frames of {width}x{height} px may need up to {disk / 1e6:,.1f} MB "
                         f"on disk; {folder} has {free / 1e6:,.1f} MB free")
    memory, available = RENDER_BYTES + RENDER_BYTES_PER_PIXEL * pixels, _available_memory()
    if available is not None and memory > available:
        raise InputError(f"--size {size[0]}x{size[1]}: rendering frames of {width}x{height} px needs up to "
                         f"{memory / 1e6:,.0f} MB of memory; this machine has {available / 1e6:,.0f} MB available")
    return frames


def _boxes(file: BinaryIO, start: int, end: int) -> Iterator[tuple[bytes, int, int]]:
    """The MP4 boxes between offsets ``start`` and ``end`` of ``file``: (type, offset of the content, offset of
    the end), reading their headers only; stops at a damaged header and after :data:`_MAX_BOXES`."""
    offset = start
    for _ in range(_MAX_BOXES):
        if offset + 8 > end:
            return
        file.seek(offset)
        header = file.read(8)
        if len(header) < 8:
            return
        size, kind = struct.unpack(">I4s", header)
        content = offset + 8
        if size == 1:  # a 64-bit size follows
            large = file.read(8)
            if len(large) < 8:
                return
            size, content = struct.unpack(">Q", large)[0], content + 8
        elif size == 0:  # up to the end
            size = end - offset
        if size < content - offset or offset + size > end:
            return
        yield kind, content, offset + size
        offset += size


def is_mp4(path: Path) -> bool:
    """Whether ``path`` starts as an MP4 does (an ``ftyp`` box)."""
    try:
        with path.open("rb") as file:
            return file.read(8)[4:] == b"ftyp"
    except OSError:
        return False


def has_mark(path: Path) -> bool:
    """Whether the MP4 ``path`` carries aeroarm's mark: :data:`MARK` as its comment tag, found by walking the
    headers of moov/udta/meta/ilst/©cmt/data (bounded reads, the media data skipped)."""
    try:
        with path.open("rb") as file:
            start, end = 0, os.fstat(file.fileno()).st_size
            for kind in (b"moov", b"udta", b"meta", b"ilst", b"\xa9cmt", b"data"):
                start, end = next(((s, e) for k, s, e in _boxes(file, start, end) if k == kind), (None, None))
                if start is None:
                    return False
                if kind == b"meta":  # a full box: version and flags before its children
                    start += 4
            file.seek(start + 8)  # the data box: type and locale, then the text
            return file.read(min(end - start - 8, 256)) == MARK.encode()
    except OSError:
        return False


class _Panel:
    """One run's model, data and renderer; :meth:`render` gives the picture of a simulated time."""

    def __init__(self, replay: Replay, width: int, height: int, camera: Camera) -> None:
        import mujoco

        from aeroarm.viz.scene import visual_model

        self.replay, self.camera = replay, camera
        self.model = visual_model(replay.robot, replay.scenario.surfaces)
        self.model.vis.global_.offwidth, self.model.vis.global_.offheight = width, height  # buffers of this size
        self.data = mujoco.MjData(self.model)
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.view = mujoco.MjvCamera()
        self.extent = replay.extent()

    def render(self, t: float) -> np.ndarray:
        import mujoco

        from aeroarm.viz.scene import add_markers, apply_camera, camera_pose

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
    import numpy as np
    from PIL import Image, ImageDraw

    picture = Image.fromarray(image)
    draw = ImageDraw.Draw(picture, "RGBA")
    draw.rectangle([0, 0, picture.width, CAPTION_HEIGHT], fill=(0, 0, 0, 150))
    status = replay.status if replay.status == "ok" else f"{replay.status}: {replay.cause}"
    draw.text((6, 3), f"{replay.scenario.name} | {replay.controller} | t = {t:6.2f} s", fill=(255, 255, 255, 255))
    draw.text((6, 18), f"status: {status}"[:120], fill=(255, 255, 255, 255) if replay.status == "ok"
              else (255, 120, 120, 255))
    return np.asarray(picture)


class _Encoder:
    """ffmpeg encoding RGB frames of ``size`` (width, height) px at ``fps`` to the MP4 ``path`` (staged for
    ``out``), marked as aeroarm's. Its messages go to a temporary file, never to the terminal; it runs in a session
    of its own (a Ctrl-C reaches aeroarm only, which stops it). A failure is an OSError naming ``out`` with
    ffmpeg's last line."""

    def __init__(self, path: Path, out: Path, size: tuple[int, int], fps: float) -> None:
        import imageio_ffmpeg

        self.out, self.messages = out, tempfile.TemporaryFile()
        command = [imageio_ffmpeg.get_ffmpeg_exe(), "-nostdin", "-hide_banner", "-loglevel", "error", "-y",
                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{size[0]}x{size[1]}",
                   "-r", str(Fraction(fps).limit_denominator()), "-i", "-", "-an", "-vcodec", "libx264",
                   "-pix_fmt", "yuv420p", "-crf", str(CRF), "-preset", "veryfast", "-threads", str(ENCODER_THREADS),
                   "-metadata", f"comment={MARK}", "-f", "mp4", str(path)]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                        stderr=self.messages, start_new_session=True)

    def write(self, frame: np.ndarray) -> None:
        """Send one frame (a C-contiguous height x width x 3 uint8 array)."""
        try:
            self.process.stdin.write(frame.data)
        except BrokenPipeError:  # ffmpeg stopped: what it said is the error
            self.process.wait()
            raise self._failure() from None

    def finish(self) -> None:
        """Wait for ffmpeg to write the end of the file."""
        try:
            self.process.stdin.close()
        except BrokenPipeError:
            pass
        if self.process.wait() != 0:
            raise self._failure()

    def close(self) -> None:
        """Stop ffmpeg if it still runs (an error or an interrupt while encoding)."""
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self.messages.close()

    def _failure(self) -> OSError:
        self.messages.seek(0, os.SEEK_END)
        self.messages.seek(max(self.messages.tell() - 2000, 0))
        lines = self.messages.read().decode(errors="replace").strip().splitlines()
        code = self.process.returncode
        said = (re.sub(r"^\[[^]]*\]\s*", "", lines[-1].strip()) if lines  # without its "[muxer @ 0x...]"
                else f"killed by {signal.Signals(-code).name}" if code < 0 else f"exit code {code}")
        return OSError(errno.EIO, f"ffmpeg failed: {said}", str(self.out))


def render_video(replays: Sequence[Replay], out: Path, fps: float = 30.0, size: tuple[int, int] = (640, 480),
                 camera: Camera = "follow", speed: float = 1.0,
                 progress: Callable[[int, int], None] | None = None, commit: bool = False) -> VideoInfo:
    """Write the MP4 of ``replays`` (side by side, each ``size`` = (width, height) px) to ``out``, replacing it
    if there (a command checks first that it may: :func:`~aeroarm.io.run_dir.check_output_file` with
    :func:`is_mp4` and :func:`has_mark`); ``progress(done, total)`` after each frame. An :class:`InputError`
    before anything is rendered when the video exceeds a bound or the machine (:func:`check_video`) or its folder
    cannot be written. ``commit``: the video is the command's output, signals are ignored once it is in place
    (see :func:`~aeroarm.io.run_dir.staged_file`)."""
    import numpy as np

    width, height = size
    duration = max(float(r.times[-1] - r.times[0]) for r in replays)
    frames = check_video(duration, len(replays), fps, size, speed, out)
    start = time.perf_counter()
    with staged_file(out, "--out", commit) as staging:
        panels: list[_Panel] = []
        encoder = None
        try:
            for replay in replays:
                panels.append(_Panel(replay, width, height, camera))
            encoder = _Encoder(staging, out, (width * len(panels), height), fps)
            for done, t in enumerate(frame_times(duration, fps, speed), start=1):
                encoder.write(np.hstack([panel.render(t) for panel in panels]))
                if progress is not None:
                    progress(done, frames)
            encoder.finish()
        finally:
            if encoder is not None:
                encoder.close()
            for panel in panels:
                panel.close()
    return VideoInfo(out, frames, fps, size, time.perf_counter() - start)
