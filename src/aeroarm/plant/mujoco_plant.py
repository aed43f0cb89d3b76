"""The MuJoCo plant: the "true" robot the simulation integrates, built from a :class:`RobotDescription`.

Free joint at the base link frame (the quadrotor CoM). MuJoCo's free-joint velocity is
[pdot_B (world); omega_B (body)], the paper's nu, so no conversion is needed. One thrust actuator per rotor
(force along the rotor's z axis plus its reaction torque -s_i c F_i about z, optional first-order lag), one
torque motor per joint limited to the URDF effort, joint range stops and plant-only viscous damping. Without
surfaces contacts are disabled (free flight); with them the robot gets its collision shapes (a tool-tip sphere,
the base box, the rotor discs, link capsules: ``airframe.collision``) that touch the surfaces and nothing else, and
the first contact of a shape other than the tool with a surface is recorded (:meth:`MujocoPlant.strike`). Step
1 ms with RK4 (justified by tests/test_plant.py).

MuJoCo's own handling of an unstable state (print a warning, append it to ``MUJOCO_LOG.TXT`` in the current
folder, reset the state and go on) is switched off: its auto-reset is disabled, its warning printer silenced for the duration of a run
(:func:`warnings_reported`), and :meth:`MujocoPlant.instability` reports the warning counters instead, so the runner
can stop the run.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np

from aeroarm.conventions import (
    GRAVITY,
    Matrix,
    Vector,
    matrix_to_quat_wxyz,
    quat_wxyz_to_matrix,
    rpy_to_matrix,
)
from aeroarm.errors import InputError
from aeroarm.robot.description import RobotDescription
from aeroarm.state import RobotState
from aeroarm.world.surfaces import Surface

INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
EE_SITE = "end_effector"
PAYLOAD_BODY = "payload"
TOOL_GEOM = "tool"
TOOL_BODY = "tool"
FT_SITE = "wrist_ft"
SURFACE_PREFIX = "surface:"
CONTACT_BIT = 1
"""A robot shape has it as contype, a surface as conaffinity: robot shapes touch surfaces, never each other."""


@dataclass(frozen=True)
class PlantState:
    """Ground truth: the robot state plus the end-effector pose (world) and simulation time [s]."""

    time: float
    robot: RobotState
    ee_position: Vector
    ee_rotation: Matrix
    ee_position_base: Vector
    """p_E^B = R^T (p_E - p_B) [m], base frame."""


def _fullinertia(tensor: Matrix) -> list[float]:
    return [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]


def build_spec(description: RobotDescription, timestep: float, integrator: str, payload: bool = False,
               surfaces: Sequence[Surface] = ()) -> mujoco.MjSpec:
    """An MjSpec of the robot (radians, explicit inertias, no contacts); ``payload`` adds a massless body
    welded to the end-effector link (:data:`PAYLOAD_BODY`) whose mass a grasp sets during the run; ``surfaces``
    adds them to the world and the robot's collision shapes (massless), and turns contacts on."""
    spec = mujoco.MjSpec()
    spec.modelname = description.name
    spec.compiler.degree = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = timestep
    spec.option.integrator = INTEGRATORS[integrator]
    spec.option.gravity = [0.0, 0.0, -GRAVITY]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_AUTORESET

    bodies: dict[str, mujoco.MjsBody] = {}

    def add_body(parent: mujoco.MjsBody, name: str, pos: Vector, rotation: Matrix) -> mujoco.MjsBody:
        body = parent.add_body(name=name, pos=list(pos), quat=list(matrix_to_quat_wxyz(rotation)))
        inertial = description.link(name).inertial
        if inertial is None:
            body.mass = 0.0
            body.inertia = [0.0, 0.0, 0.0]
        else:
            body.mass = inertial.mass
            body.ipos = list(inertial.com)
            body.fullinertia = _fullinertia(inertial.inertia)
            body.explicitinertial = True
        bodies[name] = body
        return body

    base = add_body(spec.worldbody, description.base_link, np.zeros(3), np.eye(3))
    base.add_freejoint(name="base")
    for i, rotor in enumerate(description.airframe.rotors):
        base.add_site(name=f"rotor{i + 1}", pos=list(rotor.position), size=[0.1, 0.005, 0.0],
                      type=mujoco.mjtGeom.mjGEOM_CYLINDER)
    for joint in description.joints:
        body = add_body(bodies[joint.parent], joint.child, joint.origin_xyz, joint.origin_rotation)
        if joint.kind == "fixed":
            continue
        index = description.joint_names.index(joint.name)
        limited = bool(np.isfinite(joint.lower) and np.isfinite(joint.upper))
        body.add_joint(
            name=joint.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=list(joint.axis),
            range=[joint.lower, joint.upper] if limited else [0.0, 0.0],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE if limited else mujoco.mjtLimited.mjLIMITED_FALSE,
            damping=float(description.airframe.joint_damping[index]),
        )
    bodies[description.end_effector].add_site(name=EE_SITE)
    if surfaces:
        spec.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        # MuJoCo's friction is a soft constraint: under a steady tangential load a stuck tool creeps (s11's tool 34 mm
        # up the wall in 12 s at 0.1-0.3 N with the defaults; elliptic cones with impratio 10 / 30 / 100: 5.0 / 1.7 /
        # 1.6 mm), docs/disturbances.md#surfaces.
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = FRICTION_IMPRATIO
        _add_collision_shapes(description, bodies)
        for k, surface in enumerate(surfaces):
            _add_surface(spec.worldbody, k, surface)
        for kind in (mujoco.mjtSensor.mjSENS_FORCE, mujoco.mjtSensor.mjSENS_TORQUE):
            spec.add_sensor(type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname=FT_SITE)
    if payload:
        held = bodies[description.end_effector].add_body(name=PAYLOAD_BODY)
        held.mass, held.inertia, held.explicitinertial = 0.0, [0.0, 0.0, 0.0], True

    airframe = description.airframe
    lag = airframe.motor_time_constant
    for i, rotor in enumerate(airframe.rotors):
        actuator = spec.add_actuator(
            name=f"rotor{i + 1}",
            trntype=mujoco.mjtTrn.mjTRN_SITE,
            target=f"rotor{i + 1}",
            gear=[0.0, 0.0, 1.0, 0.0, 0.0, -rotor.spin * airframe.yaw_moment_coefficient],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            ctrlrange=[airframe.thrust_min, airframe.thrust_max],
        )
        if lag is not None:
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            actuator.dynprm[0] = lag
            actuator.actlimited = mujoco.mjtLimited.mjLIMITED_FALSE
    for joint in description.actuated_joints:
        spec.add_actuator(
            name=f"motor_{joint.name}",
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            target=joint.name,
            gear=[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            ctrlrange=[-joint.effort, joint.effort],
        )
    return spec


def _shape(body: mujoco.MjsBody, name: str, kind: mujoco.mjtGeom, size: Sequence[float], **placement) -> None:
    """A massless robot collision shape: touches surfaces only, no friction of its own (the surface's applies)."""
    body.add_geom(name=name, type=kind, size=list(size), contype=CONTACT_BIT, conaffinity=0, condim=3,
                  friction=[0.0, 0.0, 0.0], mass=0.0, group=3, rgba=[0.8, 0.8, 0.8, 0.3], **placement)


FRICTION_IMPRATIO: float = 30.0
"""MuJoCo's ratio of the frictional to the normal constraint impedance with surfaces (MuJoCo's default: 1)."""


def _add_collision_shapes(description: RobotDescription, bodies: dict[str, mujoco.MjsBody]) -> None:
    """The tool-tip sphere at the end-effector point, the base box, a disc per rotor and a capsule along each arm
    link from its joint to the next (``airframe.collision``); the link that carries the end effector ends its
    capsule ``link_radius + 2 tool_radius`` short of the tip, so that a tool pressed straight on a surface touches it
    alone."""
    shapes = description.airframe.collision
    base = bodies[description.base_link]
    _shape(base, "base", mujoco.mjtGeom.mjGEOM_BOX, shapes.base_half_size)
    for i, rotor in enumerate(description.airframe.rotors):
        _shape(base, f"rotor{i + 1}", mujoco.mjtGeom.mjGEOM_CYLINDER, [shapes.rotor_radius, 0.005],
               pos=list(rotor.position))
    for joint in description.joints:
        end = np.asarray(joint.origin_xyz, dtype=float)
        if joint.child == description.end_effector:  # the last link stops short of the tip: the tool touches first
            end = end * max(0.0, 1.0 - (shapes.link_radius + 2.0 * shapes.tool_radius) / max(np.linalg.norm(end), 1e-9))
        if joint.parent != description.base_link and np.linalg.norm(end) > 1e-6:
            _shape(bodies[joint.parent], f"link:{joint.parent}", mujoco.mjtGeom.mjGEOM_CAPSULE, [shapes.link_radius],
                   fromto=[0.0, 0.0, 0.0, *end])
    tool = bodies[description.end_effector].add_body(name=TOOL_BODY)  # massless, welded: the wrist sensor's child
    tool.mass, tool.inertia, tool.explicitinertial = 0.0, [0.0, 0.0, 0.0], True
    _shape(tool, TOOL_GEOM, mujoco.mjtGeom.mjGEOM_SPHERE, [shapes.tool_radius])
    tool.add_site(name=FT_SITE)


def _label(shape: str) -> str:
    """A collision shape's name as a status says it: "rotor 2", "arm link link3", "the base"."""
    if shape.startswith("rotor"):
        return f"rotor {shape.removeprefix('rotor')}"
    if shape.startswith("link:"):
        return f"arm link {shape.removeprefix('link:')}"
    return f"the {shape}"


def _add_surface(world: mujoco.MjsBody, k: int, surface: Surface) -> None:
    """Surface ``k`` as a static geom of the world body."""
    kind = mujoco.mjtGeom.mjGEOM_PLANE if surface.type == "plane" else mujoco.mjtGeom.mjGEOM_BOX
    world.add_geom(name=f"{SURFACE_PREFIX}{k}", type=kind, size=list(surface.size), pos=list(surface.position),
                   quat=list(matrix_to_quat_wxyz(rpy_to_matrix(surface.rpy))), contype=0, conaffinity=CONTACT_BIT,
                   condim=3, friction=[surface.friction, 0.005, 0.0001], solref=list(surface.solref),
                   solimp=list(surface.solimp), rgba=[0.55, 0.6, 0.65, 1.0])


def _compile(spec: mujoco.MjSpec, description: RobotDescription) -> mujoco.MjModel:
    """The compiled model; an :class:`InputError` naming the robot when MuJoCo refuses it or warns about it
    (e.g. a mass or inertia too small to simulate, an inertia matrix too close to singular)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = spec.compile()
        except ValueError as exc:
            raise InputError(f"{description.source or description.name}: MuJoCo cannot simulate this robot: "
                             f"{' '.join(str(exc).split())}") from exc
    if caught:
        raise InputError(f"{description.source or description.name}: MuJoCo warns about this robot: "
                         f"{' '.join(str(caught[0].message).split())}")
    return model


def _ignore_warning(message: str) -> None:
    """MuJoCo's warning printer, replaced: the warning counters in MjData say the same (see the module doc)."""


@contextmanager
def warnings_reported() -> Iterator[None]:
    """MuJoCo's process-wide warning printer replaced by :func:`_ignore_warning` inside the block (a run: its
    warnings are reported through :meth:`MujocoPlant.instability`, never printed or written to a log file), and
    the caller's printer back afterwards."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_ignore_warning)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)


class MujocoPlant:
    """Steps the true robot: rotor thrusts [N] + joint torques [N m] in, :class:`PlantState` out."""

    def __init__(self, description: RobotDescription, timestep: float = 1e-3, integrator: str = "rk4",
                 payload: bool = False, surfaces: Sequence[Surface] = ()) -> None:
        self.description = description
        self.spec = build_spec(description, timestep, integrator, payload, surfaces)
        self.model = _compile(self.spec, description)
        order = tuple(self.model.joint(i).name for i in range(1, self.model.njnt))
        if order != description.joint_names:  # q must mean the same joints here and in the controller's model
            raise RuntimeError(f"MuJoCo orders the joints {order}, the description {description.joint_names}")
        self.data = mujoco.MjData(self.model)
        self.n_rotors = len(description.airframe.rotors)
        self.n_joints = description.n_joints
        self.timestep = timestep
        self._ee_site = self.model.site(EE_SITE).id
        self._body_ids = {self.model.body(i).name: i for i in range(self.model.nbody)}
        self._payload_body = self._body_ids[PAYLOAD_BODY] if payload else None
        geoms = [self.model.geom(i).name for i in range(self.model.ngeom)]
        self._surface_geoms = {i: int(name.removeprefix(SURFACE_PREFIX)) for i, name in enumerate(geoms)
                               if name.startswith(SURFACE_PREFIX)}
        self._geom_names = geoms
        self._strike: str | None = None

    def reset(self, state: RobotState, thrusts: Vector | None = None, joint_torques: Vector | None = None) -> PlantState:
        """Set the state and time 0. ``thrusts`` [N] / ``joint_torques`` [N m], if given, are the command held
        before t = 0 (the rotor-lag states start at those thrusts); otherwise zero."""
        mujoco.mj_resetData(self.model, self.data)
        self._strike = None
        self.set_state(state)
        if thrusts is not None:
            self.data.ctrl[: self.n_rotors] = thrusts
            if self.model.na:
                self.data.act[:] = thrusts
        if joint_torques is not None:
            self.data.ctrl[self.n_rotors :] = joint_torques
        mujoco.mj_forward(self.model, self.data)
        return self.observe()

    def set_state(self, state: RobotState) -> None:
        self.data.qpos[0:3] = state.position
        self.data.qpos[3:7] = matrix_to_quat_wxyz(state.rotation)
        self.data.qpos[7:] = state.q
        self.data.qvel[:] = state.nu

    def step(self, thrusts: Vector, joint_torques: Vector, n_steps: int = 1,
             before_step: Callable[[MujocoPlant], None] | None = None) -> PlantState:
        """Hold the command for ``n_steps`` physics steps (zero-order hold) and return the new state;
        ``before_step(plant)``, if given, runs before each physics step (the world's disturbances)."""
        self.data.ctrl[: self.n_rotors] = thrusts
        self.data.ctrl[self.n_rotors :] = joint_torques
        for _ in range(n_steps):
            if before_step is not None:
                before_step(self)
            mujoco.mj_step(self.model, self.data)
            if self.data.ncon and self._strike is None:
                touching = self.touching()
                self._strike = None if touching is None else f"t = {self.data.time:.3f} s: {touching[0]} struck " \
                                                              f"surfaces.{touching[1]}"
        return self.observe()

    def touching(self) -> tuple[str, int] | None:
        """(shape, surface index) of the first contact of a robot shape other than the tool with a surface at the
        current state (as of the last step or reset), or None."""
        for contact in self.data.contact[: self.data.ncon]:
            pair = (int(contact.geom1), int(contact.geom2))
            surface = next((g for g in pair if g in self._surface_geoms), None)
            shape = next((g for g in pair if g not in self._surface_geoms), None)
            if surface is not None and shape is not None and self._geom_names[shape] != TOOL_GEOM:
                return _label(self._geom_names[shape]), self._surface_geoms[surface]
        return None

    def tool_wrench(self) -> Vector:
        """[force (N); torque (N m)] the world applies to the tool, at the tool tip's centre, in the end-effector
        frame: the wrist force/torque sensor's true reading (MuJoCo's force and torque sensors between the
        massless tool and the end-effector link read the link's action on the tool: the opposite). Zeros without
        surfaces (no sensor)."""
        if self.model.nsensordata < 6:
            return np.zeros(6)
        return -self.data.sensordata[:6].copy()

    @property
    def strike(self) -> str | None:
        """The first contact since the last reset of a robot shape other than the tool with a surface (a rotor
        strike, the base or an arm link), with its time; None if there was none."""
        return self._strike

    def set_rotor_efficiencies(self, efficiencies: Vector) -> None:
        """Rotor i delivers ``efficiencies[i]`` times its command (thrust and reaction torque): the actuator gain."""
        self.model.actuator_gainprm[: self.n_rotors, 0] = efficiencies

    def set_payload(self, mass: float, offset: Vector, inertia: Vector) -> None:
        """The payload body's mass [kg], centre of mass [m] and principal moments [kg m^2] (end-effector link
        frame); mass 0 releases it. Needs a plant built with ``payload=True``."""
        if self._payload_body is None:
            raise RuntimeError("this plant was built without a payload body")
        self.model.body_mass[self._payload_body] = mass
        self.model.body_ipos[self._payload_body] = offset
        self.model.body_inertia[self._payload_body] = inertia

    def link_velocity(self, body: str) -> Vector:
        """Linear velocity [m/s, world] of the centre of mass of link ``body`` (where xfrc_applied acts)."""
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, self._body_ids[body],
                                 velocity, 0)
        return velocity[3:6]

    def body_id(self, name: str) -> int:
        return self._body_ids[name]

    def point_to_com(self, body: str, point_world: Vector, force_world: Vector) -> Vector:
        """The torque [N m, world] that moves a force applied at ``point_world`` to the CoM of ``body``."""
        return np.cross(point_world - self.data.xipos[self._body_ids[body]], force_world)

    @property
    def ee_point(self) -> Vector:
        """The end-effector point [m, world]."""
        return self.data.site_xpos[self._ee_site]

    def instability(self) -> str | None:
        """MuJoCo's first warning since the last reset (e.g. "Nan, Inf or huge value in QACC at DOF 3"), or None."""
        counts = self.data.warning.number
        if not counts.any():
            return None
        warning = int(np.flatnonzero(counts)[0])
        return mujoco.mju_warningText(warning, int(self.data.warning.lastinfo[warning]))

    def observe(self) -> PlantState:
        d = self.data
        robot = RobotState(
            position=d.qpos[0:3].copy(),
            rotation=quat_wxyz_to_matrix(d.qpos[3:7]),
            nu=d.qvel.copy(),
            q=d.qpos[7:].copy(),
        )
        ee_position = d.site_xpos[self._ee_site].copy()
        return PlantState(
            time=float(d.time),
            robot=robot,
            ee_position=ee_position,
            ee_rotation=d.site_xmat[self._ee_site].reshape(3, 3).copy(),
            ee_position_base=robot.rotation.T @ (ee_position - robot.position),
        )

    def base_acceleration(self) -> tuple[Vector, Vector]:
        """Acceleration of the base origin [m/s^2, world] and angular acceleration [rad/s^2, base frame] at the
        current state under the held command (``mj_forward``; the state does not change)."""
        mujoco.mj_forward(self.model, self.data)
        return self.data.qacc[0:3].copy(), self.data.qacc[3:6].copy()

    def apply_external_wrench(self, body: str, force_world: Vector, torque_world: Vector) -> None:
        """Persistent external wrench [N, N m] (world frame) at the CoM of ``body`` until changed."""
        self.data.xfrc_applied[self._body_ids[body]] = np.concatenate([force_world, torque_world])

    def clear_external_wrenches(self) -> None:
        self.data.xfrc_applied[:] = 0.0

    @property
    def rotor_thrusts(self) -> Vector:
        """Thrusts [N] the rotors actually produce (after the lag, if any)."""
        return self.data.actuator_force[: self.n_rotors].copy()

    def mass_matrix(self) -> Matrix:
        """MuJoCo's joint-space inertia at the current state (nu coordinates)."""
        m = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, m)
        return m

    def bias_force(self) -> Vector:
        """C nu + G of the plant at the current state (MuJoCo's qfrc_bias)."""
        return self.data.qfrc_bias.copy()

    def ee_jacobian(self) -> Matrix:
        """Translational Jacobian (3 x nv, world) of the end-effector site with respect to nu."""
        jacp = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jacp, None, self._ee_site)
        return jacp

    def energy(self) -> float:
        """Kinetic + potential energy [J] (MuJoCo's energy computation)."""
        mujoco.mj_energyPos(self.model, self.data)
        mujoco.mj_energyVel(self.model, self.data)
        return float(self.data.energy[0] + self.data.energy[1])
