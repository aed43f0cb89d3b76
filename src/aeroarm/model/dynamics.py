"""The controller's model: M, C, G and the task kinematics, all in the paper's nu (docs/model.md).

Pinocchio's free-flyer velocity is v_pin = T^T nu with T = blkdiag(R, I3, I_n). Then
M' = T M_pin T^T, C' = T C_pin T^T + T M_pin Tdot^T, G' = T g_pin (docs/model.md#velocity-transform), and C'
satisfies M'dot = C' + C'^T. The constant Pinocchio models live in :class:`ControllerModel`; each call to
:meth:`ControllerModel.evaluate` fills the model's own working data and returns a fresh :class:`ModelTerms`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from aeroarm.conventions import (
    Matrix,
    Vector,
    matrix_to_quat_wxyz,
    velocity_transform,
    velocity_transform_rate,
)
from aeroarm.model.build import build_pinocchio_model
from aeroarm.robot.description import RobotDescription
from aeroarm.state import RobotState

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class ModelTerms(NamedTuple):
    """Model quantities at one state, in the paper's nu (paper eqs. gauss_dynamics and the task rows).

    mass (M), coriolis (C with Mdot = C + C^T), gravity (G): generalised forces [world force; body torque;
    joint torques]. ee_position_base p_E^B [m], ee_jacobian_base J_E^B (3 x n) and ee_drift_base
    Jdot_E^B qdot [m/s^2] are in the base frame.
    """

    mass: Matrix
    coriolis: Matrix
    gravity: Vector
    ee_position_base: Vector
    ee_jacobian_base: Matrix
    ee_drift_base: Vector


def pinocchio_configuration(state: RobotState) -> Vector:
    """q_pin = [p_B; quaternion x-y-z-w; q]."""
    quat = matrix_to_quat_wxyz(state.rotation)
    q_pin = np.empty(7 + state.q.size)
    q_pin[0:3] = state.position
    q_pin[3:6] = quat[1:]
    q_pin[6] = quat[0]
    q_pin[7:] = state.q
    return q_pin


class ControllerModel:
    """Pinocchio models (floating robot and fixed-base arm) of one description, plus working data."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.model = build_pinocchio_model(description, floating=True)
        self.arm = build_pinocchio_model(description, floating=False)
        self.data = self.model.createData()
        self.arm_data = self.arm.createData()
        self.n_joints = description.n_joints
        self.nv = 6 + self.n_joints
        self.ee_frame = self.model.getFrameId(description.end_effector)
        self.arm_ee_frame = self.arm.getFrameId(description.end_effector)
        self._transform = velocity_transform(np.eye(3), self.n_joints)
        self._transform_rate = velocity_transform_rate(np.eye(3), np.zeros(3), self.n_joints)
        lower = np.tril_indices(self.nv, -1)  # flat indices of the lower triangle and of its mirror
        self._lower = np.ravel_multi_index(lower, (self.nv, self.nv))
        self._mirror = np.ravel_multi_index(lower[::-1], (self.nv, self.nv))
        self._zero_joints = np.zeros(self.n_joints)

    def evaluate(self, state: RobotState) -> ModelTerms:
        """M, C, G and end-effector terms at ``state`` (paper eqs. gauss_dynamics, composite_terms)."""
        q_pin = pinocchio_configuration(state)
        t = velocity_transform(state.rotation, self.n_joints, out=self._transform)
        v_pin = t.T @ state.nu
        m_pin = pin.crba(self.model, self.data, q_pin).copy()
        flat = m_pin.ravel()
        flat[self._lower] = flat[self._mirror]  # CRBA fills the upper triangle only
        c_pin = pin.computeCoriolisMatrix(self.model, self.data, q_pin, v_pin)
        g_pin = pin.computeGeneralizedGravity(self.model, self.data, q_pin)
        tdot = velocity_transform_rate(state.rotation, state.angular_velocity, self.n_joints, out=self._transform_rate)
        t_m = t @ m_pin
        mass = t_m @ t.T
        coriolis = t @ c_pin @ t.T + t_m @ tdot.T
        gravity = t @ g_pin
        p_e, j_e, drift_e = self.arm_kinematics(state.q, state.dq)
        return ModelTerms(
            mass=mass,
            coriolis=coriolis,
            gravity=gravity,
            ee_position_base=p_e,
            ee_jacobian_base=j_e,
            ee_drift_base=drift_e,
        )

    def arm_kinematics(self, q: Vector, dq: Vector) -> tuple[Vector, Matrix, Vector]:
        """p_E^B [m], J_E^B (3 x n) and Jdot_E^B qdot [m/s^2], base frame, from the fixed-base arm model."""
        pin.forwardKinematics(self.arm, self.arm_data, q, dq, self._zero_joints)
        position = pin.updateFramePlacement(self.arm, self.arm_data, self.arm_ee_frame).translation.copy()
        drift = pin.getFrameClassicalAcceleration(self.arm, self.arm_data, self.arm_ee_frame, _LWA).linear.copy()
        pin.computeJointJacobians(self.arm, self.arm_data, q)
        jacobian = pin.getFrameJacobian(self.arm, self.arm_data, self.arm_ee_frame, _LWA)[0:3].reshape(3, self.n_joints)
        return position, jacobian, drift

    def ee_world(self, state: RobotState) -> tuple[Vector, Matrix]:
        """End-effector position [m] in the world and its Jacobian (3 x (6+n)) with respect to nu."""
        q_pin = pinocchio_configuration(state)
        pin.computeJointJacobians(self.model, self.data, q_pin)
        pin.updateFramePlacement(self.model, self.data, self.ee_frame)
        j_pin = pin.getFrameJacobian(self.model, self.data, self.ee_frame, _LWA)[0:3]
        t = velocity_transform(state.rotation, self.n_joints)
        return self.data.oMf[self.ee_frame].translation.copy(), j_pin @ t.T

    def inverse_dynamics(self, state: RobotState, nu_dot: Vector) -> Vector:
        """u = M' nu_dot + C' nu + G' by one RNEA call: u = T rnea(q, T^T nu, T^T nu_dot + Tdot^T nu)."""
        q_pin = pinocchio_configuration(state)
        t = velocity_transform(state.rotation, self.n_joints)
        tdot = velocity_transform_rate(state.rotation, state.angular_velocity, self.n_joints)
        a_pin = t.T @ nu_dot + tdot.T @ state.nu
        return t @ pin.rnea(self.model, self.data, q_pin, t.T @ state.nu, a_pin)
