"""The paper's controller: applied-command constraints, solvers, saturation, closed loop (issue: controller)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aeroarm.conventions import rot_z, so3_exp
from aeroarm.control.config import ControllerConfig
from aeroarm.control.qp import DaqpSolver, QPProblem, QuadprogSolver
from aeroarm.control.factory import make_controller
from aeroarm.model import ControllerModel
from aeroarm.plant import MujocoPlant
from aeroarm.reference.quintic import QuinticTrajectory
from aeroarm.reference.tasks import TaskReference, YawTrajectory
from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import ReferenceSpec, load_scenario
from aeroarm.state import RobotState

DT = 5e-3


def random_flight_state(robot, rng) -> RobotState:
    low, high = robot.q_min * 0.8, robot.q_max * 0.8
    return RobotState(
        position=rng.uniform(-1, 1, 3) + [0, 0, 1],
        rotation=rot_z(rng.uniform(-np.pi, np.pi)) @ so3_exp(np.r_[rng.normal(0, 0.15, 2), 0.0]),
        nu=np.r_[rng.normal(0, 0.5, 3), rng.normal(0, 0.5, 3), rng.normal(0, 0.5, robot.n_joints)],
        q=rng.uniform(low, high),
    )


def random_reference(robot, rng, ee_home) -> TaskReference:
    """Held set-points near the state: random task errors, hence random Xddot*."""
    return TaskReference(
        QuinticTrajectory(rng.uniform(-1, 1, 3) + [0, 0, 1]),
        YawTrajectory(rng.uniform(-np.pi, np.pi)),
        QuinticTrajectory(ee_home + rng.normal(0, 0.03, 3)),
    )


@pytest.fixture(scope="module")
def ee_home(robot):
    return ControllerModel(robot).arm_kinematics(robot.airframe.home_posture, np.zeros(5))[0]


def test_applied_command_meets_every_limit_on_200_random_states(robot, ee_home) -> None:
    rng = np.random.default_rng(3)
    controller = make_controller(ControllerConfig(), ControllerModel(robot), DT)
    fallbacks = 0
    for _ in range(200):
        state = random_flight_state(robot, rng)
        controller.reset(state)
        command = controller.step(state, random_reference(robot, rng, ee_home).at(0.0))
        body_force = state.rotation.T @ command.generalised_force[0:3]
        assert np.abs(body_force[0:2]).max() <= 1e-8
        assert command.thrusts.min() >= robot.airframe.thrust_min - 1e-6
        assert command.thrusts.max() <= robot.airframe.thrust_max + 1e-6
        assert np.all(np.abs(command.joint_torques) <= robot.torque_max + 1e-6)
        # The rotors realise exactly the commanded thrust and body torque.
        wrench = controller.actuators.allocation.wrench(command.thrusts)
        np.testing.assert_allclose(wrench[0], body_force[2], atol=1e-9)
        np.testing.assert_allclose(wrench[1:4], command.generalised_force[3:6], atol=1e-9)
        fallbacks += command.diagnostics["qp_fallback"] > 0
    assert fallbacks < 20


def test_daqp_and_quadprog_agree(robot, ee_home) -> None:
    rng = np.random.default_rng(4)
    controller = make_controller(ControllerConfig(), ControllerModel(robot), DT)
    daqp, quadprog = DaqpSolver(), QuadprogSolver()
    compared = 0
    for _ in range(50):
        state = random_flight_state(robot, rng)
        controller.reset(state)
        problem = controller.build_problem(state, random_reference(robot, rng, ee_home).at(0.0)).problem
        a, b = daqp.solve(problem), quadprog.solve(problem)
        if a.ok and b.ok:
            np.testing.assert_allclose(a.x, b.x, atol=1e-6, rtol=1e-6)
            compared += 1
    assert compared >= 45


def test_lowered_thrust_limit_becomes_active(robot, ee_home) -> None:
    """F_max = 6 N: the unconstrained optimum violates it, the constrained one meets it with an active row."""
    low = dataclasses.replace(robot, airframe=dataclasses.replace(robot.airframe, thrust_max=6.0))
    controller = make_controller(ControllerConfig(), ControllerModel(low), DT)
    state = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(11), robot.airframe.home_posture)
    reference = TaskReference(QuinticTrajectory([0.5, 0.0, 2.0]), YawTrajectory(0.0), QuinticTrajectory(ee_home))
    controller.reset(state)
    built = controller.build_problem(state, reference.at(0.0))
    thrust_map = controller.actuators.allocation.inverse @ built.inputs.force.thrust_and_torque_map()

    def thrusts(x):
        return thrust_map @ (built.inputs.terms.mass @ x + built.inputs.force.bias)

    free = DaqpSolver().solve(built.problem.without(["thrust"]))
    bounded = DaqpSolver().solve(built.problem)
    assert thrusts(free.x).max() > 6.0 + 1e-3
    assert thrusts(bounded.x).max() <= 6.0 + 1e-6
    names = np.array(built.problem.ineq_names)
    assert "thrust" in names[built.problem.active_set(bounded.x)]


@pytest.mark.slow
def test_stress_lowered_thrust_limit_stays_finite_and_bounded() -> None:
    """F_max = 6.01 N: just above the 6.004 N a rotor needs to hover at S2's first end-effector waypoint
    (pre-flight passes only with health.hover_margin = 0), so the moves saturate rotors (about 200 of 2400 steps).
    Every command finite and within the limits."""
    thrust_max = 6.01
    scenario = load_scenario("s2-tracking", [f"actuators.thrust_range=[0, {thrust_max}]", "health.hover_margin=0",
                                             "duration_s=12"])
    robot = build(scenario).truth
    log = run(scenario)
    metrics = compute_metrics(scenario, robot, log)
    assert log.status in ("ok", "lost"), log.cause
    thrusts, torques = log.arrays["thrusts"], log.arrays["joint_torques"]
    assert np.all(np.isfinite(thrusts)) and np.all(np.isfinite(torques))
    assert thrusts.max() <= thrust_max + 1e-6 and thrusts.min() >= -1e-6
    assert np.all(np.abs(torques) <= robot.torque_max + 1e-6)
    assert metrics["violations"]["thrust"] == 0
    assert log.arrays["active_thrust"].sum() > 0  # the thrust rows really worked
    # The logged active set agrees with the applied commands: rows 0..3 are F_i <= F_max, rows 4..7 F_i >= F_min.
    names = log.attrs["qp_active_rows"].split(",")
    thrust_rows = [i for i, n in enumerate(names) if n == "thrust"]
    active = log.arrays["qp_active"][:, thrust_rows]
    solved = log.arrays["qp_fallback"] == 0
    at_max, at_min = np.isclose(thrusts, thrust_max, atol=1e-6), np.isclose(thrusts, 0.0, atol=1e-6)
    np.testing.assert_array_equal(active[solved, :4], at_max[solved])
    np.testing.assert_array_equal(active[solved, 4:], at_min[solved])


@pytest.mark.slow
def test_nominal_hover_holds_within_a_millimetre() -> None:
    scenario = load_scenario("s1-setpoint", ["reference={}", "duration_s=10", "uncertainty.enabled=false"])
    log = run(scenario)
    assert log.status == "ok"
    a = log.arrays
    assert np.abs(a["ref_base_position"] - a["base_position"]).max() <= 1e-3
    assert np.abs(a["ref_ee_position_base"] - a["ee_position_base"]).max() <= 1e-3


@pytest.mark.slow
def test_paper_uncertainty_integral_removes_the_steady_state_offset() -> None:
    results = {}
    for integral in (True, False):
        scenario = load_scenario("s1-setpoint", [f"controller.integral={str(integral).lower()}"])
        log = run(scenario)
        results[integral] = compute_metrics(scenario, build(scenario).truth, log)
        assert results[integral]["status"] == "ok"
        assert results[integral]["violations"] == {"thrust": 0, "joint_torque": 0, "joint_position": 0}
    with_i, without = results[True], results[False]
    assert with_i["final_base_error_m"] <= 2e-3
    assert with_i["final_ee_error_m"] <= 2e-3
    assert with_i["final_yaw_error_rad"] <= 2e-3
    assert without["final_base_error_m"] >= 5 * max(with_i["final_base_error_m"], 1e-4)
    assert without["final_ee_error_m"] >= 5 * max(with_i["final_ee_error_m"], 1e-4)


def test_passivity_velocity_error_decays_at_the_gain_rate(robot, ee_home) -> None:
    """T5.4: exact model, no damping, s(0) != 0: ||s||_M decays at >= 9.5 1/s."""
    exact = dataclasses.replace(robot, airframe=dataclasses.replace(robot.airframe, joint_damping=np.zeros(5)))
    model = ControllerModel(exact)
    plant = MujocoPlant(exact)
    controller = make_controller(ControllerConfig(), model, DT)
    state = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(11), robot.airframe.home_posture)
    truth = plant.reset(state)
    controller.reset(state)
    controller.integral.reference_velocity = np.r_[0.02, -0.02, 0.03, 0.02, -0.02, 0.01, 0.05, -0.05, 0.04, 0.05, -0.05]
    reference = ReferenceSpec().build(ee_home)
    norms = []
    for k in range(60):
        command = controller.step(truth.robot, reference.at(k * DT))
        s = command.diagnostics["integral_velocity_error"]
        norms.append(np.sqrt(s @ model.evaluate(truth.robot).mass @ s))
        truth = plant.step(command.thrusts, command.joint_torques, 5)
    times = DT * np.arange(len(norms))
    rate = -np.polyfit(times[:40], np.log(norms[:40]), 1)[0]
    assert rate >= 9.5


def test_tuned_profile_sets_defaults_and_explicit_fields_win() -> None:
    from aeroarm.control.config import profile_values

    tuned = profile_values("tuned")
    assert tuned, "the tuned profile must change something"
    config = ControllerConfig(profile="tuned")
    paper = ControllerConfig()
    dumped, paper_dumped = config.model_dump(), paper.model_dump()
    for section, values in tuned.items():
        for key, value in (values.items() if isinstance(values, dict) else [(None, values)]):
            got = dumped[section] if key is None else dumped[section][key]
            assert np.allclose(got, value) and not np.allclose(got, paper_dumped[section] if key is None
                                                              else paper_dumped[section][key])
    overridden = ControllerConfig.model_validate({"profile": "tuned", "gains": {"kp_ee": [1.0, 2.0, 3.0]}})
    assert overridden.gains.kp_ee == (1.0, 2.0, 3.0)
    assert overridden.model_dump()["regularisation"] == dumped["regularisation"]


def test_rotor_lag_beyond_the_delay_margin_is_flagged() -> None:
    """Paper gains with 0.06 s rotor lag oscillate (the QP bounds nu_dot_r, not the real qddot): the run still
    finishes, but the joint-limit overruns are counted on the measured angles and reported as a warning."""
    scenario = load_scenario("s2-tracking", ["actuators.motor_time_constant=0.06", "duration_s=12"])
    truth = build(scenario).truth
    metrics = compute_metrics(scenario, truth, run(scenario))
    assert metrics["violations"]["joint_position"] > 0
    assert any(w.startswith("joint_position limit exceeded") for w in metrics["warnings"])


def test_a_qp_daqp_cannot_set_up_is_a_failed_solve_not_an_exception() -> None:
    """DAQP raises when it cannot factorise the Hessian (here negative definite): the solver reports a failure,
    which the controller turns into its fallbacks, and the next solve starts from a fresh workspace."""
    n = 4
    box = (np.vstack([np.eye(n), -np.eye(n)]), np.ones(2 * n), ("box",) * (2 * n))
    solver = DaqpSolver()
    bad = solver.solve(QPProblem(-np.eye(n), np.ones(n), np.zeros((0, n)), np.zeros(0), *box))
    assert not bad.ok and bad.x is None and bad.status.startswith("daqp: ")
    good = solver.solve(QPProblem(np.eye(n), np.ones(n), np.zeros((0, n)), np.zeros(0), *box))
    assert good.ok and np.allclose(good.x, -np.ones(n))


def test_shortcut_products_give_the_generic_products_numbers_bit_for_bit(robot, ee_home) -> None:
    """The step's shortcuts (docs/simulation.md#bench) give exactly the numbers of the products they replace, on
    random states: a selector task's objective against the weighted least squares of its rows, the thrust map by
    blocks against Ξ⁻¹ P_B, the thrust-direction and yaw rows against their matrix-product definitions."""
    from aeroarm.conventions import BASE_ANGULAR, E1, E3, skew
    from aeroarm.control.limits.thrust import rotor_thrust_map
    from aeroarm.control.tasks import BasePositionTask, PostureTask, ThrustDirectionTask, YawVectorTask

    rng = np.random.default_rng(12)
    config = ControllerConfig(posture={"enabled": True})
    controller = make_controller(config, ControllerModel(robot), DT)
    for _ in range(50):
        state = random_flight_state(robot, rng)
        controller.reset(state)
        inputs = controller.build_problem(state, random_reference(robot, rng, ee_home).at(0.0)).inputs
        r, omega = state.rotation, state.angular_velocity
        for task in controller.tasks:
            if isinstance(task, (BasePositionTask, PostureTask)):
                shortcut, generic = task.objective(inputs), task.rows(inputs).objective()
                assert np.array_equal(shortcut.hessian, generic.hessian) and np.array_equal(shortcut.gradient,
                                                                                              generic.gradient)
            if isinstance(task, ThrustDirectionTask):
                rows = task.rows(inputs)
                assert np.array_equal(rows.jacobian[:, BASE_ANGULAR], -r @ skew(E3))
                assert np.array_equal(rows.drift, r @ skew(omega) @ skew(omega) @ E3)
            if isinstance(task, YawVectorTask):
                assert np.array_equal(task.rows(inputs).jacobian[:, BASE_ANGULAR], skew(r.T @ E1))
        generic_map = controller.actuators.allocation.inverse @ inputs.force.thrust_and_torque_map()
        assert np.array_equal(rotor_thrust_map(controller.actuators.allocation, inputs.force), generic_map)
