"""The off-nominal world: disturbance entries, what the plant gets, what a controller told of a fault does, and
the per-window metrics. Physics checked against MuJoCo's own quantities and hand calculations."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.control.controller import ActuatorLimits, Conditions
from aeroarm.control.factory import make_controller
from aeroarm.conventions import GRAVITY, JOINTS
from aeroarm.errors import InputError
from aeroarm.model import ControllerModel
from aeroarm.plant import MujocoPlant
from aeroarm.robot.allocation import Allocation
from aeroarm.robot.description import Inertial
from aeroarm.sim.metrics import disturbance_metrics
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario
from aeroarm.sim.sensing import SensingConfig
from aeroarm.state import RobotState
from aeroarm.world.payload import Payload
from aeroarm.world.push import Push
from aeroarm.world.rotor_fault import RotorFault
from aeroarm.world.wind import Wind
from aeroarm.world.world import World

DT = 1e-3


def at_rest(robot) -> RobotState:
    return RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints), robot.airframe.home_posture)


def effects_on(robot, entries, payload: bool = False) -> tuple[World, MujocoPlant]:
    world = World.of(entries, robot, seed=0, dt=DT, duration_s=2.0, altitude_m=1.0, sensing=SensingConfig())
    plant = MujocoPlant(robot, timestep=DT, payload=payload)
    plant.reset(at_rest(robot))
    return world, plant


@pytest.mark.parametrize(("override", "field"), [
    ("disturbances=[{type: hail}]", "disturbances.0.type"),
    ("disturbances=[{type: rotor_fault, rotor: 5, efficiency: 0.5}]", "disturbances.0.rotor"),
    ("disturbances=[{type: rotor_fault, rotor: 1, efficiency: 1.5}]", "disturbances.0.efficiency"),
    ("disturbances=[{type: rotor_fault, rotor: 1, efficiency: 0.5, colour: red}]", "disturbances.0.colour"),
    ("disturbances=[{type: payload, mass: 0.1, t_start: 1}, {type: payload, mass: 0.2, t_start: 2}]",
     "disturbances.1.t_start"),
    ("disturbances=[{type: rotor_fault, rotor: 2, efficiency: 0.5, t_start: 1, t_end: 3},"
     " {type: rotor_fault, rotor: 2, efficiency: 0.2, t_start: 2}]", "disturbances.1.t_start"),
    ("disturbances=[{type: push, force: [1, 0, 0], t_start: 2, t_end: 1}]", "disturbances.0"),
    ("disturbances=[{type: push, force: [1, 0, 0], t_start: 50}]", "disturbances.0.t_start"),
    ("disturbances=[{type: gnss_outage, t_start: 1, t_end: 2}]", "disturbances.0.type"),
])
def test_bad_entries_name_the_entry_and_field(override: str, field: str) -> None:
    with pytest.raises(InputError) as error:
        build(load_scenario("s1-setpoint", ["duration_s=10", override]))
    message = str(error.value)
    assert f"{field}:" in message and "\n" not in message, message


def test_faults_of_different_rotors_and_pushes_may_overlap() -> None:
    build(load_scenario("s1-setpoint", ["duration_s=10", "disturbances=[{type: rotor_fault, rotor: 1, efficiency: 0.9},"
                                        " {type: rotor_fault, rotor: 2, efficiency: 0.9}, {type: push, t_start: 1},"
                                        " {type: push, t_start: 1, target: end_effector}]"]))


def test_rotor_efficiency_scales_thrust_and_reaction_torque(robot) -> None:
    """A rotor at k delivers k times its command: MuJoCo's generalised actuator force on the base equals the
    allocation of the delivered thrusts, k_i F_i."""
    effects, plant = effects_on(robot, [RotorFault(rotor=2, efficiency=0.4, t_start=0.0)])
    effects.act(plant)
    command = np.array([5.0, 6.0, 7.0, 8.0])
    plant.data.ctrl[:4] = command
    plant.data.ctrl[4:] = 0.0
    plant.base_acceleration()  # mj_forward
    delivered = command * np.array([1.0, 0.4, 1.0, 1.0])
    assert np.allclose(plant.rotor_thrusts, delivered, atol=1e-12)
    wrench = Allocation(robot.airframe).wrench(delivered)  # [f_z; tau_b]
    actuation = plant.data.qfrc_actuator
    assert np.allclose(actuation[0:3], wrench[0] * np.array([0.0, 0.0, 1.0]), atol=1e-9)
    assert np.allclose(actuation[3:6], wrench[1:4], atol=1e-9)


def test_payload_adds_its_weight_and_release_removes_it(robot) -> None:
    """MuJoCo's gravity force on the base z row is the whole weight: (m + m_payload) g while held, m g after."""
    effects, plant = effects_on(robot, [Payload(mass=0.25, offset=(0.02, 0.0, 0.0), t_start=0.5, t_end=1.0)],
                                payload=True)

    def weight_at(t: float) -> float:
        plant.data.time = t
        effects.act(plant)
        plant.base_acceleration()
        return float(plant.data.qfrc_bias[2])

    assert weight_at(0.2) == pytest.approx(robot.total_mass * GRAVITY, rel=1e-12)
    assert weight_at(0.7) == pytest.approx((robot.total_mass + 0.25) * GRAVITY, rel=1e-12)
    assert weight_at(1.2) == pytest.approx(robot.total_mass * GRAVITY, rel=1e-12)


def test_push_at_the_end_effector_is_its_jacobian_transpose(robot) -> None:
    """A force f at the end-effector point enters the dynamics as J_E^T f (J_E: MuJoCo's site Jacobian)."""
    force = np.array([1.5, -2.0, 0.7])
    effects, plant = effects_on(robot, [Push(target="end_effector", force=tuple(force))])
    effects.act(plant)
    plant.base_acceleration()
    applied = np.zeros(plant.model.nv)
    import mujoco
    for body in range(plant.model.nbody):
        wrench = plant.data.xfrc_applied[body]
        if np.any(wrench):
            mujoco.mj_applyFT(plant.model, plant.data, wrench[0:3], wrench[3:6], plant.data.xipos[body], body, applied)
    assert np.allclose(applied, plant.ee_jacobian().T @ force, atol=1e-12)
    assert np.allclose(effects.columns()["disturbance_force_ee"], force)


def test_mean_wind_drag_on_a_hovering_base_is_half_rho_cda_v_squared(robot) -> None:
    effects, plant = effects_on(robot, [Wind(mean=(5.0, 0.0, 0.0))])
    effects.act(plant)
    drag = robot.airframe.drag
    expected = 0.5 * drag.air_density * drag.base_area_coefficients[0] * 25.0
    base = plant.body_id(robot.base_link)
    assert plant.data.xfrc_applied[base, 0:3] == pytest.approx([expected, 0.0, 0.0], abs=1e-12)
    assert np.allclose(effects.columns()["air_velocity"], [5.0, 0.0, 0.0])


def test_windows_switch_effects_on_and_off_at_their_edges(robot) -> None:
    effects, plant = effects_on(robot, [Push(force=(1.0, 0.0, 0.0), t_start=0.5, t_end=0.6)])
    base = plant.body_id(robot.base_link)
    applied = []
    for step in range(450, 650):
        plant.data.time = step * DT + 1e-13 * (-1) ** step  # the plant's clock drifts by rounding
        effects.act(plant)
        applied.append(plant.data.xfrc_applied[base, 0])
    assert sum(applied) == pytest.approx(100.0)  # exactly 100 steps of 1 ms
    assert applied[49] == 0.0 and applied[50] == 1.0 and applied[149] == 1.0 and applied[150] == 0.0


@pytest.mark.parametrize(("robot_name", "efficiencies"), [
    ("default", [1.0, 0.8, 1.0, 1.0]),
    ("hexarotor", [0.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
])
def test_fault_aware_command_realises_the_generalised_force(robot_name: str, efficiencies: list[float]) -> None:
    """Told of a fault, the QP controller commands thrusts whose delivered wrench, Ξ diag(k) F, is the base part
    of its own u, within the command range; a lost rotor delivers nothing."""
    scenario = load_scenario("s1-setpoint", [f"robot={robot_name}"])
    setup = build(scenario)
    description, state, sample = setup.truth, setup.initial, setup.reference.at(0.5)
    model = ControllerModel(setup.model)
    controller = make_controller(scenario.controller, model, scenario.control_period)
    controller.reset(state)
    k = np.array(efficiencies)
    controller.inform(Conditions(k))
    command = controller.step(state, sample)
    airframe = description.airframe
    assert np.all(command.thrusts >= airframe.thrust_min - 1e-9) and np.all(command.thrusts <= airframe.thrust_max + 1e-9)
    delivered = Allocation(airframe).wrench(k * command.thrusts)
    u = command.generalised_force
    assert delivered[0] == pytest.approx(float(u[0:3] @ state.rotation[:, 2]), abs=1e-9)
    assert np.allclose(delivered[1:4], u[3:6], atol=1e-9)
    assert np.allclose(command.joint_torques, u[JOINTS])
    nominal = make_controller(scenario.controller, model, scenario.control_period)
    nominal.reset(state)
    plain = nominal.step(state, sample)
    assert not np.allclose(plain.thrusts, command.thrusts, atol=1e-3)  # the fault changed the allocation


def test_a_known_lost_rotor_of_a_quadrotor_fails_cleanly_at_the_loss() -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=3", "disturbances=[{type: rotor_fault, rotor: 3, "
                                             "efficiency: 0.0, t_start: 1.0, known_to_controller: true}]"])
    log = run(scenario)
    assert log.status == "failed"
    assert log.cause.startswith("t = 1.000 s: known rotor fault") and "singular" in log.cause


@pytest.mark.slow
def test_an_unknown_lost_rotor_of_a_quadrotor_ends_not_ok_with_its_cause() -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=4", "disturbances=[{type: rotor_fault, rotor: 3, "
                                             "efficiency: 0.0, t_start: 1.0}]"])
    log = run(scenario)
    assert log.status in ("diverged", "lost") and log.cause.startswith("t = ")
    assert float(log.cause.split()[2]) > 1.0  # not before the loss


@pytest.mark.slow
def test_same_seed_same_log_with_every_disturbance_on() -> None:
    entries = ("disturbances=[{type: wind, mean: [3, 1, 0], turbulence: {intensity: light}, on_links: true,"
               " gusts: [{t_start: 0.5, duration_s: 0.5, amplitude: [0, 2, 0]}]},"
               " {type: rotor_fault, rotor: 2, efficiency: 0.9, t_start: 0.3},"
               " {type: payload, mass: 0.05, t_start: 0.6, t_end: 1.2},"
               " {type: push, target: end_effector, force: [0, 0, -1], t_start: 0.8, t_end: 1.0},"
               " {type: gnss_outage, t_start: 0.4, t_end: 0.9}, {type: rtk_float, t_start: 1.0},"
               " {type: imu_outliers, rate_hz: 5.0, t_start: 0.2}]")
    scenario = load_scenario("s3-sensing", ["duration_s=1.5", entries])
    first, second = run(scenario), run(scenario)
    assert first.status == second.status == "ok"
    a, b = first.columns(), second.columns()
    assert sorted(a) == sorted(b)
    for key in sorted(set(a) - {"qp_solve_time_us"}):  # wall-clock time is not part of the simulation
        assert np.array_equal(a[key], b[key]), key
    assert np.ptp(a["air_velocity"][:, 1]) > 0.5 and a["payload_mass"].max() == 0.05
    other = run(load_scenario("s3-sensing", ["duration_s=1.5", "seed=1", entries])).columns()
    assert not np.array_equal(a["air_velocity"], other["air_velocity"])


@pytest.mark.slow
def test_recovery_time_is_measured_to_the_band_from_the_window_end() -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=10", "disturbances=[{type: push, t_start: 2, t_end: 3},"
                                             " {type: rotor_fault, rotor: 1, efficiency: 0.9, t_start: 6}]"])
    time = np.arange(0.0, 10.0 + 1e-9, 0.01)
    band = scenario.health.recovery_base_error_m
    base = np.where((time >= 2.0) & (time < 4.5), 1.6 * band, 0.001)  # back inside the band at 4.5 s
    base = np.where((time >= 6.0) & (time < 6.5), 1.2 * band, base)   # the fault: back at 6.5 s
    ee = np.full_like(time, 0.001)
    push, fault = disturbance_metrics(scenario, time, base, ee, finished=True)
    assert push["peak_base_error_m"] == 1.6 * band and push["recovery_time_s"] == pytest.approx(1.5)
    assert fault["recovery_time_s"] == pytest.approx(0.5) and fault["recovered"]
    never = disturbance_metrics(scenario, time, np.where(time >= 2.0, 1.1 * band, 0.001), ee, finished=True)
    assert never[0]["recovery_time_s"] is None and not never[0]["recovered"]


def test_model_centre_of_mass_offsets_move_the_model_not_the_plant() -> None:
    scenario = load_scenario("s1-setpoint", ["uncertainty.com_offsets={link3: [0.01, 0.0, -0.02], base_link: [0.0, 0.005, 0.0]}"])
    setup = build(scenario)
    for link, offset in (("link3", [0.01, 0.0, -0.02]), ("base_link", [0.0, 0.005, 0.0])):
        true_com, model_com = setup.truth.link(link).inertial.com, setup.model.link(link).inertial.com
        assert np.allclose(model_com - true_com, offset)
    with pytest.raises(InputError, match="uncertainty.com_offsets"):
        build(load_scenario("s1-setpoint", ["uncertainty.com_offsets={nowhere: [0, 0, 0]}"]))


def test_a_rounding_sized_clip_is_not_a_clipped_command(robot) -> None:
    """A lost rotor's least-norm command comes out at ~1e-16 N below zero: clipping it is not clipping."""
    limits = ActuatorLimits.of(robot)
    torques = np.zeros(robot.n_joints)
    assert not limits.clipped(np.array([-1e-16, 4.0, 4.0, 4.0]), torques, np.eye(3)).diagnostics["clipped_thrust"]
    assert limits.clipped(np.array([-1e-3, 4.0, 4.0, 4.0]), torques, np.eye(3)).diagnostics["clipped_thrust"]


@pytest.mark.parametrize("kind", ["wbc-qp", "geometric"])
@pytest.mark.slow
def test_a_known_payload_joins_the_controller_model_and_leaves_it_at_release(kind: str) -> None:
    """Told of a 0.3 kg payload 5 cm along the end-effector frame's x, the controller's model weighs
    m_model + 0.3 kg and its gravity torque on the last joint grows by the payload's moment; told of the
    release, it is the nominal model again."""
    scenario = load_scenario("s1-setpoint", [f"controller.type={kind}"])
    setup = build(scenario)
    controller = make_controller(scenario.controller, ControllerModel(setup.model), scenario.control_period)
    state = setup.initial
    nominal = controller.model.evaluate(state).gravity.copy()
    payload = Inertial(0.3, np.array([0.05, 0.0, 0.0]), np.zeros((3, 3)))
    controller.inform(Conditions(np.ones(4), payload))
    held = controller.model.evaluate(state).gravity
    assert held[2] - nominal[2] == pytest.approx(0.3 * GRAVITY, rel=1e-12)
    assert controller.model.description.total_mass == pytest.approx(setup.model.total_mass + 0.3, rel=1e-12)
    assert abs(held[-1] - nominal[-1]) > 1e-4  # the offset payload loads the wrist
    controller.inform(Conditions(np.ones(4)))
    assert np.array_equal(controller.model.evaluate(state).gravity, nominal)


def test_the_geometric_mixer_keeps_yaw_after_a_known_rotor_loss() -> None:
    """The lost rotor's least-norm command (within ~1e-15 N of the range's bound, on either side depending on the
    machine's rounding) must not make the yaw-last mixer drop yaw."""
    scenario = load_scenario("s1-setpoint", ["robot=hexarotor", "controller.type=geometric"])
    setup = build(scenario)
    controller = make_controller(scenario.controller, ControllerModel(setup.model), scenario.control_period)
    controller.reset(setup.initial)
    controller.inform(Conditions(np.array([0.0, 1.0, 1.0, 1.0, 1.0, 1.0])))
    command = controller.step(setup.initial, setup.reference.at(0.0))
    assert command.diagnostics["yaw_torque_scale"] == 1.0
    assert abs(command.thrusts[0] - setup.truth.airframe.thrust_min) <= 1e-9  # its least-norm command, to rounding


def test_a_window_that_outlasts_the_run_is_measured_from_its_start() -> None:
    scenario = load_scenario("s1-setpoint", ["duration_s=10", "disturbances=[{type: push, t_start: 6, t_end: 20}]"])
    time = np.arange(0.0, 10.0 + 1e-9, 0.01)
    band = scenario.health.recovery_base_error_m
    base = np.where((time >= 6.0) & (time < 7.0), 2.0 * band, 0.001)
    (push,) = disturbance_metrics(scenario, time, base, np.zeros_like(time), finished=True)
    assert push["recovered"] and push["recovery_time_s"] == pytest.approx(1.0)
