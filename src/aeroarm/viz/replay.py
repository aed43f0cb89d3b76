"""A finished run read back for replay: its scenario, its true robot and the logged columns a picture needs.

Replaying sets the logged state (base position, attitude, joint angles at each control step) into the plant's
model and runs MuJoCo's kinematics only: what is shown is what was simulated, not a new simulation.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml
from pydantic import ValidationError

from aeroarm.conventions import matrix_to_quat_wxyz
from aeroarm.errors import InputError
from aeroarm.io.log import read_log, run_log
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.health import rotors_at_bound
from aeroarm.sim.scenario import Scenario
from aeroarm.viz.scene import TRAIL_POINTS, TRAIL_S, Frame

COLUMNS = ("time", "base_position", "rotation", "q", "ref_base_position", "ref_ee_position_base", "ee_position_base",
           "thrusts", "rotor_efficiency", "disturbance_force_base", "disturbance_force_ee")
REQUIRED = COLUMNS[:8]


class Replay(NamedTuple):
    """A run to replay: its folder, scenario, true robot, logged columns (control steps) and outcome."""

    folder: Path
    scenario: Scenario
    robot: RobotDescription
    columns: dict[str, np.ndarray]
    status: str
    cause: str
    controller: str

    @property
    def times(self) -> np.ndarray:
        return self.columns["time"]

    def sample(self, t: float) -> int:
        """The logged control step shown at time ``t`` [s]: the last one at or before it."""
        return max(int(np.searchsorted(self.times, t + 1e-9, side="right")) - 1, 0)

    def qpos(self, k: int) -> np.ndarray:
        """MuJoCo qpos of step ``k``: base position, attitude quaternion (w first), joint angles."""
        c = self.columns
        return np.concatenate([c["base_position"][k], matrix_to_quat_wxyz(c["rotation"][k]), c["q"][k]])

    def ee_world(self, steps: np.ndarray | slice) -> np.ndarray:
        """The end effector's logged positions at ``steps``, in the world frame [m]."""
        c = self.columns
        return c["base_position"][steps] + np.einsum("kij,kj->ki", c["rotation"][steps], c["ee_position_base"][steps])

    def frame(self, k: int) -> Frame:
        """What step ``k`` shows (world frame): references, trails over the last TRAIL_S, thrusts, forces."""
        c, airframe = self.columns, self.robot.airframe
        position, rotation = c["base_position"][k], c["rotation"][k]
        back = max(k - int(TRAIL_S * self.scenario.rates.control_hz), 0)
        steps = np.unique(np.linspace(back, k, TRAIL_POINTS).astype(int))
        ee_world = self.ee_world(steps)
        rotors = position + np.array([rotation @ rotor.position for rotor in airframe.rotors])
        efficiencies = c["rotor_efficiency"][k] if "rotor_efficiency" in c else None
        saturated = rotors_at_bound(c["thrusts"][k], airframe.thrust_min, airframe.thrust_max, efficiencies)
        force = {name: c[name][k] if name in c else np.zeros(3)
                 for name in ("disturbance_force_base", "disturbance_force_ee")}
        return Frame(
            base_position=position, ee_position=ee_world[-1], base_reference=c["ref_base_position"][k],
            ee_reference=position + rotation @ c["ref_ee_position_base"][k], base_trail=c["base_position"][steps],
            ee_trail=ee_world, rotor_positions=rotors, thrust_axis=rotation[:, 2], thrusts=c["thrusts"][k],
            saturated=saturated, force_base=force["disturbance_force_base"], force_ee=force["disturbance_force_ee"])

    def extent(self) -> tuple[np.ndarray, np.ndarray]:
        """The lowest and highest corner [m, world] of every logged base and end-effector position."""
        c = self.columns
        points = np.vstack([c["base_position"], self.ee_world(slice(None)), c["ref_base_position"]])
        return points.min(axis=0), points.max(axis=0)


def load_replay(run: str | Path) -> Replay:
    """The run in folder ``run`` (or its ``log.h5``); an :class:`InputError` in one line when it is missing, not
    an aeroarm run, or its log is truncated or has no steps."""
    from aeroarm.sim.runner import true_robot

    log = run_log(run)
    data = read_log(log, COLUMNS, attrs=True)
    attrs = data.pop("attrs")
    missing = [name for name in REQUIRED if name not in data]
    if missing:
        raise InputError(f"{log}: not a replayable aeroarm log (no {', '.join(missing)})")
    lengths = {len(data[name]) for name in data}
    if len(lengths) != 1 or not data["time"].size:
        raise InputError(f"{log}: truncated: its columns have {sorted(lengths)} steps")
    if not np.all(np.isfinite(data["base_position"])) or not np.all(np.diff(data["time"]) > 0):
        raise InputError(f"{log}: damaged: non-finite base positions or times out of order")
    try:
        scenario = Scenario.model_validate(yaml.safe_load(str(attrs["config_yaml"])))
        robot = true_robot(scenario).description  # the plant's robot: no pre-flight of a run already made
    except (yaml.YAMLError, ValidationError) as exc:
        raise InputError(f"{log}: its configuration is not a valid scenario of this aeroarm ({type(exc).__name__})") \
            from None
    except InputError as exc:
        raise InputError(f"{log}: its robot cannot be rebuilt: {exc}") from None
    return Replay(log.parent, scenario, robot, data, str(attrs.get("status", "")), str(attrs.get("cause", "")),
                  str(attrs.get("controller", "")))
