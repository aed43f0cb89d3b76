"""What a run records: one row per control step in its :class:`~aeroarm.io.log.StepLog`, and the run's outcome.

A row holds the true state, the reference, the neutral command and whatever the controller put in its
``diagnostics``; with sensing, the state the estimators produced.
"""

from __future__ import annotations

from array import array
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from aeroarm.control.controller import Command
from aeroarm.io.log import StepLog
from aeroarm.plant.mujoco_plant import PlantState
from aeroarm.reference.tasks import TaskSample
from aeroarm.sim.sensing import SensingLoop
from aeroarm.sim.status import RunStatus
from aeroarm.state import RobotState


@dataclass
class RunLog:
    """A run's outcome: its :class:`~aeroarm.sim.status.RunStatus` and its ``cause`` ("t = ... s: why"),
    the controller's name and type, wall time, per-step controller timings [µs] (8 bytes a step) and the
    :class:`StepLog`."""

    steps: StepLog
    controller: str = ""
    controller_type: str = ""
    """The scenario's ``controller.type``, or ``custom`` for a controller given to the run."""
    status: RunStatus = RunStatus.OK
    cause: str = ""
    wall_time_s: float = 0.0
    control_step_us: array[float] = field(default_factory=lambda: array("d"))

    def read(self, names: list[str] | tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """Logged columns by name (all by default)."""
        return self.steps.read(names)

    def columns(self) -> Mapping[str, np.ndarray]:
        """Logged columns read when looked up (what long runs use: only the columns in use are in memory)."""
        return self.steps.columns()

    @cached_property
    def arrays(self) -> dict[str, np.ndarray]:
        """Every logged column (for short runs; long runs read the columns they need with :meth:`read`)."""
        return self.read()

    @property
    def attrs(self) -> dict:
        return self.steps.attrs


STEP_COLUMNS = {
    "time": "scenario time of the control step [s]",
    "base_position": "true base position p_B [m, world]",
    "rotation": "true base attitude R, base to world (3 x 3)",
    "nu": "true generalised velocity nu = [pdot_B (world) [m/s]; omega_B (base) [rad/s]; qdot [rad/s]]",
    "q": "true joint angles [rad] (the plant's encoders' truth)",
    "ee_position_base": "true end-effector position p_E^B [m, base frame]",
    "ref_base_position": "reference base position p_B,d [m, world]",
    "ref_yaw": "reference yaw psi_d [rad] (continuous)",
    "ref_ee_position_base": "reference end-effector position p_E,d^B [m, base frame]",
    "thrusts": "rotor thrusts applied [N] (the controller's command within the rotors' range)",
    "joint_torques": "joint torques applied [N m]",
    "generalised_force": "the controller's generalised force u [N, N m] (wbc: S^T u of the QP)",
}
"""The columns of :func:`step_columns` (a controller's diagnostics add its own, ``Controller.columns``)."""
ESTIMATE_COLUMNS = {
    "est_position": "estimated base position [m, world]",
    "est_rotation": "estimated base attitude, base to world (3 x 3)",
    "est_nu": "estimated generalised velocity (as nu)",
    "est_q": "joint angles read by the encoders [rad] (quantised)",
    "est_gyro_bias": "estimated gyroscope bias [rad/s, IMU frame]",
    "imu_spikes": "IMU samples the world spiked so far",
    "rejected_imu_samples": "IMU samples the estimator's gate rejected so far",
    "rejected_gnss_fixes": "GNSS fixes the estimator's gate rejected so far",
}
"""The columns of :func:`estimate_columns`."""


def step_columns(t: float, truth: PlantState, ref: TaskSample, command: Command) -> dict:
    """One control step's row of the log: true state, reference, command and the controller's diagnostics."""
    robot = truth.robot
    return {
        "time": t,
        "base_position": robot.position,
        "rotation": robot.rotation,
        "nu": robot.nu,
        "q": robot.q,
        "ee_position_base": truth.ee_position_base,
        "ref_base_position": np.asarray(ref.base_pos),
        "ref_yaw": float(ref.yaw),
        "ref_ee_position_base": np.asarray(ref.ee_pos),
        "thrusts": command.thrusts,
        "joint_torques": command.joint_torques,
        "generalised_force": command.generalised_force,
        **command.diagnostics,
    }


def estimate_columns(estimate: RobotState, sensing: SensingLoop) -> dict:
    """The state the estimators produced at this control step (the controller's input when fed back), and the
    running counts of IMU samples spiked by outlier entries, IMU samples and GNSS fixes the gates rejected."""
    navigation = sensing.navigation
    return {
        "est_position": estimate.position,
        "est_rotation": estimate.rotation,
        "est_nu": estimate.nu,
        "est_q": estimate.q,
        "est_gyro_bias": navigation.gyro_bias,
        "imu_spikes": sensing.imu_spikes,
        "rejected_imu_samples": navigation.rejected_imu_samples,
        "rejected_gnss_fixes": navigation.rejected_gnss_fixes,
    }
