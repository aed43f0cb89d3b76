"""The decoupled baseline: a geometric SE(3) controller flies the base and sees the arm only as a disturbance
(its static load fed forward from the model), while the arm tracks its end-effector reference on its own.

Base (Lee, Leok and McClamroch 2010, "Geometric tracking control of a quadrotor UAV on SE(3)"); positions,
velocities and forces in the world frame [m, m/s, N], Omega and torques in the base frame [rad/s, N m]:

    f_d = -k_x e_x - k_v e_v + m a_d + G[0:3]                  e_x = p - p_d, e_v = pdot - pdot_d
    b3_d = f_d / |f_d|,  b1_c = [cos psi_d, sin psi_d, 0],  b2_d = b3_d x b1_c / |b3_d x b1_c|,
    b1_d = b2_d x b3_d,  R_d = [b1_d b2_d b3_d],  f = f_d . R e3   (collective thrust)
    e_R = vee(R_d^T R - R^T R_d) / 2,  e_Omega = Omega - R^T R_d Omega_d,  Omega_d = [0, 0, psi_d_dot]
    tau = -k_R e_R - k_Omega e_Omega + Omega x J Omega - J S(Omega) R^T R_d Omega_d + G[3:6]

with m = M[0,0] the total mass, J = M[3:6,3:6] the composite inertia about the base origin (base frame) and
G the generalised gravity, all at the current state: G[0:3] balances the whole robot's weight, G[3:6] is the
torque of the arm's centre-of-mass offset. The reference has no jerk, so Omega_d holds only the yaw rate and
Omega_d_dot = 0 (Lee's J R^T R_d Omega_d_dot term vanishes). Gains from natural frequencies w [rad/s] and
damping ratios zeta: k_x = m w_x^2, k_v = 2 zeta_x m w_x per world axis, k_R = w_R^2 J, k_Omega = 2 zeta_R w_R J.
Rotor thrusts F = Ξ⁻¹ [f; tau] with yaw giving way first: the yaw torque is scaled down as far as needed to keep
every rotor in its range (the rotors add only ~0.3 N m of yaw torque at hover, so a yaw step saturates them and
clipping each rotor would take roll and pitch authority away); what is still out of range is clipped.

Arm, in the base frame: the joint target q_r follows the end-effector reference (p_d, v_d) by damped least
squares at q_r, J = J_E^B(q_r) (3 x n),

    qdot_r = J^T (J J^T + lambda^2 I)^-1 (v_d + k_ik (p_d - p_E^B(q_r))),   q_r <- q_r + dt qdot_r,

q_r kept inside the joint limits less a margin (qdot_r is the rate actually taken, qddot_r its change over the
step), then joint-space computed torque on the full model's joint rows, clipped to the torque limits:

    tau_q = M_qq (qddot_r + K_d (qdot_r - qdot) + K_p (q_r - q)) + (C nu + G)_q,   K_p = w^2, K_d = 2 zeta w.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from aeroarm.control.controller import ActuatorLimits, CLIPPED_COLUMNS, Command, Conditions
from aeroarm.control.geometric_config import GeometricConfig
from aeroarm.conventions import BASE_ANGULAR, BASE_LINEAR, JOINTS, E3, Matrix, Vector, vee
from aeroarm.errors import InputError, SimulationError
from aeroarm.model.dynamics import ControllerModel, ModelTerms
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState


def desired_attitude(thrust_direction: Vector, yaw: float) -> Matrix:
    """R_d = [b1_d b2_d b3_d] with b3_d = ``thrust_direction`` (unit, world) and heading ``yaw`` [rad]."""
    b1_c = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    b2_d = np.cross(thrust_direction, b1_c)
    b2_d /= np.linalg.norm(b2_d)
    return np.column_stack([np.cross(b2_d, thrust_direction), b2_d, thrust_direction])


class GeometricController:
    """Stateful only through the arm's joint target q_r and its last rate; gains and limits are constant."""


    def __init__(self, model: ControllerModel, config: GeometricConfig, dt: float) -> None:
        description = model.description
        arm = config.arm
        if arm.ik_gain * dt >= 1.0:
            raise InputError(f"arm.ik_gain: k_ik dt = {arm.ik_gain * dt:.3g} must be below 1 (beyond it the IK "
                             "target overshoots the reference each step)")
        self.q_low = description.q_min + arm.joint_limit_margin_rad
        self.q_high = description.q_max - arm.joint_limit_margin_rad
        if np.any(self.q_low >= self.q_high):
            raise InputError(f"arm.joint_limit_margin_rad: {arm.joint_limit_margin_rad} rad leaves no range "
                             "inside some joint's limits")
        self.name = "geometric" if config == GeometricConfig() else "geometric (modified)"
        self.model = model
        self.config = config
        self.dt = dt
        self.attrs: Mapping[str, str] = {}
        self.columns: Mapping[str, str] = {
            **CLIPPED_COLUMNS,
            "yaw_torque_scale": "the share a of the yaw torque the mixer kept (1: all; yaw gives way first)",
            "attitude_error_rad": "angle of R^T R_d [rad]",
            "collective_thrust_N": "f = f_d . R e3 [N]",
            "joint_target": "the arm's IK joint target q_r [rad]",
            "ik_error_m": "|p_E,d^B - p_E^B(q_r)| [m]",
        }
        self.limits = ActuatorLimits.of(description)
        self.nominal_limits, self.nominal_model = self.limits, model
        self.mass = description.total_mass  # = M[0,0], the same at every state
        w_x, zeta_x = np.array(config.base.position_frequency), np.array(config.base.position_damping)
        self.k_x = self.mass * w_x**2
        self.k_v = 2.0 * zeta_x * self.mass * w_x
        w_r, zeta_r = config.base.attitude_frequency, config.base.attitude_damping
        self.k_r_per_inertia = w_r**2  # k_R = w_R^2 J with the J of each step
        self.k_omega_per_inertia = 2.0 * zeta_r * w_r
        self.k_p = arm.frequency**2
        self.k_d = 2.0 * arm.damping * arm.frequency
        self.q_r = np.zeros(description.n_joints)
        self.dq_r = np.zeros(description.n_joints)

    def inform(self, conditions: Conditions) -> None:
        """Mix with the known rotor efficiencies; model the known payload (the gains stay those of the nominal
        mass)."""
        self.limits = conditions.actuators(self.nominal_limits)
        self.model = self.nominal_model if conditions.payload is None else \
            ControllerModel(conditions.description(self.nominal_model.description))
        self.mass = self.model.description.total_mass

    def reset(self, state: RobotState) -> None:
        """q_r = q (inside the limits less the margin) and qdot_r = 0: the arm starts at rest where it is."""
        self.q_r = np.clip(state.q, self.q_low, self.q_high)
        self.dq_r = np.zeros(state.n_joints)

    def step(self, state: RobotState, reference: TaskSample) -> Command:
        terms = self.model.evaluate(state)
        rotation = state.rotation
        e_x = state.position - reference.base_pos
        e_v = state.linear_velocity - reference.base_vel
        f_d = -self.k_x * e_x - self.k_v * e_v + self.mass * reference.base_acc + terms.gravity[BASE_LINEAR]
        magnitude = float(np.linalg.norm(f_d))
        if magnitude < self.config.thrust_direction_min_norm * self.mass:
            raise SimulationError(f"geometric: desired force |f_d| = {magnitude:.3g} N is below "
                                  f"{self.config.thrust_direction_min_norm} m/s^2 times the mass: free fall "
                                  "defines no attitude")
        r_d = desired_attitude(f_d / magnitude, float(reference.yaw))
        thrust = float(f_d @ rotation @ E3)
        relative = rotation.T @ r_d  # R^T R_d
        inertia = terms.mass[BASE_ANGULAR, BASE_ANGULAR]
        omega = state.angular_velocity
        omega_d = relative @ np.array([0.0, 0.0, float(reference.yaw_rate)])  # R^T R_d Omega_d
        e_r = 0.5 * vee(relative.T - relative)
        e_omega = omega - omega_d
        feedback = -self.k_r_per_inertia * e_r - self.k_omega_per_inertia * e_omega - np.cross(omega, omega_d)
        torque = inertia @ feedback + np.cross(omega, inertia @ omega) + terms.gravity[BASE_ANGULAR]
        thrusts, yaw_scale = self._yaw_last(thrust, torque)
        joint_torques, target, ik_error = self._arm_torques(state, reference, terms)
        diagnostics = {
            "yaw_torque_scale": yaw_scale,
            "attitude_error_rad": float(np.arccos(np.clip(0.5 * (np.trace(relative) - 1.0), -1.0, 1.0))),
            "collective_thrust_N": thrust,
            "joint_target": target,
            "ik_error_m": ik_error,
        }
        return self.limits.clipped(thrusts, joint_torques, rotation, diagnostics)

    def _yaw_last(self, thrust: float, torque: Vector) -> tuple[Vector, float]:
        """Rotor thrusts F = Ξ⁻¹ [f; tau_x; tau_y; a tau_z] [N] with the largest a in [0, 1] that keeps every
        rotor in its range, and a: yaw gives way first when the rotors saturate (as multirotor mixers do), so
        that clipping does not take the roll and pitch torque the attitude needs. a = 0 when thrust, roll and
        pitch alone leave the range (then the command is clipped)."""
        allocation = self.limits.allocation
        without_yaw = allocation.thrusts(np.array([thrust, torque[0], torque[1], 0.0]))
        per_yaw = allocation.inverse[:, 3] * torque[2]
        working = allocation.efficiencies > 0.0  # a known lost rotor's command (~1e-16 N) moves nothing
        without_yaw[~working] = np.clip(without_yaw[~working], self.limits.thrust_min, self.limits.thrust_max)
        per_yaw[~working] = 0.0
        low, high = self.limits.thrust_min - without_yaw, self.limits.thrust_max - without_yaw  # bounds on a per_yaw
        if np.any(low > 0.0) or np.any(high < 0.0):
            return without_yaw, 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            upper = np.where(per_yaw > 0.0, high / per_yaw, np.where(per_yaw < 0.0, low / per_yaw, np.inf))
        scale = float(min(1.0, upper.min()))
        return without_yaw + scale * per_yaw, scale

    def _arm_torques(self, state: RobotState, reference: TaskSample,
                     terms: ModelTerms) -> tuple[Vector, Vector, float]:
        """tau_q [N m] towards this step's target q_r, that q_r [rad] and |p_d - p_E^B(q_r)| [m]; then moves
        q_r on by one step."""
        target = self.q_r
        p_e, jacobian, _ = self.model.arm_kinematics(target, self.dq_r)
        error = reference.ee_pos - p_e
        damped = jacobian @ jacobian.T + self.config.arm.ik_damping**2 * np.eye(3)
        rate = jacobian.T @ np.linalg.solve(damped, reference.ee_vel + self.config.arm.ik_gain * error)
        self.q_r = np.clip(target + self.dt * rate, self.q_low, self.q_high)
        rate = (self.q_r - target) / self.dt  # the rate the limits let q_r take
        acceleration = (rate - self.dq_r) / self.dt
        self.dq_r = rate
        bias = terms.coriolis @ state.nu + terms.gravity
        feedback = acceleration + self.k_d * (rate - state.dq) + self.k_p * (target - state.q)
        return terms.mass[JOINTS, JOINTS] @ feedback + bias[JOINTS], target, float(np.linalg.norm(error))
