"""What every controller is to the runner: ``reset(state)`` then ``step(state, reference) -> Command`` once per
control period. The plant sees only the neutral part of the command (rotor thrusts and joint torques); the log
records the controller's own ``diagnostics`` whatever they hold.

Frames and units: the state is :class:`~aeroarm.state.RobotState` (world ENU / base FLU, the paper's nu); rotor
thrusts [N] in the airframe's rotor order, joint torques [N m], the generalised force
u = [world force (N); base torque (N m); joint torques (N m)].
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, JOINTS, Matrix, Vector
from aeroarm.reference.tasks import TaskSample
from aeroarm.errors import SimulationError
from aeroarm.robot.allocation import Allocation
from aeroarm.robot.description import Inertial, RobotDescription
from aeroarm.robot.perturbation import with_payload
from aeroarm.state import RobotState

Diagnostic = float | int | bool | str | np.ndarray
CLIP_TOLERANCE = 1e-9
"""[N] or [N m]: a command moved by clipping by no more than this (rounding) does not count as clipped."""


@dataclass(frozen=True)
class Command:
    """One control step's output: what the actuators apply, and the controller's own diagnostics (the same keys
    at every step; each becomes a log column of that name)."""

    thrusts: Vector
    joint_torques: Vector
    generalised_force: Vector
    diagnostics: Mapping[str, Diagnostic] = field(default_factory=dict)


CLIPPED_COLUMNS = {
    "clipped_thrust": "whether clipping to the rotors' range changed the controller's thrusts at this step",
    "clipped_joint_torque": "whether clipping to the joints' effort limits changed its joint torques",
}
"""The diagnostics :meth:`ActuatorLimits.clipped` adds."""


class Controller(Protocol):
    """A controller of the whole robot. ``name`` labels it in metrics and tables; ``attrs`` are constant facts
    about it recorded once in the log (e.g. the names of its QP rows); ``columns`` says what each key of its
    diagnostics holds (units, frame), written beside the column in the log (a controller of one's own may leave
    it out)."""

    name: str
    attrs: Mapping[str, str]
    columns: Mapping[str, str]

    def reset(self, state: RobotState) -> None:
        """Start from ``state`` (at rest, t = 0)."""

    def inform(self, conditions: Conditions) -> None:
        """What the controller is told of the world from now on (faults and payloads declared known to it);
        called only when that changes. Raises :class:`SimulationError` when it cannot control under them."""

    def step(self, state: RobotState, reference: TaskSample) -> Command:
        """The command for one control period at ``state`` (true or estimated) and the reference sample."""


@dataclass(frozen=True)
class Conditions:
    """Known rotor efficiencies (delivered thrust per unit command, 1 nominal, 0 lost) and a known payload held
    by the end-effector link (its frame), if any."""

    rotor_efficiencies: Vector
    payload: Inertial | None = None

    def actuators(self, nominal: ActuatorLimits) -> ActuatorLimits:
        """``nominal`` with the allocation of these efficiencies; SimulationError when the rotors left cannot
        produce independent thrust, roll, pitch and yaw."""
        try:
            return replace(nominal, allocation=nominal.allocation.with_efficiencies(self.rotor_efficiencies))
        except ValueError as exc:
            raise SimulationError(f"known rotor fault: {exc}") from exc

    def description(self, nominal: RobotDescription) -> RobotDescription:
        """``nominal`` holding the payload, if any."""
        return nominal if self.payload is None else with_payload(nominal, self.payload)


@dataclass(frozen=True)
class ActuatorLimits:
    """The rotors' thrust range [N] and the joints' torque limits [N m], with the allocation that maps thrusts
    to the base wrench."""

    allocation: Allocation
    thrust_min: float
    thrust_max: float
    torque_max: Vector

    @staticmethod
    def of(description: RobotDescription) -> ActuatorLimits:
        airframe = description.airframe
        return ActuatorLimits(Allocation(airframe), airframe.thrust_min, airframe.thrust_max, description.torque_max)

    def generalised_force(self, thrusts: Vector, joint_torques: Vector, rotation: Matrix) -> Vector:
        """u that rotor ``thrusts`` and ``joint_torques`` apply at attitude ``rotation`` (base to world)."""
        wrench = self.allocation.wrench(thrusts)  # [f_z; tau_b]
        u = np.empty(6 + joint_torques.size)
        u[BASE_LINEAR] = wrench[0] * rotation[:, 2]
        u[BASE_ANGULAR] = wrench[1:4]
        u[JOINTS] = joint_torques
        return u

    def clipped(self, thrusts: Vector, joint_torques: Vector, rotation: Matrix,
                diagnostics: Mapping[str, Diagnostic] = ()) -> Command:
        """The command with thrusts and torques clipped to their limits, u recomputed from what is applied, and
        ``clipped_thrust`` / ``clipped_joint_torque`` added to the diagnostics: whether clipping changed anything
        by more than :data:`CLIP_TOLERANCE` (a lost rotor's least-norm command of -1e-16 N is not clipped)."""
        applied_thrusts = np.clip(thrusts, self.thrust_min, self.thrust_max)
        applied_torques = np.clip(joint_torques, -self.torque_max, self.torque_max)
        return Command(
            applied_thrusts,
            applied_torques,
            self.generalised_force(applied_thrusts, applied_torques, rotation),
            {**dict(diagnostics),
             "clipped_thrust": bool(np.any(np.abs(applied_thrusts - thrusts) > CLIP_TOLERANCE)),
             "clipped_joint_torque": bool(np.any(np.abs(applied_torques - joint_torques) > CLIP_TOLERANCE))},
        )
