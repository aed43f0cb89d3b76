"""A run replayed in MuJoCo's interactive viewer (needs a display): plays in real time and loops; space pauses,
the left and right arrows step back and forward one second, Home goes to the start. The markers of the video
(references, trails, thrusts, forces) are drawn in the viewer's user scene."""

from __future__ import annotations

import time
from pathlib import Path

from aeroarm.viz.replay import load_replay
from aeroarm.viz.scene import add_markers, visual_model

SPACE, LEFT, RIGHT, HOME = 32, 263, 262, 268
"""GLFW key codes."""
STEP_S = 1.0


def view(folder: Path) -> None:
    """Open the viewer on the run in ``folder`` until its window is closed."""
    import mujoco
    import mujoco.viewer

    replay = load_replay(folder)
    model = visual_model(replay.robot, replay.scenario.surfaces)
    data = mujoco.MjData(model)
    start, end = float(replay.times[0]), float(replay.times[-1])
    state = {"t": start, "paused": False}

    def on_key(key: int) -> None:
        if key == SPACE:
            state["paused"] = not state["paused"]
        elif key in (LEFT, RIGHT):
            state["t"] = min(max(state["t"] + (STEP_S if key == RIGHT else -STEP_S), start), end)
        elif key == HOME:
            state["t"] = start

    with mujoco.viewer.launch_passive(model, data, key_callback=on_key) as viewer:
        last = time.monotonic()
        while viewer.is_running():
            now = time.monotonic()
            if not state["paused"]:
                state["t"] = start if state["t"] >= end else min(state["t"] + now - last, end)
            last = now
            k = replay.sample(state["t"])
            data.qpos[:] = replay.qpos(k)
            mujoco.mj_forward(model, data)
            with viewer.lock():
                viewer.user_scn.ngeom = 0
                add_markers(viewer.user_scn, replay.frame(k))
            viewer.sync()
            time.sleep(1.0 / 60.0)
