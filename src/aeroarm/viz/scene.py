"""What a replay shows: the plant's MuJoCo model with geometry to see, the camera, and the markers drawn over it.

The model is the plant's own (:func:`~aeroarm.plant.mujoco_plant.build_spec`: same bodies, joints and frames) with
visual-only geoms added — a body and arms to the rotors, rotor discs, a capsule along each arm link to its child
joint, the end effector, a floor and a light — so any robot description is drawn from its kinematics, no meshes
needed. Markers are per-frame geoms added to the scene after ``update_scene``: the base and end-effector
references with trails, each rotor's thrust as an arrow (red when at a bound), and the disturbance forces on the
base and the end effector. World frame ENU, SI units.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, NamedTuple

import mujoco
import numpy as np

from aeroarm.conventions import Vector, constant
from aeroarm.plant.mujoco_plant import build_spec
from aeroarm.robot.description import RobotDescription
from aeroarm.world.surfaces import Surface

Camera = Literal["follow", "fixed", "end-effector"]
CAMERAS: tuple[str, ...] = ("follow", "fixed", "end-effector")
VISUAL_GROUP = 0
ROBOT_RGBA = (0.25, 0.27, 0.32, 1.0)
ROTOR_RGBA = (0.55, 0.6, 0.68, 0.45)
LINK_RGBA = (0.85, 0.55, 0.1, 1.0)
BASE_REFERENCE_RGBA = constant(np.array([0.1, 0.45, 0.95, 0.6], dtype=np.float32))
EE_REFERENCE_RGBA = constant(np.array([0.1, 0.8, 0.3, 0.7], dtype=np.float32))
THRUST_RGBA = constant(np.array([0.2, 0.75, 0.95, 0.9], dtype=np.float32))
SATURATED_RGBA = constant(np.array([0.95, 0.1, 0.1, 1.0], dtype=np.float32))
FORCE_RGBA = constant(np.array([0.85, 0.2, 0.85, 0.9], dtype=np.float32))
THRUST_M_PER_N = 0.03
"""Thrust arrow length per newton [m/N]."""
FORCE_M_PER_N = 0.2
"""Disturbance force arrow length per newton [m/N], up to FORCE_MAX_M."""
FORCE_MAX_M = 0.6
TRAIL_S = 2.0
"""How far back the trails reach [s]."""
TRAIL_POINTS = 40


def visual_model(robot: RobotDescription, surfaces: Sequence[Surface] = ()) -> mujoco.MjModel:
    """The plant's model of ``robot`` and its ``surfaces`` with visual geoms, a floor and a light; geoms collide
    with nothing and add no mass (the spec takes inertias as given); the collision shapes stay hidden (group 3).
    The plant's payload body is left out: it has no joint, so the replayed qpos is the same without it."""
    spec = build_spec(robot, timestep=1e-3, integrator="rk4", surfaces=surfaces)
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1920, 1080
    spec.visual.quality.shadowsize = 1024
    spec.visual.quality.offsamples = 0  # multisampling doubles the time of a software (llvmpipe) frame
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.62, 0.76, 0.9], rgb2=[0.95, 0.97, 1.0], width=256, height=1536)
    texture = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                               builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.82, 0.84, 0.86],
                               rgb2=[0.74, 0.76, 0.79], width=512, height=512)
    floor = spec.add_material(name="floor", texrepeat=[2, 2], reflectance=0.0)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05], material="floor",
                            contype=0, conaffinity=0)
    spec.worldbody.add_light(pos=[0.0, 0.0, 6.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             castshadow=1, diffuse=[0.7, 0.7, 0.7], ambient=[0.35, 0.35, 0.35])

    def geom(body: mujoco.MjsBody, kind: mujoco.mjtGeom, rgba: tuple, **fields) -> None:
        body.add_geom(type=kind, rgba=list(rgba), contype=0, conaffinity=0, group=VISUAL_GROUP, mass=0.0, **fields)

    base = spec.body(robot.base_link)
    rotors = np.array([rotor.position for rotor in robot.airframe.rotors])
    span = float(np.max(np.linalg.norm(rotors[:, :2], axis=1)))
    geom(base, mujoco.mjtGeom.mjGEOM_BOX, ROBOT_RGBA, size=[0.25 * span, 0.25 * span, 0.03])
    for position in rotors:
        geom(base, mujoco.mjtGeom.mjGEOM_CAPSULE, ROBOT_RGBA, fromto=[0.0, 0.0, 0.0, *position], size=[0.012, 0, 0])
        geom(base, mujoco.mjtGeom.mjGEOM_CYLINDER, ROTOR_RGBA, pos=list(position + [0.0, 0.0, 0.02]),
             size=[0.55 * span, 0.004, 0])
    children = {joint.parent: [] for joint in robot.joints}
    for joint in robot.joints:
        children[joint.parent].append(np.asarray(joint.origin_xyz, dtype=float))
    for link in robot.links:
        if link.name == robot.base_link:
            continue
        body = spec.body(link.name)
        for offset in children.get(link.name, []):
            if np.linalg.norm(offset) > 1e-4:
                geom(body, mujoco.mjtGeom.mjGEOM_CAPSULE, LINK_RGBA, fromto=[0.0, 0.0, 0.0, *offset], size=[0.012, 0, 0])
        geom(body, mujoco.mjtGeom.mjGEOM_SPHERE, LINK_RGBA, size=[0.018, 0, 0])
    geom(spec.body(robot.end_effector), mujoco.mjtGeom.mjGEOM_SPHERE, ROBOT_RGBA, size=[0.022, 0, 0])
    return spec.compile()


class Frame(NamedTuple):
    """What one video frame shows of a run, world frame [m, N]."""

    base_position: Vector
    ee_position: Vector
    base_reference: Vector
    ee_reference: Vector
    base_trail: np.ndarray
    """(K, 3) past base positions, oldest first."""
    ee_trail: np.ndarray
    rotor_positions: np.ndarray
    """(n_rotors, 3) rotor centres."""
    thrust_axis: Vector
    """The base z axis (every rotor thrusts along it)."""
    thrusts: Vector
    saturated: np.ndarray
    """(n_rotors,) whether each rotor's command is at a bound."""
    force_base: Vector
    force_ee: Vector


class CameraPose(NamedTuple):
    """A free camera: the point it looks at [m, world], distance [m], azimuth and elevation [deg] (MuJoCo's)."""

    lookat: Vector
    distance: float
    azimuth: float
    elevation: float


def camera_pose(kind: Camera, frame: Frame, extent: tuple[Vector, Vector]) -> CameraPose:
    """The camera of a frame: ``fixed`` frames the whole run (``extent``: the lowest and highest corner of every
    base and end-effector position), ``follow`` keeps the base centred, ``end-effector`` looks closely at it.
    The azimuth looks along +y, so that world x runs left to right in the image."""
    if kind == "fixed":
        low, high = extent
        size = float(np.max(high - low))
        return CameraPose(0.5 * (low + high), max(2.0, 1.1 * size + 1.2), 90.0, -20.0)
    if kind == "follow":
        return CameraPose(frame.base_position, 2.2, 90.0, -20.0)
    return CameraPose(frame.ee_position, 0.8, 120.0, -15.0)


def apply_camera(camera: mujoco.MjvCamera, pose: CameraPose) -> None:
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = pose.lookat
    camera.distance, camera.azimuth, camera.elevation = pose.distance, pose.azimuth, pose.elevation


def add_markers(scene: mujoco.MjvScene, frame: Frame) -> None:
    """Append the frame's markers to ``scene`` (after ``update_scene``), as many as it has room for."""
    arrow, line = mujoco.mjtGeom.mjGEOM_ARROW, mujoco.mjtGeom.mjGEOM_LINE
    _sphere(scene, frame.base_reference, 0.045, BASE_REFERENCE_RGBA)
    _sphere(scene, frame.ee_reference, 0.025, EE_REFERENCE_RGBA)
    for trail, rgba in ((frame.base_trail, BASE_REFERENCE_RGBA), (frame.ee_trail, EE_REFERENCE_RGBA)):
        for start, end in zip(trail[:-1], trail[1:]):
            _connector(scene, line, 2.0, start, end, rgba)
    for position, thrust, saturated in zip(frame.rotor_positions, frame.thrusts, frame.saturated):
        end = position + THRUST_M_PER_N * max(float(thrust), 0.0) * frame.thrust_axis
        _connector(scene, arrow, 0.012, position, end, SATURATED_RGBA if saturated else THRUST_RGBA)
    for origin, force in ((frame.base_position, frame.force_base), (frame.ee_position, frame.force_ee)):
        magnitude = float(np.linalg.norm(force))
        if magnitude > 1e-3:  # an arrow pointing at where the force acts, along it
            length = min(FORCE_M_PER_N * magnitude, FORCE_MAX_M)
            _connector(scene, arrow, 0.015, origin - length * np.asarray(force) / magnitude, origin, FORCE_RGBA)


def _next_geom(scene: mujoco.MjvScene) -> mujoco.MjvGeom | None:
    if scene.ngeom >= scene.maxgeom:
        return None
    scene.ngeom += 1
    return scene.geoms[scene.ngeom - 1]


def _sphere(scene: mujoco.MjvScene, position: Vector, radius: float, rgba: np.ndarray) -> None:
    geom = _next_geom(scene)
    if geom is not None:
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_SPHERE, np.array([radius, 0.0, 0.0]), np.asarray(position),
                            np.eye(3).ravel(), rgba)


def _connector(scene: mujoco.MjvScene, kind: mujoco.mjtGeom, width: float, start: Vector, end: Vector,
               rgba: np.ndarray) -> None:
    if np.linalg.norm(np.asarray(end) - np.asarray(start)) < 1e-6:
        return
    geom = _next_geom(scene)
    if geom is not None:
        mujoco.mjv_initGeom(geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
        mujoco.mjv_connector(geom, kind, width, np.asarray(start, dtype=float), np.asarray(end, dtype=float))
