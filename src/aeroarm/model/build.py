"""Build Pinocchio models from a :class:`RobotDescription` (possibly perturbed).

The floating model has a free-flyer root joint at the base link frame (the quadrotor CoM); the fixed model is
the arm alone with the base link as the universe, used for the end-effector task in the base frame.
Fixed URDF joints are merged into their parent joint's body (as Pinocchio's URDF parser does) and kept as
frames; every link is a BODY frame with its own name.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aeroarm.robot.description import Joint, RobotDescription


def _joint_model(joint: Joint) -> pin.JointModel:
    axis = joint.axis
    for index, model in enumerate((pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)):
        unit = np.zeros(3)
        unit[index] = 1.0
        if np.allclose(axis, unit, atol=1e-14):
            return model()
    return pin.JointModelRevoluteUnaligned(axis)


def _inertia(description: RobotDescription, link_name: str) -> pin.Inertia | None:
    inertial = description.link(link_name).inertial
    if inertial is None:
        return None
    return pin.Inertia(inertial.mass, np.asarray(inertial.com), np.asarray(inertial.inertia))


def build_pinocchio_model(description: RobotDescription, floating: bool) -> pin.Model:
    """A Pinocchio model of ``description``; ``floating`` adds the free-flyer root joint."""
    model = pin.Model()
    model.name = description.name
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0]))
    # Per link: (parent joint id, link placement in that joint's frame, link's frame id).
    where: dict[str, tuple[int, pin.SE3, int]] = {}
    base = description.base_link
    if floating:
        base_joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
        inertia = _inertia(description, base)
        model.appendBodyToJoint(base_joint, inertia, pin.SE3.Identity())
        where[base] = (base_joint, pin.SE3.Identity(), model.addBodyFrame(base, base_joint, pin.SE3.Identity(), 0))
    else:
        where[base] = (0, pin.SE3.Identity(), model.addFrame(pin.Frame(base, 0, 0, pin.SE3.Identity(), pin.FrameType.BODY)))

    for joint in description.joints:
        parent_joint, parent_placement, parent_frame = where[joint.parent]
        placement = parent_placement * pin.SE3(joint.origin_rotation, joint.origin_xyz)
        inertia = _inertia(description, joint.child)
        if joint.kind == "fixed":
            frame = model.addFrame(
                pin.Frame(joint.name, parent_joint, parent_frame, placement, pin.FrameType.FIXED_JOINT)
            )
            if inertia is not None:
                model.appendBodyToJoint(parent_joint, inertia, placement)
            where[joint.child] = (parent_joint, placement, model.addBodyFrame(joint.child, parent_joint, placement, frame))
            continue
        joint_id = model.addJoint(
            parent_joint,
            _joint_model(joint),
            placement,
            joint.name,
            np.array([joint.effort]),
            np.array([joint.velocity]),
            np.array([joint.lower]),
            np.array([joint.upper]),
        )
        frame = model.addFrame(pin.Frame(joint.name, joint_id, parent_frame, pin.SE3.Identity(), pin.FrameType.JOINT))
        model.appendBodyToJoint(joint_id, inertia, pin.SE3.Identity())
        where[joint.child] = (joint_id, pin.SE3.Identity(), model.addBodyFrame(joint.child, joint_id, pin.SE3.Identity(), frame))
    return model
