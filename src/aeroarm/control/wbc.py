"""The paper's whole-body controller (Section 3): outer-loop tasks -> QP -> inverse dynamics + integral -> allocation.

Per control step: model terms at the (true or estimated) state; the integral term L s; the task objectives
and the limit rows, all built on the same h = C nu + G + L s the applied command uses
(docs/controller.md#rows-and-command-are-consistent); the QP for nu_dot_r; u = M nu_dot_r + h; rotor thrusts
F = Ξ⁻¹ P_B u and joint torques S_M u.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroarm.control.config import ControllerConfig
from aeroarm.control.integral import IntegralAction
from aeroarm.control.limits.joint_position import JointPositionLimit
from aeroarm.control.limits.joint_torque import joint_torque_rows
from aeroarm.control.limits.thrust import rotor_thrust_map, thrust_rows
from aeroarm.control.limits.underactuation import underactuation_equality
from aeroarm.control.limits.wrench import AffineForce
from aeroarm.control.qp import QPProblem, QPSolution, make_solver
from aeroarm.control.tasks import (
    TaskRows,
    base_position_task,
    desired_thrust_direction,
    end_effector_task,
    posture_objective,
    regularisation_objective,
    thrust_direction_task,
    yaw_vector_task,
)
from aeroarm.conventions import Vector
from aeroarm.model.dynamics import ControllerModel, ModelTerms
from aeroarm.reference.tasks import TaskSample
from aeroarm.robot.allocation import Allocation
from aeroarm.state import RobotState

FALLBACK_NONE, FALLBACK_NO_JOINT_ROWS, FALLBACK_SAFE = 0, 1, 2


@dataclass(frozen=True)
class Command:
    """One control step's output and diagnostics. Forces in N, torques in N m."""

    thrusts: Vector
    joint_torques: Vector
    generalised_force: Vector
    nu_dot_r: Vector
    tasks: tuple[TaskRows, ...]
    integral_velocity_error: Vector
    integral_saturated: bool
    qp_status: str
    qp_iterations: int
    qp_solve_time_us: float
    row_names: tuple[str, ...]
    """Name of each inequality row of the QP (the limit it belongs to)."""
    active_set: np.ndarray
    """Boolean mask of the rows active at the solution (all False for the safe command)."""
    fallback: int

    def active_count(self, limit: str) -> int:
        """Number of active rows of one limit (``thrust``, ``joint_torque``, ``joint_position``)."""
        return int(sum(a for a, n in zip(self.active_set, self.row_names) if n == limit))


@dataclass(frozen=True)
class StepProblem:
    problem: QPProblem
    terms: ModelTerms
    force: AffineForce
    tasks: tuple[TaskRows, ...]
    integral_velocity_error: Vector


class WholeBodyController:
    """Stateful (the integral's nu_r and the solver workspace); the model is constant."""

    def __init__(self, model: ControllerModel, config: ControllerConfig, dt: float) -> None:
        self.model = model
        self.config = config
        self.dt = dt
        description = model.description
        self.allocation = Allocation(description.airframe)
        self.airframe = description.airframe
        self.torque_max = description.torque_max
        self.solver = make_solver(config.solver)
        limits = config.joint_limits
        self.joint_position = JointPositionLimit(
            description.q_min,
            description.q_max,
            dt,
            limits.braking_acceleration,
            margin=limits.margin_rad,
            barrier_gain=limits.barrier_gain,
        )
        n = description.n_joints
        reg = config.regularisation
        self.reg_weight = np.concatenate(
            [np.full(3, reg.weight_base_position), np.full(3, reg.weight_base_attitude), np.full(n, reg.weight_joints)]
        )
        self.reg_damping = np.concatenate(
            [np.full(3, reg.damping_base_position), np.full(3, reg.damping_base_attitude), np.full(n, reg.damping_joints)]
        )
        self.home = description.airframe.home_posture.copy()
        integral = config.integral_action
        authority = 0.5 * self.airframe.thrust_max * np.abs(self.allocation.matrix).sum(axis=1)
        force_limit = integral.saturation * np.concatenate(
            [np.full(3, authority[0]), authority[1:4], self.torque_max]
        )
        self.integral = IntegralAction(integral.mass_gain, integral.identity_gain, force_limit) if config.integral else None

    def reset(self, state: RobotState) -> None:
        if self.integral is not None:
            self.integral.reset(state.nu)

    def build_problem(self, state: RobotState, ref: TaskSample) -> StepProblem:
        """The QP of one control step, with everything the command needs (integral force evaluated once)."""
        cfg = self.config
        g = cfg.gains
        w = cfg.weights
        terms = self.model.evaluate(state)
        bias = terms.coriolis @ state.nu + terms.gravity
        s = np.zeros_like(state.nu)
        if self.integral is not None:
            s, integral_force = self.integral.force(state.nu, terms.mass, terms.coriolis)
            bias = bias + integral_force
        force = AffineForce(terms.mass, bias, state.rotation)

        base = base_position_task(state, ref, np.array(g.kp_base), np.array(g.kv_base), np.array(w.base))
        direction_d = desired_thrust_direction(base.target, cfg.thrust_direction_min_norm)
        tasks = (
            base,
            yaw_vector_task(state, ref, np.array(g.kp_yaw), np.array(g.kv_yaw), np.array(w.yaw)),
            end_effector_task(state, terms, ref, np.array(g.kp_ee), np.array(g.kv_ee), np.array(w.ee)),
            thrust_direction_task(
                state, direction_d, np.array(g.lambda_p), np.array(g.lambda_v), np.array(w.thrust_direction)
            ),
        )
        objectives = [task.objective() for task in tasks]
        objectives.append(regularisation_objective(state.nu, self.reg_weight, self.reg_damping))
        if cfg.posture.enabled:
            p = cfg.posture
            objectives.append(posture_objective(state.q, state.dq, self.home, p.kp, p.kv, p.weight))
        airframe = self.airframe
        problem = QPProblem.assemble(
            objectives,
            [underactuation_equality(force)],
            [
                ("thrust", *thrust_rows(self.allocation, force, airframe.thrust_min, airframe.thrust_max)),
                ("joint_torque", *joint_torque_rows(force, self.torque_max)),
                ("joint_position", *self.joint_position.rows(state.q, state.dq)),
            ],
        )
        return StepProblem(problem, terms, force, tasks, s)

    def step(self, state: RobotState, ref: TaskSample) -> Command:
        """One control step: solve, apply u = M nu_dot_r + h, allocate, then integrate nu_r."""
        built = self.build_problem(state, ref)
        problem, terms = built.problem, built.terms
        airframe = self.airframe
        thrust_map = rotor_thrust_map(self.allocation, built.force)  # depends on R only
        solution, fallback = self._solve(problem)
        if solution.x is not None:
            nu_dot_r = solution.x
            u = terms.mass @ nu_dot_r + built.force.bias
            thrusts = thrust_map @ u
            torques = u[6:].copy()
            active = problem.active_set(nu_dot_r)
            if fallback == FALLBACK_NO_JOINT_ROWS:  # those rows were not in the problem solved
                active &= np.array([n != "joint_position" for n in problem.ineq_names])
        else:
            # Safe command: nu_dot_r = 0 without the integral (u = C nu + G), clipped to the actuator limits;
            # the integral restarts from the current velocity.
            nu_dot_r = np.zeros_like(state.nu)
            u = terms.coriolis @ state.nu + terms.gravity
            thrusts = np.clip(thrust_map @ u, airframe.thrust_min, airframe.thrust_max)
            torques = np.clip(u[6:], -self.torque_max, self.torque_max)
            wrench = self.allocation.wrench(thrusts)  # what the rotors really apply: [f_z; tau_b]
            u = np.concatenate([wrench[0] * state.rotation[:, 2], wrench[1:4], torques])
            active = np.zeros(len(problem.ineq_names), dtype=bool)
            if self.integral is not None:
                self.integral.reset(state.nu)
        if self.integral is not None:
            self.integral.integrate(nu_dot_r, self.dt)
        return Command(
            thrusts=thrusts,
            joint_torques=torques,
            generalised_force=u,
            nu_dot_r=nu_dot_r,
            tasks=built.tasks,
            integral_velocity_error=built.integral_velocity_error,
            integral_saturated=bool(self.integral is not None and self.integral.saturated),
            qp_status=solution.status,
            qp_iterations=solution.iterations,
            qp_solve_time_us=solution.solve_time_us,
            row_names=problem.ineq_names,
            active_set=active,
            fallback=fallback,
        )

    def _solve(self, problem: QPProblem) -> tuple[QPSolution, int]:
        """The QP; if it fails, without the joint-position rows; if that fails too, no solution (safe command)."""
        solution = self.solver.solve(problem)
        if solution.ok:
            return solution, FALLBACK_NONE
        relaxed = self.solver.solve(problem.without("joint_position"))
        if relaxed.ok:
            return QPSolution(relaxed.x, True, f"{solution.status}; solved without joint_position rows",
                              relaxed.iterations, solution.solve_time_us + relaxed.solve_time_us), FALLBACK_NO_JOINT_ROWS
        return QPSolution(None, False, f"{solution.status}; {relaxed.status}; safe command",
                          0, solution.solve_time_us + relaxed.solve_time_us), FALLBACK_SAFE
