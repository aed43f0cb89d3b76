"""``aeroarm bench``: where the time of a closed-loop run goes, measured in one process (docs/simulation.md#bench).

- ``floor_us``: per state of a recorded s2-tracking run, the Pinocchio calls the QP controller needs (CRBA,
  Coriolis matrix, gravity on the floating model; the fixed-base arm's kinematics, Jacobian and drift) plus a
  persistent DAQP update and solve of that step's own QP: what a control step cannot avoid. Median over the
  states.
- ``step_us``: the whole controller step on the same states, in the same order (median, p99);
  ``step_over_floor`` their median ratio.
- ``hqp_step_us``: the ``wbc-hqp`` controller's step (median, p99), stepped in turn with ``wbc-qp`` on each state;
  ``hqp_over_step`` the ratio of their medians.
- ``rtf``: real-time factors of the plant alone replaying the recorded commands (``plant_only``) and of the two
  closed loops s2-tracking (truth) and s3-sensing (sensors and estimators), logging on, figures off (median
  over ``repeat``); ``loop_over_plant`` = plant_only / s2_truth.
- ``sensing_us``: sensors and estimators per control step (median over the recorded s2 states, replayed).
- ``qp_iterations_mean`` of the s2 run, and the machine and package versions.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import daqp
import numpy as np
import pinocchio as pin

from aeroarm.control.factory import make_controller
from aeroarm.control.qp import QPProblem, QPSolution, QPSolver, daqp_rows
from aeroarm.control.wbc import WholeBodyController
from aeroarm.conventions import velocity_transform
from aeroarm.errors import SimulationError
from aeroarm.model.dynamics import ControllerModel, pinocchio_configuration
from aeroarm.plant.mujoco_plant import MujocoPlant, warnings_reported
from aeroarm.sim.runner import Setup, build, run
from aeroarm.sim.scenario import Scenario, load_scenario
from aeroarm.sim.sensing import SensingLoop
from aeroarm.state import RobotState
from aeroarm.versions import package_versions

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class _RecordingSolver:
    """The controller's solver, keeping the last problem it was given (for the floor's DAQP part)."""

    def __init__(self, solver: QPSolver) -> None:
        self.solver = solver
        self.name = solver.name
        self.problems: list[QPProblem] = []

    def solve(self, problem: QPProblem) -> QPSolution:
        self.problems.append(problem)
        return self.solver.solve(problem)


def _states(a: Mapping[str, np.ndarray]) -> list[RobotState]:
    """The true states of a run's log, one per control step."""
    return [RobotState(p, r, nu, q) for p, r, nu, q in zip(a["base_position"], a["rotation"], a["nu"], a["q"])]


def _pinocchio_us(model: ControllerModel, state: RobotState) -> float:
    """The Pinocchio calls of one control step, on arguments converted beforehand [us]."""
    q_pin = pinocchio_configuration(state)
    v_pin = velocity_transform(state.rotation, model.n_joints).T @ state.nu
    zeros = np.zeros(model.n_joints)
    start = time.perf_counter()
    pin.crba(model.model, model.data, q_pin)
    pin.computeCoriolisMatrix(model.model, model.data, q_pin, v_pin)
    pin.computeGeneralizedGravity(model.model, model.data, q_pin)
    pin.forwardKinematics(model.arm, model.arm_data, state.q, state.dq, zeros)
    pin.updateFramePlacement(model.arm, model.arm_data, model.arm_ee_frame)
    pin.getFrameClassicalAcceleration(model.arm, model.arm_data, model.arm_ee_frame, _LWA)
    pin.computeJointJacobians(model.arm, model.arm_data, state.q)
    pin.getFrameJacobian(model.arm, model.arm_data, model.arm_ee_frame, _LWA)
    return (time.perf_counter() - start) * 1e6


def _daqp_us(problems: list[QPProblem]) -> list[float]:
    """A persistent DAQP workspace updated with each problem and solved [us per problem]."""
    times, solver = [], None
    for problem in problems:
        a, upper, lower, sense = daqp_rows(problem)
        if solver is None:
            solver = daqp.Model()
            solver.setup(problem.hessian, problem.gradient, a, upper, lower, sense)
        start = time.perf_counter()
        solver.update(H=problem.hessian, f=problem.gradient, A=a, bupper=upper, blower=lower, sense=sense)
        solver.solve()
        times.append((time.perf_counter() - start) * 1e6)
    return times


def _controller_times(scenarios: Sequence[Scenario], setup: Setup, columns: Mapping[str, np.ndarray],
                      ) -> tuple[list[np.ndarray], np.ndarray]:
    """(each scenario's controller step [us], floor [us]) on each recorded state: the controllers stepped through
    the states in order, in turn on each state (the machine's drifts hit them alike); the floor is of the first's
    QP."""
    model = ControllerModel(setup.model)
    controllers = [make_controller(scenario.controller, model, scenario.control_period) for scenario in scenarios]
    if not all(isinstance(controller, WholeBodyController) for controller in controllers):
        raise TypeError("bench measures the whole-body QP controllers")
    recording = _RecordingSolver(controllers[0].solver)
    controllers[0].solver = recording
    states = _states(columns)
    reference = setup.reference
    for controller in controllers:
        controller.reset(states[0])
    steps: list[list[float]] = [[] for _ in controllers]
    pinocchio = []
    for k, state in enumerate(states):
        ref = reference.at(k * scenarios[0].control_period)
        for controller, times in zip(controllers, steps):
            start = time.perf_counter()
            controller.step(state, ref)
            times.append((time.perf_counter() - start) * 1e6)
        pinocchio.append(_pinocchio_us(model, state))
    solves = _daqp_us(recording.problems[: len(states)])
    return [np.array(times) for times in steps], np.array(pinocchio) + np.array(solves)


def _plant_replay(setup: Setup, scenario: Scenario, columns: Mapping[str, np.ndarray],
                  sensing: SensingLoop | None) -> float:
    """Wall time [s] of the plant replaying the recorded commands (and, with ``sensing``, the time of its calls
    only)."""
    plant = MujocoPlant(setup.truth, timestep=1.0 / scenario.rates.physics_hz, integrator=scenario.integrator)
    truth = plant.reset(setup.initial, *setup.hover)
    per_tick = scenario.physics_steps_per_tick
    spent = 0.0
    start = time.perf_counter()
    with warnings_reported():
        for k, (thrusts, torques) in enumerate(zip(columns["thrusts"], columns["joint_torques"])):
            if sensing is not None:
                tick = time.perf_counter()
                sensing.imu_tick(plant, truth.robot, k * scenario.control_period)
                sensing.encoder_tick(truth.robot.q)
                sensing.estimate()
                spent += time.perf_counter() - tick
            truth = plant.step(thrusts, torques, per_tick)
    return spent if sensing is not None else time.perf_counter() - start


def _closed_loop_rtf(scenario: Scenario, setup: Setup, repeat: int) -> float:
    """Median real-time factor of ``repeat`` runs with the log streamed to a file (figures off)."""
    factors = []
    with tempfile.TemporaryDirectory() as folder:
        for k in range(repeat):
            start = time.perf_counter()
            log = run(scenario, Path(folder) / f"log{k}.h5", setup=setup)
            factors.append(scenario.duration_s / (time.perf_counter() - start))
            if log.status != "ok":
                raise SimulationError(f"bench: {scenario.name} did not run ok: {log.cause}")
    return float(np.median(factors))


def machine() -> dict:
    return {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "python": platform.python_version(), "packages": package_versions()}


def bench(repeat: int = 3, duration_s: float | None = None) -> dict:
    """Every number of the module docstring (times in us, real-time factors dimensionless); ``duration_s``
    shortens both scenarios (for a quick look; the reference numbers are of the whole 40 s)."""
    overrides = [] if duration_s is None else [f"duration_s={duration_s}"]
    s2 = load_scenario("s2-tracking", overrides)
    s3 = load_scenario("s3-sensing", overrides)
    s2_setup, s3_setup = build(s2), build(s3)
    recorded = run(s2, setup=s2_setup)
    if recorded.status != "ok":
        raise SimulationError(f"bench: s2-tracking did not run ok: {recorded.cause}")
    columns = recorded.columns()
    hqp = load_scenario("s2-tracking", [*overrides, "controller.type=wbc-hqp"])
    (step, hqp_step), floor = _controller_times([s2, hqp], s2_setup, columns)
    plant_only = float(np.median([s2.duration_s / _plant_replay(s2_setup, s2, columns, None) for _ in range(repeat)]))
    sensing = SensingLoop(s3.sensing, s3.seed, s3.control_period)
    sensing_s = _plant_replay(s3_setup, s3, columns, sensing)
    s2_truth = _closed_loop_rtf(s2, s2_setup, repeat)
    s3_sensing = _closed_loop_rtf(s3, s3_setup, repeat)
    return {
        "floor_us": float(np.median(floor)),
        "step_us": {"median": float(np.median(step)), "p99": float(np.percentile(step, 99))},
        "step_over_floor": float(np.median(step) / np.median(floor)),
        "hqp_step_us": {"median": float(np.median(hqp_step)), "p99": float(np.percentile(hqp_step, 99))},
        "hqp_over_step": float(np.median(hqp_step) / np.median(step)),
        "rtf": {"plant_only": plant_only, "s2_truth": s2_truth, "s3_sensing": s3_sensing},
        "loop_over_plant": plant_only / s2_truth,
        "sensing_us": sensing_s / len(columns["time"]) * 1e6,
        "qp_iterations_mean": float(np.mean(columns["qp_iterations"])),
        "states": int(len(columns["time"])),
        "repeat": repeat,
        "machine": machine(),
    }


def table(result: dict) -> str:
    """The bench result as a Markdown table."""
    rtf = result["rtf"]
    rows = [
        ("floor (Pinocchio + DAQP update and solve)", f"{result['floor_us']:.1f} us"),
        ("controller step, median / p99", f"{result['step_us']['median']:.1f} / {result['step_us']['p99']:.1f} us"),
        ("step / floor", f"{result['step_over_floor']:.1f}x"),
        ("wbc-hqp controller step, median / p99",
         f"{result['hqp_step_us']['median']:.1f} / {result['hqp_step_us']['p99']:.1f} us"),
        ("wbc-hqp step / wbc-qp step (medians)", f"{result['hqp_over_step']:.2f}x"),
        ("real-time factor: plant alone (replay)", f"{rtf['plant_only']:.1f}"),
        ("real-time factor: s2-tracking, truth", f"{rtf['s2_truth']:.1f}"),
        ("real-time factor: s3-sensing", f"{rtf['s3_sensing']:.1f}"),
        ("plant alone / s2 loop", f"{result['loop_over_plant']:.1f}x"),
        ("sensors + estimators per control step", f"{result['sensing_us']:.1f} us"),
        ("QP iterations, mean", f"{result['qp_iterations_mean']:.2f}"),
    ]
    m = result["machine"]
    return "\n".join(["| quantity | value |", "|---|---|", *(f"| {a} | {b} |" for a, b in rows), "",
                      f"{m['platform']}, {m['cpus']} CPUs, Python {m['python']}; medians over {result['states']} "
                      f"states, real-time factors the median of {result['repeat']} runs."])
