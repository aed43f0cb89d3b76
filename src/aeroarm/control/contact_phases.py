"""The phases of a contact plan, step by step (docs/contact.md): what the whole-body controller is told
(:class:`~aeroarm.control.contact.ContactSample` or free motion) and the end-effector reference of the approach and
the retreat, from the time and the wrist F/T sensor's normal force.

The approach and the retreat move the tool's target in the world along the surface normal n at the plan's speed,
from where the tool was when the phase began; the base-frame target the end-effector task tracks is
``R^T (p_target - p_B)`` at the state the controller sees. In contact the tool is held where it touched (the
controller's contact rows; the reference logged and watched by the health checks is that point) and the set force is ``detect_n + (force - detect_n) r``, r rising from 0 to 1 over
``ramp_s`` after the touch, 1 for ``hold_s``, back to 0 over ``ramp_s`` before the release (letting go of 3 N at
once leaves the tilted vehicle falling towards the surface), turned into the QP's target by
:class:`~aeroarm.control.contact.ForceFeedback`.
"""

from __future__ import annotations

import enum

import numpy as np

from aeroarm.control.contact import ContactSample, ForceFeedback
from aeroarm.conventions import Vector
from aeroarm.reference.contact_plan import ContactPlan
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


class Phase(enum.IntEnum):
    """Logged as its number (``contact_phase``)."""

    FREE = 0
    APPROACH = 1
    CONTACT = 2
    RELEASE = 3


class ContactPhases:
    """Stateful over one run: ``plan``, the surface's unit ``normal`` (world, towards the robot) and friction
    coefficient as the controller believes them, the control period ``dt`` [s] and the force PI's gains."""

    def __init__(self, plan: ContactPlan, normal: Vector, friction: float, dt: float, kp: float, ki: float) -> None:
        self.plan, self.normal, self.friction, self.dt = plan, normal, friction, dt
        self.feedback = ForceFeedback(kp, ki, dt, limit=plan.force)
        self.phase = Phase.FREE
        self.transitions: list[tuple[float, str]] = []
        """(time [s], phase name) of every change, the first at the plan's start."""
        self.touched_at: float | None = None
        self.losses = 0
        self.lost_since: float | None = None
        self.lost_time_s = 0.0
        self.set_force = 0.0
        self.target_force = 0.0
        self._anchor: Vector | None = None
        self._since = 0.0
        self._release_at: float | None = None

    def _enter(self, phase: Phase, t: float, tool: Vector) -> None:
        self.phase, self._since, self._anchor = phase, t, tool.copy()
        self.transitions.append((t, phase.name.lower()))

    def step(self, t: float, state: RobotState, tool: Vector, measured: float, ref: TaskSample,
             ) -> tuple[ContactSample | None, TaskSample]:
        """The contact (or None) and the reference of the step at time ``t`` [s], with the state the controller sees,
        the tool point ``tool`` [m, world] and the measured normal force ``measured`` [N] (n . F/T force, world)."""
        plan = self.plan
        if self.phase is Phase.FREE and self._release_at is None and t >= plan.start_s:
            self._enter(Phase.APPROACH, t, tool)
        if self.phase is Phase.APPROACH and measured > plan.detect_n:
            if self.touched_at is None:
                self.touched_at = t
            self._enter(Phase.CONTACT, t, tool)
            self._end_loss(t)
        elif self.phase is Phase.CONTACT:
            if measured < plan.lost_n:  # lost: approach again, the time counts as lost
                self.losses += 1
                self.lost_since = t
                self._enter(Phase.APPROACH, t, tool)
            elif self.touched_at is not None and t >= self.touched_at + 2.0 * plan.ramp_s + plan.hold_s:
                self._release_at = t
                self._enter(Phase.RELEASE, t, tool)
        elif self.phase is Phase.RELEASE and t >= self._since + plan.retreat_m / plan.approach_speed:
            self._enter(Phase.FREE, t, tool)
        self.set_force = self.target_force = 0.0
        if self.phase is Phase.CONTACT:
            assert self.touched_at is not None
            since = t - self.touched_at
            down = since - plan.ramp_s - plan.hold_s  # after the hold the force ramps down as it rose
            rise = 1.0 if plan.ramp_s == 0.0 else min(1.0, since / plan.ramp_s, 1.0 - down / plan.ramp_s)
            self.set_force = plan.detect_n + (plan.force - plan.detect_n) * rise
            self.target_force = self.feedback.target(self.set_force, measured)
            return (ContactSample(self.normal, self.target_force, self.friction, plan.min_force),
                    self._moving(ref, state, np.zeros(3), t))  # the touch point: what the contact rows hold
        if self.phase is Phase.APPROACH:
            return None, self._moving(ref, state, -self.normal, t)
        if self.phase is Phase.RELEASE:
            return None, self._moving(ref, state, self.normal, t)
        return None, ref

    def _moving(self, ref: TaskSample, state: RobotState, direction: Vector, t: float) -> TaskSample:
        """The reference with the tool's target moving from the phase's anchor along ``direction`` (world) at the
        plan's speed (base frame at ``state``)."""
        assert self._anchor is not None
        speed = self.plan.approach_speed
        target = self._anchor + direction * speed * (t - self._since)
        r = state.rotation
        return ref._replace(ee_pos=r.T @ (target - state.position), ee_vel=r.T @ (direction * speed),
                            ee_acc=np.zeros(3))

    def _end_loss(self, t: float) -> None:
        if self.lost_since is not None:
            self.lost_time_s += t - self.lost_since
            self.lost_since = None

    def lost_for(self, t: float) -> float:
        """How long the current contact loss has lasted at ``t`` [s] (0 when in contact or never lost)."""
        return 0.0 if self.lost_since is None else t - self.lost_since

    def approaching_for(self, t: float) -> float:
        """How long the current approach (first touch) has lasted at ``t`` [s] (0 when not approaching)."""
        return t - self._since if self.phase is Phase.APPROACH and self.lost_since is None else 0.0
