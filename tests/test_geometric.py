"""The geometric (decoupled) baseline controller: exact hover, signs of its errors, clipping, free fall, and a
closed loop on the MuJoCo plant with the perturbed model (no mocks)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydantic import ValidationError

from aeroarm.control.controller import Command
from aeroarm.control.geometric import GeometricConfig, GeometricController
from aeroarm.conventions import BASE_ANGULAR, E3, GRAVITY, JOINTS, rot_z, wrap_angle, yaw_of
from aeroarm.errors import InputError, SimulationError
from aeroarm.model.hover import static_hover_command
from aeroarm.model.dynamics import ControllerModel
from aeroarm.plant.mujoco_plant import MujocoPlant
from aeroarm.reference.quintic import QuinticTrajectory
from aeroarm.reference.tasks import TaskReference, TaskSample, YawTrajectory
from aeroarm.robot.allocation import Allocation
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.runner import Setup, build
from aeroarm.sim.scenario import Scenario, load_scenario
from aeroarm.state import RobotState

DIAGNOSTICS = {"attitude_error_rad", "collective_thrust_N", "joint_target", "ik_error_m", "clipped_thrust",
               "clipped_joint_torque", "yaw_torque_scale"}


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario("s2-tracking", ["duration_s=20"])


@pytest.fixture(scope="module")
def setup(scenario: Scenario) -> Setup:
    return build(scenario)


def physics_steps(scenario: Scenario) -> int:
    """Physics steps per control period (1000 Hz / 200 Hz: 5)."""
    return int(round(scenario.rates.physics_hz / scenario.rates.control_hz))


def held(state: RobotState, model: ControllerModel, base_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
         yaw_offset: float = 0.0) -> TaskSample:
    """A reference held at ``state`` (end effector where the arm is), moved by the given offsets [m, rad]."""
    ee, _, _ = model.arm_kinematics(state.q, np.zeros(state.n_joints))
    return TaskReference(
        QuinticTrajectory(state.position + np.asarray(base_offset)),
        YawTrajectory(yaw_of(state.rotation) + yaw_offset),
        QuinticTrajectory(ee),
    ).at(0.0)


def first_command(description: RobotDescription, state: RobotState, reference: TaskSample | None = None) -> Command:
    model = ControllerModel(description)
    controller = GeometricController(model, GeometricConfig(), 5e-3)
    controller.reset(state)
    return controller.step(state, held(state, model) if reference is None else reference)


def at_rest(setup: Setup, yaw: float, q: np.ndarray) -> RobotState:
    return RobotState(setup.initial.position, rot_z(yaw), np.zeros(6 + q.size), q)


@pytest.mark.parametrize("yaw, posture", [(0.0, None), (0.7, [0.4, -0.9, 0.3, 1.0, 0.5])])
def test_hover_at_rest_is_the_static_hover_command(setup: Setup, yaw: float, posture: list[float] | None) -> None:
    q = setup.initial.q if posture is None else np.array(posture)
    state = at_rest(setup, yaw, q)
    command = first_command(setup.truth, state)
    thrusts, torques = static_hover_command(ControllerModel(setup.truth), state)
    np.testing.assert_allclose(command.thrusts, thrusts, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(command.joint_torques, torques, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(command.generalised_force, ControllerModel(setup.truth).evaluate(state).gravity,
                               rtol=0.0, atol=1e-9)
    assert set(command.diagnostics) == DIAGNOSTICS
    assert command.diagnostics["attitude_error_rad"] == 0.0
    assert not command.diagnostics["clipped_thrust"] and not command.diagnostics["clipped_joint_torque"]
    np.testing.assert_array_equal(command.diagnostics["joint_target"], q)


def base_torque_change(setup: Setup, **offsets: float | tuple[float, float, float]) -> np.ndarray:
    """Base torque [N m] the rotors apply for an offset reference, less the hover torque G[3:6]."""
    state = setup.initial
    model = ControllerModel(setup.truth)
    command = first_command(setup.truth, state, held(state, model, **offsets))
    assert not command.diagnostics["clipped_thrust"]
    torque = Allocation(setup.truth.airframe).wrench(command.thrusts)[1:4]
    return torque - model.evaluate(state).gravity[BASE_ANGULAR]


def test_a_positive_yaw_reference_gives_a_positive_yaw_torque(setup: Setup) -> None:
    # 0.01 rad: the rotors' yaw authority at hover (c m g = 0.32 N m) saturates the yaw loop beyond ~0.02 rad.
    change = base_torque_change(setup, yaw_offset=0.01)
    assert change[2] > 0.0
    # tau = -k_R e_R with e_R = -sin(0.01) e3 for a pure yaw error, k_R = w_R^2 J.
    inertia = ControllerModel(setup.truth).evaluate(setup.initial).mass[BASE_ANGULAR, BASE_ANGULAR]
    expected = GeometricConfig().base.attitude_frequency**2 * inertia @ (np.sin(0.01) * E3)
    np.testing.assert_allclose(change, expected, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("offset, axis, sign", [((0.1, 0.0, 0.0), 1, 1.0), ((0.0, 0.1, 0.0), 0, -1.0)])
def test_a_lateral_error_tilts_the_base_towards_the_reference(setup: Setup, scenario: Scenario,
                                                             offset: tuple[float, float, float], axis: int,
                                                             sign: float) -> None:
    # +x ahead: rotate about +y (b3 towards +x); +y ahead: rotate about -x (b3 towards +y).
    change = base_torque_change(setup, base_offset=offset)
    assert sign * change[axis] > 0.0
    assert abs(change[1 - axis]) < 0.01 * abs(change[axis])  # coupled only by J_xy (the arm is near planar)
    # On the plant: after 0.3 s the thrust axis leans, and the base moves, towards the reference (measured:
    # 0.023 rad, 0.061 m/s).
    plant = MujocoPlant(setup.truth, timestep=1.0 / scenario.rates.physics_hz, integrator=scenario.integrator)
    model = ControllerModel(setup.truth)
    truth = plant.reset(setup.initial, *setup.hover)
    controller = GeometricController(model, GeometricConfig(), scenario.control_period)
    controller.reset(truth.robot)
    reference = held(setup.initial, model, base_offset=offset)
    for _ in range(60):
        command = controller.step(truth.robot, reference)
        truth = plant.step(command.thrusts, command.joint_torques, physics_steps(scenario))
    direction = np.asarray(offset) / np.linalg.norm(offset)
    assert (truth.robot.rotation @ E3) @ direction > 0.01
    assert truth.robot.linear_velocity @ direction > 0.03


def test_clipping_reports_and_bounds_the_applied_command(setup: Setup) -> None:
    airframe = dataclasses.replace(setup.truth.airframe, thrust_max=3.5)
    joints = tuple(dataclasses.replace(j, effort=0.01) if j.kind != "fixed" else j for j in setup.truth.joints)
    weak = dataclasses.replace(setup.truth, airframe=airframe, joints=joints)
    command = first_command(weak, setup.initial)
    assert command.diagnostics["clipped_thrust"] and command.diagnostics["clipped_joint_torque"]
    assert np.all(command.thrusts <= 3.5) and np.all(command.thrusts >= 0.0)
    np.testing.assert_allclose(command.thrusts, 3.5)  # hover needs ~4.9 N on every rotor
    assert np.all(np.abs(command.joint_torques) <= 0.01)
    np.testing.assert_array_equal(command.generalised_force[JOINTS], command.joint_torques)
    assert command.diagnostics["collective_thrust_N"] == pytest.approx(weak.total_mass * GRAVITY)


def test_free_fall_reference_fails_the_step(setup: Setup) -> None:
    state = setup.initial
    reference = held(state, ControllerModel(setup.truth))._replace(base_acc=-GRAVITY * E3)
    with pytest.raises(SimulationError, match="free fall defines no attitude"):
        first_command(setup.truth, state, reference)


def test_config_is_validated() -> None:
    assert GeometricConfig.model_validate({"type": "geometric"}) == GeometricConfig()
    for bad in ({"base": {"position_frequency": [2.0, -1.0, 3.0]}}, {"arm": {"damping": 0.0}},
                {"arm": {"ik_gain": True}}, {"base": {"unknown": 1.0}}, {"type": "qp"}):
        with pytest.raises(ValidationError):
            GeometricConfig.model_validate(bad)


def test_impossible_ik_gain_and_margin_are_input_errors(robot: RobotDescription) -> None:
    model = ControllerModel(robot)
    with pytest.raises(InputError, match="arm.ik_gain"):
        GeometricController(model, GeometricConfig(arm={"ik_gain": 250.0}), 5e-3)
    with pytest.raises(InputError, match="arm.joint_limit_margin_rad"):
        GeometricController(model, GeometricConfig(arm={"joint_limit_margin_rad": 0.8}), 5e-3)


def test_an_unreachable_target_holds_the_joint_target_inside_the_limits_less_the_margin(
        robot: RobotDescription) -> None:
    # Above the base: beyond reach; the IK presses shoulder, elbow and wrist pitch against their limits.
    model = ControllerModel(robot)
    state = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints),
                       robot.airframe.home_posture)
    reference = TaskReference(QuinticTrajectory(state.position), YawTrajectory(0.0),
                              QuinticTrajectory(np.array([0.0, 0.0, 0.2]))).at(0.0)
    controller = GeometricController(model, GeometricConfig(), 5e-3)
    controller.reset(state)
    margin = GeometricConfig().arm.joint_limit_margin_rad
    for _ in range(600):
        target = controller.step(state, reference).diagnostics["joint_target"]
        assert np.all(target >= robot.q_min + margin) and np.all(target <= robot.q_max - margin)
    at_limit = np.isclose(target, robot.q_max - margin, rtol=0.0, atol=1e-12) | np.isclose(
        target, robot.q_min + margin, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(at_limit, [False, True, True, False, True])


@pytest.fixture(scope="module")
def flight(scenario: Scenario, setup: Setup) -> dict[str, np.ndarray]:
    """20 s of S2 on the true plant, controlled on the perturbed model (arm links 10 % light)."""
    plant = MujocoPlant(setup.truth, timestep=1.0 / scenario.rates.physics_hz, integrator=scenario.integrator)
    truth = plant.reset(setup.initial, *setup.hover)
    controller = GeometricController(ControllerModel(setup.model), GeometricConfig(), scenario.control_period)
    controller.reset(truth.robot)
    n_steps = int(round(scenario.duration_s * scenario.rates.control_hz))
    rows: dict[str, list] = {"t": [], "base": [], "ee": [], "yaw": [], "thrusts": [], "keys": []}
    for k in range(n_steps + 1):
        t = k * scenario.control_period
        reference = setup.reference.at(t)
        command = controller.step(truth.robot, reference)
        rows["t"].append(t)
        rows["base"].append(truth.robot.position - reference.base_pos)
        rows["ee"].append(truth.ee_position_base - reference.ee_pos)
        rows["yaw"].append(float(wrap_angle(reference.yaw - yaw_of(truth.robot.rotation))))
        rows["thrusts"].append(command.thrusts)
        rows["keys"].append(set(command.diagnostics) == DIAGNOSTICS)
        truth = plant.step(command.thrusts, command.joint_torques, physics_steps(scenario))
    return {name: np.array(values) for name, values in rows.items()}


@pytest.mark.slow
def test_closed_loop_tracks_s2_on_the_perturbed_model(flight: dict[str, np.ndarray], setup: Setup) -> None:
    base, ee, yaw, t = flight["base"], flight["ee"], flight["yaw"], flight["t"]
    assert np.all(np.isfinite(base)) and np.all(np.isfinite(ee)) and np.all(flight["keys"])
    airframe = setup.truth.airframe
    assert flight["thrusts"].min() >= airframe.thrust_min and flight["thrusts"].max() <= airframe.thrust_max
    # Measured: base RMSE 29.4 mm (x, y, z 7.8, 5.8, 27.8; x-y 6.9), final 29.2 mm; yaw |error| <= 2.4 mrad.
    assert np.sqrt(np.mean(np.sum(base**2, axis=1))) < 0.035
    assert np.sqrt(np.mean(base[:, 0:2] ** 2)) < 0.012
    assert np.linalg.norm(base[-1]) < 0.035
    assert np.abs(yaw).max() < 0.006
    # Without an integral, z settles where k_z e_z makes up the model's missing arm weight (measured -28.6 mm,
    # predicted -28.4 mm).
    missing_weight = (setup.truth.total_mass - setup.model.total_mass) * GRAVITY
    k_z = setup.model.total_mass * GeometricConfig().base.position_frequency[2] ** 2
    assert base[-1, 2] == pytest.approx(-missing_weight / k_z, rel=0.05)
    # The end effector moves 93 mm (t = 10..13 s) and then stays within 31.7 mm (measured), mostly the offset
    # of the arm's own 10 % mass error against K_p = 49 /s^2.
    after = t >= 14.0
    assert np.linalg.norm(ee[after], axis=1).max() < 0.04


@pytest.mark.slow
def test_a_fast_yaw_step_gives_way_on_yaw_and_keeps_roll_and_pitch() -> None:
    """1 rad of yaw in 0.5 s asks for more yaw torque than the rotors add at hover (~0.3 N m): the yaw torque is
    scaled down (yaw_torque_scale < 1) rather than every rotor clipped, so the vehicle stays level and converges
    (with plain clipping it flips within 0.6 s)."""
    from aeroarm.sim.runner import run

    scenario = load_scenario("s1-setpoint", ["controller.type=geometric", "duration_s=6",
                                             "reference.yaw.segments=[{target: 1.0, t_start: 0.5, t_end: 1.0}]"])
    log = run(scenario)
    a = log.arrays
    assert log.status == "ok", log.cause
    assert a["yaw_torque_scale"].min() < 0.5  # yaw gave way
    tilt = np.arccos(np.clip(a["rotation"][:, 2, 2], -1.0, 1.0))
    assert tilt.max() < 0.2  # rad: level through the turn
    yaw_error = np.abs(wrap_angle(a["ref_yaw"] - np.arctan2(a["rotation"][:, 1, 0], a["rotation"][:, 0, 0])))
    assert yaw_error[-1] < 1e-3
    airframe = build(scenario).truth.airframe
    assert a["thrusts"].min() >= airframe.thrust_min and a["thrusts"].max() <= airframe.thrust_max
