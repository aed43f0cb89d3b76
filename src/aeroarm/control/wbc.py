"""The paper's whole-body controller (Section 3): tasks -> QP under limits -> inverse dynamics + integral ->
allocation, over a list of tasks and a list of limits (:mod:`aeroarm.control.factory` builds them).

Per control step: model terms at the (true or estimated) state; the integral term L s; the generalised force
u = M nu_dot + h with h = C nu + G + L s, which every task and limit sees and the applied command uses
(docs/controller.md#rows-and-command-are-consistent); the objective is the sum of the tasks', the rows are the
limits' stacked; the QP gives nu_dot_r (and, with more than four rotors, lambda along the allocation's null
space); u = M nu_dot_r + h; rotor thrusts F = Ξ⁺ P_B u + N_Ξ lambda and joint torques S_M u. Faults and payloads
known to the controller (:meth:`WholeBodyController.inform`) change the allocation and the model. When the QP is infeasible it is solved again without the relaxable limits, and when that fails too the
safe command (nu_dot_r = 0 without the integral, clipped) is applied.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from aeroarm.control.controller import ActuatorLimits, CLIPPED_COLUMNS, Command, Conditions
from aeroarm.control.hierarchy import CascadeSolver, Level, LevelResult
from aeroarm.control.integral import IntegralAction
from aeroarm.control.contact import ContactSample, tool_jacobian
from aeroarm.control.joint_observer import JointTorqueObserver
from aeroarm.control.limits.limit import Limit
from aeroarm.control.limits.wrench import AffineForce
from aeroarm.control.qp import QPProblem, QPSolution, QPSolver, summed
from aeroarm.control.step_inputs import StepInputs
from aeroarm.control.tasks.rows import Task, TaskObjective
from aeroarm.conventions import JOINTS
from aeroarm.model.dynamics import ControllerModel
from aeroarm.reference.tasks import TaskSample
from aeroarm.state import RobotState

FALLBACK_NONE, FALLBACK_RELAXED, FALLBACK_SAFE = 0, 1, 2


class StepProblem(NamedTuple):
    """One control step's QP with what the command needs: the inputs the tasks and limits saw, and the tasks'
    terms (for their logged errors)."""

    problem: QPProblem
    inputs: StepInputs
    tasks: tuple[TaskObjective, ...]
    integral_velocity_error: np.ndarray


class WholeBodyController:
    """Stateful (the integral's nu_r and the solver workspace); the model, tasks and limits are constant.
    ``clip`` clips the command to ``actuators`` after the QP (the unconstrained ablation); otherwise only the
    safe command is clipped."""

    def __init__(self, name: str, model: ControllerModel, tasks: Sequence[Task], limits: Sequence[Limit],
                 solver: QPSolver, integral: IntegralAction | None, actuators: ActuatorLimits, dt: float,
                 clip: bool = False, priorities: Sequence[Sequence[str]] | None = None,
                 observer: JointTorqueObserver | None = None, level_damping: float = 0.0) -> None:
        self.name = name
        self.model = model
        self.nominal_model = model
        self.nominal_actuators = actuators
        self.tasks = tuple(tasks)
        self.limits = tuple(limits)
        self.solver = solver
        self.integral = integral
        self.actuators = actuators
        self.dt = dt
        self.clip = clip
        self.observer = observer
        self.contact: ContactSample | None = None
        """The contact of the next steps (:meth:`engage`); None in free motion."""
        self._touches = any(limit.name == "contact" for limit in self.limits)
        self.priorities = None if priorities is None else tuple(tuple(level) for level in priorities)
        """The task levels of a strict hierarchy (``wbc-hqp``), strictest first; None: one weighted objective."""
        self.cascade = None if priorities is None else CascadeSolver(solver.name, level_damping)
        names = [task.name for task in self.tasks]
        self._level_tasks = () if priorities is None else \
            tuple(tuple(names.index(name) for name in level) for level in self.priorities)
        self._relaxable = [limit.name for limit in self.limits if limit.relaxable and not limit.equality]
        self._inequalities = [limit.name for limit in self.limits if not limit.equality]
        self._row_names: tuple[str, ...] = ()

    @property
    def attrs(self) -> dict[str, str]:
        """The limit each QP inequality row belongs to, in order (once the first step has built them)."""
        rows = {"qp_active_rows": ",".join(self._row_names)} if self._row_names else {}
        levels = {} if self.priorities is None else {"hqp_levels": ";".join(",".join(level) for level in self.priorities)}
        return {**rows, **levels}

    @property
    def columns(self) -> dict[str, str]:
        """What each key of the diagnostics holds (:class:`~aeroarm.control.controller.Controller`)."""
        return {
            **CLIPPED_COLUMNS,
            "integral_velocity_error": "the integral's velocity error s = nu - nu_r (as nu)",
            "integral_saturated": "whether the integral state is at its bound",
            "qp_iterations": "the QP solver's iterations (its own count)",
            "qp_solve_time_us": "the QP solve's wall time [us]",
            "qp_status": "the QP solver's exit status",
            "qp_ok": "whether the QP was solved without a fallback",
            "qp_fallback": "0: none; 1: joint-position rows relaxed; 2: the safe command",
            "qp_active": "each inequality row active at the solution (rows named by the qp_active_rows attribute)",
            **{f"active_{name}": f"rows of the {name} limit active at the solution" for name in self._inequalities},
            **{f"task_error_{task.name}": f"the {task.name} task's error, reference - actual (its frame and units)"
               for task in self.tasks},
            **({} if self.observer is None else {
                "external_joint_torque": "the joint-torque observer's estimate of the external joint torques [N m]"}),
            **({} if not self._touches else {
                "contact_force_qp": "the contact force the QP planned, f_c: the surface on the tool, world [N] (zero "
                                    "in free motion)"}),
            **({} if self.priorities is None else {
                "hqp_residual": "each priority level's weighted residual norm at the solution (levels: the "
                                "hqp_levels attribute)",
                "hqp_iterations": "each level's QP iterations",
                "hqp_active": "each level's inequality rows active at its solution",
            }),
        }

    def reset(self, state: RobotState) -> None:
        if self.integral is not None:
            self.integral.reset(state.nu)
        if self.observer is not None:
            self.observer.reset()

    def engage(self, contact: ContactSample | None) -> None:
        """The contact the next steps are in (its force target and friction), or None: free motion
        (docs/controller.md#contact)."""
        self.contact = contact

    def inform(self, conditions: Conditions) -> None:
        """Allocate with the known rotor efficiencies; model the known payload."""
        self.actuators = conditions.actuators(self.nominal_actuators)
        self.model = self.nominal_model if conditions.payload is None else \
            ControllerModel(conditions.description(self.nominal_model.description))

    def build_problem(self, state: RobotState, ref: TaskSample) -> StepProblem:
        """The QP of one control step (integral force evaluated once): the sum of the tasks' objectives, the
        limits' rows stacked."""
        terms = self.model.evaluate(state)
        bias = terms.coriolis @ state.nu + terms.gravity
        s = integral_force = np.zeros_like(state.nu)
        tool = None if self.contact is None else tool_jacobian(state, terms)
        if self.integral is not None:
            if tool is not None:  # no integral along the tool's constrained motion
                self.integral.release_along(state.nu, terms.mass, tool[0])
            s, integral_force = self.integral.force(state.nu, terms.mass, terms.coriolis)
            bias = bias + integral_force
        if self.observer is not None:  # bias is this step's own array
            self.observer.update(state.nu, terms)
            bias -= self.observer.generalised_force(terms, state.rotation)
        inputs = StepInputs(state, terms, AffineForce(terms.mass, bias, state.rotation), ref, self.actuators,
                            integral_force, self.contact, tool)
        tasks = tuple(task.objective(inputs) for task in self.tasks)
        problem = QPProblem.assemble(
            [(term.hessian, term.gradient) for term in tasks],
            [limit.rows(inputs) for limit in self.limits if limit.equality],
            [(limit.name, *limit.rows(inputs)) for limit in self.limits if not limit.equality],
        )
        return StepProblem(problem, inputs, tasks, s)

    def step(self, state: RobotState, ref: TaskSample) -> Command:
        """One control step: solve, apply u = M nu_dot_r + h, allocate, then integrate nu_r."""
        built = self.build_problem(state, ref)
        problem, terms, force = built.problem, built.inputs.terms, built.inputs.force
        self._row_names = problem.ineq_names
        solution, fallback, levels = self._solve(problem, built.tasks)
        allocation = self.actuators.allocation
        if solution.x is not None:
            nv = state.nu.size
            nu_dot_r = solution.x[:nv]
            u = terms.mass @ nu_dot_r + force.bias
            if built.inputs.contact is not None:  # the dynamics the rows saw: M nu_dot + h = u + J_c^T f_c
                u = u - built.inputs.tool[0].T @ solution.x[built.inputs.contact_offset:]
            thrusts = built.inputs.thrust_map @ u
            if built.inputs.n_redundant:
                thrusts = thrusts + allocation.null_space @ solution.x[nv:]
            torques = u[JOINTS].copy()
            active = problem.active_set(solution.x)
            if fallback == FALLBACK_RELAXED:  # those rows were not in the problem solved
                active &= np.isin(problem.ineq_names, self._relaxable, invert=True)
            command = (self.actuators.clipped(thrusts, torques, state.rotation) if self.clip else
                       Command(thrusts, torques, u, {"clipped_thrust": False, "clipped_joint_torque": False}))
        else:
            # Safe command: nu_dot_r = 0 without the integral (u = C nu + G), clipped to the actuator limits;
            # the integral restarts from the current velocity.
            nu_dot_r = np.zeros_like(state.nu)
            u = terms.coriolis @ state.nu + terms.gravity
            thrusts = built.inputs.thrust_map @ u
            command = self.actuators.clipped(thrusts, u[JOINTS], state.rotation)
            active = np.zeros(len(problem.ineq_names), dtype=bool)
            if self.integral is not None:
                self.integral.reset(state.nu)
        contact_force = np.zeros(3)
        if solution.x is not None and built.inputs.contact is not None:
            contact_force = solution.x[built.inputs.contact_offset:].copy()
        if self.integral is not None:
            self.integral.integrate(nu_dot_r, self.dt)
        if self.observer is not None:
            self.observer.record(state.nu, terms, command.joint_torques)
        blocks = problem.ineq_blocks
        diagnostics = {
            **command.diagnostics,
            "integral_velocity_error": built.integral_velocity_error,
            "integral_saturated": bool(self.integral is not None and self.integral.saturated),
            "qp_iterations": solution.iterations,
            "qp_solve_time_us": solution.solve_time_us,
            "qp_status": solution.status,
            "qp_ok": fallback == FALLBACK_NONE,
            "qp_fallback": fallback,
            "qp_active": active,
            **{f"active_{name}": int(np.count_nonzero(active[blocks[name]])) if name in blocks else 0
               for name in self._inequalities},
            **{f"task_error_{term.name}": term.error for term in built.tasks if term.error is not None},
            **({} if self.observer is None else {"external_joint_torque": self.observer.estimate.copy()}),
            **({} if not self._touches else {"contact_force_qp": contact_force}),
            **({} if self.priorities is None else _level_diagnostics(levels, len(self.priorities))),
        }
        return Command(command.thrusts, command.joint_torques, command.generalised_force, diagnostics)

    def _solve(self, problem: QPProblem, tasks: Sequence[TaskObjective],
               ) -> tuple[QPSolution, int, tuple[LevelResult, ...]]:
        """The QP (or the hierarchy of its tasks); if it fails, without the relaxable limits' rows; if that fails
        too, no solution (safe command). Also each level's result (a hierarchy's; none otherwise)."""
        solution, levels = self._attempt(problem, tasks)
        if solution.ok or not self._relaxable:
            return (solution, FALLBACK_NONE, levels) if solution.ok else (*self._safe(solution, None), ())
        relaxed, levels = self._attempt(problem.without(self._relaxable), tasks)
        if relaxed.ok:
            return (QPSolution(relaxed.x, True, f"{solution.status}; solved without {', '.join(self._relaxable)} rows",
                               relaxed.iterations, solution.solve_time_us + relaxed.solve_time_us), FALLBACK_RELAXED,
                    levels)
        return (*self._safe(solution, relaxed), ())

    def _attempt(self, problem: QPProblem, tasks: Sequence[TaskObjective]) -> tuple[QPSolution, tuple[LevelResult, ...]]:
        if self.cascade is None:
            return self.solver.solve(problem), ()
        n = problem.hessian.shape[0]
        levels = [Level(names, *summed([(tasks[k].hessian, tasks[k].gradient) for k in indices], n))
                  for names, indices in zip(self.priorities, self._level_tasks)]
        result = self.cascade.solve(problem, levels)
        return result.solution, result.levels

    @staticmethod
    def _safe(solution: QPSolution, relaxed: QPSolution | None) -> tuple[QPSolution, int]:
        tried = [solution] if relaxed is None else [solution, relaxed]
        return QPSolution(None, False, "; ".join(s.status for s in tried) + "; safe command", 0,
                          sum(s.solve_time_us for s in tried)), FALLBACK_SAFE


def _level_diagnostics(levels: Sequence[LevelResult], count: int) -> dict[str, np.ndarray]:
    """The per-level columns of a hierarchy's step (NaN residuals and zeros when it gave the safe command)."""
    if not levels:
        return {"hqp_residual": np.full(count, np.nan), "hqp_iterations": np.zeros(count, dtype=int),
                "hqp_active": np.zeros(count, dtype=int)}
    return {"hqp_residual": np.array([level.residual for level in levels]),
            "hqp_iterations": np.array([level.iterations for level in levels]),
            "hqp_active": np.array([level.active for level in levels])}
