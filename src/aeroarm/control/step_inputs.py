"""What the tasks and limits of the whole-body controller see at one control step."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from aeroarm.control.controller import ActuatorLimits
from aeroarm.control.limits.thrust import rotor_thrust_map
from aeroarm.control.limits.wrench import AffineForce
from aeroarm.conventions import Matrix, Vector
from aeroarm.model.dynamics import ModelTerms
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


@dataclass(frozen=True)
class StepInputs:
    """The state the controller acts on (true or estimated), the model terms there, the generalised force as an
    affine function of nu_dot (u = M nu_dot + h, h = C nu + G + L s, the one the command applies) and the
    reference sample, and the actuators as the controller knows them (their allocation with the known rotor
    efficiencies). Frames and units as in :mod:`aeroarm.conventions`.

    The QP's decision vector is x = [nu_dot; lambda]: lambda (``n_redundant`` = N - 4 entries, none on a
    quadrotor) moves the rotor thrusts along the allocation's null space (docs/controller.md#redundant-rotors);
    tasks and limits that do not involve it return rows over nu_dot only."""

    state: RobotState
    terms: ModelTerms
    force: AffineForce
    reference: TaskSample
    actuators: ActuatorLimits
    integral_force: Vector
    """L s [world force (N); base torque (N m); joint torques (N m)], part of ``force.bias``; zero without the
    integral."""

    @cached_property
    def thrust_map(self) -> Matrix:
        """Ξ⁻¹ P_B of the known allocation (rotor thrusts F = Ξ⁻¹ P_B u), computed once per step."""
        return rotor_thrust_map(self.actuators.allocation, self.force)

    @property
    def n_redundant(self) -> int:
        return self.actuators.allocation.null_space.shape[1]
