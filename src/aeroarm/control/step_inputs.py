"""What the tasks and limits of the whole-body controller see at one control step."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from aeroarm.control.contact import ContactSample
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

    The QP's decision vector is x = [nu_dot; lambda; f_c]: lambda (``n_redundant`` = N - 4 entries, none on a
    quadrotor) moves the rotor thrusts along the allocation's null space (docs/controller.md#redundant-rotors);
    f_c (3 entries in contact, none otherwise) is the force the surface applies to the tool, world
    frame (:mod:`aeroarm.control.contact`); then u = M nu_dot + h - J_c^T f_c. Tasks and limits that do not
    involve the trailing entries return rows over the leading ones only."""

    state: RobotState
    terms: ModelTerms
    force: AffineForce
    reference: TaskSample
    actuators: ActuatorLimits
    integral_force: Vector
    """L s [world force (N); base torque (N m); joint torques (N m)], part of ``force.bias``; zero without the
    integral."""
    contact: ContactSample | None = None
    """The contact this step is in, or None (free motion)."""
    tool: tuple[Matrix, Vector] | None = None
    """In contact, (J_c, drift) of the tool point, world (:func:`~aeroarm.control.contact.tool_jacobian`, computed
    once per step by the controller, which also releases the integral along J_c); None in free motion."""

    @cached_property
    def thrust_map(self) -> Matrix:
        """Ξ⁻¹ P_B of the known allocation (rotor thrusts F = Ξ⁻¹ P_B u), computed once per step."""
        return rotor_thrust_map(self.actuators.allocation, self.force)

    @property
    def n_redundant(self) -> int:
        return self.actuators.allocation.null_space.shape[1]

    @property
    def contact_offset(self) -> int:
        """Where f_c starts in x."""
        return self.state.nu.size + self.n_redundant

    def force_rows(self, selector: Matrix | slice, null: Matrix | None = None) -> tuple[Matrix, Vector]:
        """(A, b) with ``selector @ u = A x + b`` (a slice selects entries of u) over nu_dot, then the lambda columns
        ``null`` (what they add to the selected quantity: the rotor thrusts' null space; zeros when not given), then
        in contact f_c's."""
        picked = isinstance(selector, slice)
        a, b = (self.force.mass[selector], self.force.bias[selector]) if picked else self.force.rows(selector)
        blocks = [a]
        if null is not None:
            blocks.append(null)
        elif self.tool is not None and self.n_redundant:
            blocks.append(np.zeros((a.shape[0], self.n_redundant)))
        if self.tool is not None:
            transposed = self.tool[0].T
            blocks.append(-transposed[selector] if picked else -selector @ transposed)
        return (np.hstack(blocks) if len(blocks) > 1 else a), b
