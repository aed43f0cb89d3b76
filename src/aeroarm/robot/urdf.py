"""A small, strict URDF reader: rigid bodies, revolute/continuous/fixed joints, limits.

Geometry (visual/collision) is ignored: aeroarm simulates free flight without contacts.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from aeroarm.conventions import rpy_to_matrix
from aeroarm.errors import InputError
from aeroarm.robot.description import Inertial, Joint, Link
from aeroarm.schema import MAX_MAGNITUDE


def _floats(text: str | None, count: int, where: str) -> np.ndarray:
    try:
        values = np.array((text or "").split(), dtype=float) if text else np.zeros(count)
    except ValueError:
        values = np.zeros(0)
    if values.shape != (count,) or not np.all(np.isfinite(values)) or np.any(np.abs(values) > MAX_MAGNITUDE):
        raise InputError(f"{where}: expected {count} finite numbers of magnitude at most {MAX_MAGNITUDE:.0e}, "
                         f"got {text!r}")
    return values


def _origin(element: ET.Element | None, where: str) -> tuple[np.ndarray, np.ndarray]:
    if element is None:
        return np.zeros(3), np.eye(3)
    xyz = _floats(element.get("xyz"), 3, f"{where}/origin xyz")
    rpy = _floats(element.get("rpy"), 3, f"{where}/origin rpy")
    return xyz, rpy_to_matrix(rpy)


def _attribute(element: ET.Element, name: str, where: str, default: float | None = None) -> float:
    text = element.get(name)
    if text is None:
        if default is None:
            raise InputError(f"{where}: missing attribute '{name}'")
        return default
    try:
        value = float(text)
    except ValueError as exc:
        raise InputError(f"{where}: attribute '{name}' must be a number, got {text!r}") from exc
    if not np.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise InputError(f"{where}: attribute '{name}' must be a finite number of magnitude at most "
                         f"{MAX_MAGNITUDE:.0e}, got {text!r}")
    return value


def _inertial(element: ET.Element | None, where: str) -> Inertial | None:
    if element is None:
        return None
    xyz, rot = _origin(element.find("origin"), where)
    mass_el = element.find("mass")
    inertia_el = element.find("inertia")
    if mass_el is None or inertia_el is None:
        raise InputError(f"{where}: <inertial> needs <mass> and <inertia>")
    mass = _attribute(mass_el, "value", f"{where}/mass")
    names = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    ixx, iyy, izz, ixy, ixz, iyz = (_attribute(inertia_el, n, f"{where}/inertia", 0.0) for n in names)
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if mass <= 0.0:
        raise InputError(f"{where}/mass: must be positive, got {mass}")
    # URDF gives the tensor in the inertial frame; store it in link axes.
    tensor = rot @ tensor @ rot.T
    moments = np.linalg.eigvalsh(tensor)
    if moments[0] <= 0.0:
        raise InputError(f"{where}/inertia: must be positive definite (principal moments {moments})")
    if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9):
        raise InputError(f"{where}/inertia: principal moments {moments} violate the triangle inequality")
    return Inertial(mass=mass, com=xyz, inertia=tensor)


def _joint(element: ET.Element, where: str) -> Joint:
    name = element.get("name") or ""
    kind = element.get("type") or ""
    here = f"{where}: joint '{name}'"
    if kind not in ("revolute", "continuous", "fixed"):
        raise InputError(f"{here}: type '{kind}' is not supported (revolute, continuous or fixed)")
    parent = element.find("parent")
    child = element.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise InputError(f"{here}: needs <parent link=...> and <child link=...>")
    xyz, rot = _origin(element.find("origin"), here)
    axis_el = element.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, f"{here}/axis")
    norm = float(np.linalg.norm(axis))
    if kind != "fixed" and norm < 1e-9:
        raise InputError(f"{here}/axis: must be non-zero")
    axis = axis / norm if norm > 0 else axis
    lower, upper, effort, velocity = -np.inf, np.inf, np.inf, np.inf
    limit = element.find("limit")
    if kind == "revolute":
        if limit is None:
            raise InputError(f"{here}: a revolute joint needs <limit lower upper effort velocity>")
        lower = _attribute(limit, "lower", f"{here}/limit", 0.0)
        upper = _attribute(limit, "upper", f"{here}/limit", 0.0)
        if not lower < upper:
            raise InputError(f"{here}/limit: lower ({lower}) must be below upper ({upper})")
    if kind != "fixed" and limit is not None:
        effort = _attribute(limit, "effort", f"{here}/limit")
        velocity = _attribute(limit, "velocity", f"{here}/limit", np.inf)
        if effort <= 0.0:
            raise InputError(f"{here}/limit effort: must be positive, got {effort}")
        if velocity <= 0.0:
            raise InputError(f"{here}/limit velocity: must be positive, got {velocity}")
    if kind != "fixed" and not np.isfinite(effort):
        raise InputError(f"{here}/limit effort: a torque limit is required for every actuated joint")
    return Joint(
        name=name,
        kind="fixed" if kind == "fixed" else "revolute",
        parent=parent.get("link", ""),
        child=child.get("link", ""),
        origin_xyz=xyz,
        origin_rotation=rot,
        axis=axis,
        lower=lower,
        upper=upper,
        effort=effort,
        velocity=velocity,
    )


def read_urdf(path: Path, base_link: str) -> tuple[str, tuple[Link, ...], tuple[Joint, ...]]:
    """Parse ``path`` into (robot name, links, joints depth-first from ``base_link``, children in document order)."""
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputError(f"{path}: not valid XML ({exc})") from exc
    if root.tag != "robot":
        raise InputError(f"{path}: root element must be <robot>, got <{root.tag}>")
    where = str(path)
    links: dict[str, Link] = {}
    for el in root.findall("link"):
        name = el.get("name", "")
        if not name or name in links:
            raise InputError(f"{where}: link name {name!r} is empty or used twice")
        links[name] = Link(name, _inertial(el.find("inertial"), f"{where}: link '{name}'"))
    joints = [_joint(el, where) for el in root.findall("joint")]
    if base_link not in links:
        raise InputError(f"{where}: base_link '{base_link}' is not a link of this URDF")
    children: dict[str, list[Joint]] = {}
    parent_joint: dict[str, str] = {}
    joint_names: set[str] = set()
    for joint in joints:
        if not joint.name or joint.name in joint_names:
            raise InputError(f"{where}: joint name {joint.name!r} is empty or used twice")
        joint_names.add(joint.name)
        for end in (joint.parent, joint.child):
            if end not in links:
                raise InputError(f"{where}: joint '{joint.name}' refers to unknown link '{end}'")
        if joint.child in parent_joint:  # a second parent: not a tree (a kinematic loop or a duplicate)
            raise InputError(f"{where}: link '{joint.child}' is the child of two joints ('{parent_joint[joint.child]}' "
                             f"and '{joint.name}'); the URDF must be a tree (no kinematic loops)")
        parent_joint[joint.child] = joint.name
        children.setdefault(joint.parent, []).append(joint)
    if any(j.child == base_link for j in joints):
        raise InputError(f"{where}: base_link '{base_link}' must be the root of the kinematic tree")
    base = links[base_link]
    if base.inertial is None:
        raise InputError(f"{where}: base link '{base_link}' needs an <inertial>")
    if np.linalg.norm(base.inertial.com) > 1e-12:
        raise InputError(
            f"{where}: base link '{base_link}' inertial origin must be at the link origin "
            "(the base frame is the quadrotor's centre of mass)"
        )
    # Depth first, children in document order: the order MuJoCo numbers the bodies of the same tree, so that q
    # means the same joints in the plant and in the model.
    ordered: list[Joint] = []
    stack = list(reversed(children.get(base_link, [])))
    while stack:
        joint = stack.pop()
        ordered.append(joint)
        stack.extend(reversed(children.get(joint.child, [])))
    reached = {base_link} | {j.child for j in ordered}
    if reached != set(links):
        missing = sorted(set(links) - reached)
        raise InputError(f"{where}: links {missing} are not connected to base_link '{base_link}'")
    link_order = [base_link] + [j.child for j in ordered]
    for joint in ordered:
        if joint.kind != "fixed" and links[joint.child].inertial is None:
            raise InputError(f"{where}: link '{joint.child}' moves with joint '{joint.name}' but has no <inertial>")
    return root.get("name", path.stem), tuple(links[n] for n in link_order), tuple(ordered)
