"""The MuJoCo plant: integrator accuracy, static hover, rotor lag, conventions, external wrench."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aeroarm.conventions import GRAVITY, rot_z, so3_exp
from aeroarm.model import ControllerModel
from aeroarm.model.hover import static_hover_command
from aeroarm.plant import MujocoPlant
from aeroarm.state import RobotState


def undamped(robot):
    return dataclasses.replace(robot, airframe=dataclasses.replace(robot.airframe, joint_damping=np.zeros(5)))


def at_rest(robot, position=(0.0, 0.0, 1.0)) -> RobotState:
    return RobotState(np.array(position), np.eye(3), np.zeros(11), robot.airframe.home_posture.copy())


def test_rk4_conserves_energy_in_free_flight_with_moving_arm(robot) -> None:
    """No input, no damping, 2 s of free flight (gravity on): |E - E0| <= 1e-3 of the kinetic energy.

    Semi-implicit Euler at the same step loses about half of it (first-order free-fall error), which is why
    the plant uses RK4."""
    nu0 = np.array([0.3, -0.2, 0.5, 0.5, -0.4, 0.8, 0.5, 0.3, -0.2, 0.6, 0.2])
    drift = {}
    for integrator in ("rk4", "euler"):
        plant = MujocoPlant(undamped(robot), integrator=integrator)
        plant.reset(RobotState(np.zeros(3), np.eye(3), nu0, np.zeros(5)))
        e0 = plant.energy()
        kinetic0 = float(plant.data.energy[1])
        worst = 0.0
        for _ in range(2000):
            plant.step(np.zeros(4), np.zeros(5))
            assert plant.data.nefc == 0  # no joint stop touched: energy must be conserved
            worst = max(worst, abs(plant.energy() - e0))
        drift[integrator] = worst / kinetic0
    assert drift["rk4"] <= 1e-3
    assert drift["euler"] > 1e-2


def _scripted_run(robot, timestep: float) -> np.ndarray:
    """5 s open-loop input held at 200 Hz: rising collective and differential thrust, joint torque sinusoids.

    Gravity is off: an open-loop quadrotor in gravity tumbles within seconds (the hovering arm is an unstable
    equilibrium), after which any two integrations part chaotically; without gravity the same inputs give a
    large, bounded, deterministic motion that still drives the arm into its joint stops."""
    plant = MujocoPlant(robot, timestep=timestep)
    plant.model.opt.gravity[:] = 0.0
    state = at_rest(robot)
    inertia = np.diag(ControllerModel(robot).evaluate(state).mass)[6:]
    frequencies = 2 * np.pi * np.array([0.7, 1.0, 1.3, 0.9, 1.1])
    plant.reset(state)
    per_control = round(5e-3 / timestep)
    out, stop_contacts = [], 0
    for k in range(1000):
        t = k * 5e-3
        thrusts = 0.1 * (1 - np.cos(np.pi * t)) + 0.003 * (1 - np.cos(0.6 * np.pi * t)) * np.array([1, 1, 0, 0])
        torques = 0.5 * inertia * np.sin(frequencies * t)
        truth = plant.step(thrusts, torques, per_control)
        stop_contacts += plant.data.nefc
        out.append(np.concatenate([truth.robot.position, truth.ee_position]))
    return np.array(out), stop_contacts


def test_step_converges_against_a_four_times_finer_step(robot) -> None:
    coarse, contacts = _scripted_run(robot, 1e-3)
    fine, _ = _scripted_run(robot, 2.5e-4)
    assert np.abs(coarse - fine).max() <= 1e-3
    assert np.ptp(coarse[:, :3], axis=0).max() > 1.0  # the input really moved the robot
    assert contacts > 0  # and drove a joint into its stop


def test_static_hover_from_model_gravity_holds_the_plant(robot) -> None:
    plant = MujocoPlant(robot)
    state = at_rest(robot)
    thrusts, torques = static_hover_command(ControllerModel(robot), state)
    assert np.ptp(thrusts) > 0.5  # the arm's offset CoM needs a real torque
    plant.reset(state)
    truth = plant.step(thrusts, torques, 1000)
    assert np.abs(truth.robot.position - state.position).max() <= 1e-3
    assert np.abs(truth.robot.q - state.q).max() <= 1e-3


def test_rotor_lag_time_constant(robot) -> None:
    """T7.2: a thrust step 0 -> 5 N reaches 63.2 % at t = tau_m ± dt."""
    tau = 0.03
    lagged = dataclasses.replace(robot, airframe=dataclasses.replace(robot.airframe, motor_time_constant=tau))
    plant = MujocoPlant(lagged)
    plant.reset(at_rest(robot), thrusts=np.zeros(4))
    times, values = [], []
    for _ in range(100):
        truth = plant.step(np.full(4, 5.0), np.zeros(5))
        times.append(truth.time)
        values.append(plant.rotor_thrusts[0])
    crossing = times[int(np.argmax(np.array(values) >= 5.0 * (1 - np.exp(-1))))]
    assert abs(crossing - tau) <= 1e-3 + 1e-12


def test_thrust_is_clamped_to_the_rotor_range(robot) -> None:
    plant = MujocoPlant(robot)
    plant.reset(at_rest(robot))
    plant.step(np.full(4, 100.0), np.zeros(5))
    np.testing.assert_allclose(plant.rotor_thrusts, robot.airframe.thrust_max)


def test_state_convention_linear_velocity_in_world(robot) -> None:
    """nu[0:3] is pdot in the world frame and nu[3:6] the body rate, for a rotated base."""
    plant = MujocoPlant(robot)
    rotation = rot_z(0.7) @ so3_exp([0.2, -0.1, 0.0])
    nu = np.zeros(11)
    nu[0:3] = [1.0, 0.0, 0.0]
    nu[3:6] = [0.0, 0.0, 0.5]
    plant.model.opt.gravity[:] = 0.0
    plant.reset(RobotState(np.zeros(3), rotation, nu, robot.airframe.home_posture))
    truth = plant.step(np.zeros(4), np.zeros(5), 10)
    np.testing.assert_allclose(truth.robot.position / truth.time, [1.0, 0.0, 0.0], atol=1e-3)
    expected_rotation = rotation @ so3_exp([0.0, 0.0, 0.5 * truth.time])
    np.testing.assert_allclose(truth.robot.rotation, expected_rotation, atol=1e-3)


def test_external_wrench_hook(robot) -> None:
    """The model's G applied as an external wrench on the base, with the arm torques G_M, holds the robot."""
    plant = MujocoPlant(robot)
    state = at_rest(robot)
    gravity = ControllerModel(robot).evaluate(state).gravity
    plant.reset(state)
    plant.apply_external_wrench(robot.base_link, gravity[0:3], state.rotation @ gravity[3:6])
    truth = plant.step(np.zeros(4), gravity[6:], 500)
    assert np.abs(truth.robot.position - state.position).max() < 1e-6
    plant.clear_external_wrenches()
    truth = plant.step(np.zeros(4), np.zeros(5), 100)  # free fall: no internal forces needed
    assert truth.robot.position[2] - state.position[2] == pytest.approx(-0.5 * GRAVITY * 0.1**2, rel=1e-3)


def test_base_acceleration_matches_finite_differences(robot, rng) -> None:
    """qacc of the free joint = d/dt [world linear velocity, body angular velocity] (what the IMU model needs)."""
    h = 1e-6
    plant = MujocoPlant(robot, timestep=h)
    model = ControllerModel(robot)
    for _ in range(5):
        state = RobotState(rng.uniform(-1, 1, 3), so3_exp(rng.uniform(-0.5, 0.5, 3)), rng.uniform(-1, 1, 11),
                           rng.uniform(robot.q_min / 2, robot.q_max / 2))
        thrusts, torques = rng.uniform(2.0, 8.0, 4), rng.uniform(-0.3, 0.3, 5)
        plant.reset(state, thrusts, torques)
        linear, angular = plant.base_acceleration()
        after = plant.step(thrusts, torques, 1).robot
        np.testing.assert_allclose((after.linear_velocity - state.linear_velocity) / h, linear, rtol=1e-4, atol=1e-4)
        np.testing.assert_allclose((after.angular_velocity - state.angular_velocity) / h, angular, rtol=1e-4, atol=1e-4)
    hover = at_rest(robot)
    plant.reset(hover, *static_hover_command(model, hover))
    linear, angular = plant.base_acceleration()
    assert np.abs(linear).max() < 1e-9 and np.abs(angular).max() < 1e-9
