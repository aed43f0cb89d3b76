"""A run replayed from its log (what videos and the viewer show), without rendering: the replayed model stands
where the log says, each camera looks where it should, markers fit the scene; the offscreen backend is probed
in a child process; ``python -m aeroarm`` is the command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np

from aeroarm.viz.replay import load_replay
from aeroarm.viz.scene import add_markers, apply_camera, camera_pose, visual_model


def test_the_replayed_model_stands_where_the_log_says(short_run: Path) -> None:
    replay = load_replay(short_run)
    model = visual_model(replay.robot)
    data = mujoco.MjData(model)
    base = model.body(replay.robot.base_link).id
    ee = model.site(0).id if model.nsite else None
    for k in (0, len(replay.times) // 2, len(replay.times) - 1):
        data.qpos[:] = replay.qpos(k)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(data.xpos[base], replay.columns["base_position"][k], atol=1e-12)
        np.testing.assert_allclose(data.xmat[base].reshape(3, 3), replay.columns["rotation"][k], atol=1e-12)
        frame = replay.frame(k)
        np.testing.assert_allclose(frame.ee_position, replay.ee_world(slice(k, k + 1))[0])
        assert frame.saturated.shape == (len(replay.robot.airframe.rotors),) and not frame.saturated.any()
    assert ee is None or np.isfinite(data.site_xpos[ee]).all()
    assert replay.sample(replay.times[-1] + 10.0) == len(replay.times) - 1 and replay.sample(-1.0) == 0


def test_each_camera_looks_at_what_it_names_and_the_markers_fit_the_scene(short_run: Path) -> None:
    replay = load_replay(short_run)
    frame, extent = replay.frame(len(replay.times) - 1), replay.extent()
    assert np.array_equal(camera_pose("follow", frame, extent).lookat, frame.base_position)
    assert np.array_equal(camera_pose("end-effector", frame, extent).lookat, frame.ee_position)
    fixed = camera_pose("fixed", frame, extent)
    assert np.all(fixed.lookat >= extent[0]) and np.all(fixed.lookat <= extent[1]) and fixed.distance >= 2.0
    camera = mujoco.MjvCamera()
    apply_camera(camera, fixed)
    assert camera.type == mujoco.mjtCamera.mjCAMERA_FREE and np.allclose(camera.lookat, fixed.lookat)
    model = visual_model(replay.robot)
    scene = mujoco.MjvScene(model, maxgeom=1000)
    add_markers(scene, frame)
    assert 0 < scene.ngeom <= scene.maxgeom
    tight = mujoco.MjvScene(model, maxgeom=3)
    add_markers(tight, frame)  # a full scene takes what fits, never more
    assert tight.ngeom == 3


def test_an_offscreen_backend_is_found_and_the_module_is_the_command() -> None:
    env = {key: value for key, value in os.environ.items() if key not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    probe = subprocess.run([sys.executable, "-c", "from aeroarm.viz.backend import choose_backend; "
                            "print(choose_backend())"], capture_output=True, text=True, timeout=120, env=env)
    assert probe.returncode == 0 and probe.stdout.strip() in ("egl", "osmesa"), probe.stderr  # the videos' tests too
    version = subprocess.run([sys.executable, "-m", "aeroarm", "--version"], capture_output=True, text=True, timeout=60)
    assert version.returncode == 0 and version.stdout.startswith("aeroarm ")
