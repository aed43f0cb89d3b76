"""Robot description, perturbation and allocation (docs/robot.md#verification: T7.1, T7.3)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from aeroarm.conventions import GRAVITY
from aeroarm.plant import MujocoPlant
from aeroarm.robot import Airframe, Allocation, Rotor, paper_uncertainty, perturb
from aeroarm.robot.allocation import rotor_wrench_by_cross_products
from aeroarm.state import RobotState


def quad_x(arm_length: float, c: float) -> Airframe:
    d = arm_length / np.sqrt(2.0)
    rotors = (Rotor(np.array([d, -d, 0.0]), 1), Rotor(np.array([-d, d, 0.0]), 1),
              Rotor(np.array([d, d, 0.0]), -1), Rotor(np.array([-d, -d, 0.0]), -1))
    return Airframe(rotors, 0.0, 15.0, c, None, np.zeros(5), np.zeros(5))


def test_default_robot_matches_design(robot) -> None:
    assert robot.n_joints == 5
    assert robot.total_mass == pytest.approx(2.01)
    np.testing.assert_allclose(robot.q_max, [np.pi, np.pi / 2, np.pi / 4, np.pi, np.pi / 3])
    np.testing.assert_allclose(robot.torque_max, [1.6, 5, 5, 5, 5])


def test_allocation_closed_form_and_cross_products() -> None:
    """T7.1: Ξ F for F = [1, 2, 3, 4], l = 0.2, c = 0.016 and the closed-form inverse."""
    airframe = quad_x(0.2, 0.016)
    alloc = Allocation(airframe)
    thrusts = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(alloc.wrench(thrusts), [10.0, 0.0, 0.2 * np.sqrt(2.0), 0.064], atol=1e-12)
    force, torque = rotor_wrench_by_cross_products(airframe, thrusts)
    np.testing.assert_allclose(alloc.wrench(thrusts), [force[2], *torque], atol=1e-12)
    d, c = 0.2 / np.sqrt(2.0), 0.016
    closed = 0.25 * np.array([[1, -1 / d, -1 / d, -1 / c], [1, 1 / d, 1 / d, -1 / c],
                              [1, 1 / d, -1 / d, 1 / c], [1, -1 / d, 1 / d, 1 / c]])
    np.testing.assert_allclose(alloc.inverse, closed, atol=1e-12)


def test_allocation_non_trivial_default(robot, rng) -> None:
    alloc = Allocation(robot.airframe)
    thrusts = rng.uniform(0, 15, 4)
    force, torque = rotor_wrench_by_cross_products(robot.airframe, thrusts)
    np.testing.assert_allclose(alloc.wrench(thrusts), [force[2], *torque], atol=1e-12)
    np.testing.assert_allclose(alloc.thrusts(alloc.wrench(thrusts)), thrusts, atol=1e-12)


def test_hover_split() -> None:
    """T7.3: the hover split is m g / 4 per rotor with zero torques."""
    alloc = Allocation(quad_x(0.225, 0.016))
    np.testing.assert_allclose(alloc.thrusts([2.01 * GRAVITY, 0, 0, 0]), np.full(4, 2.01 * GRAVITY / 4), atol=1e-12)


@pytest.mark.parametrize("axis", [1, 2, 3])
def test_pure_torque_command_gives_pure_torque_on_the_plant(robot, axis) -> None:
    """A pure yaw (roll, pitch) command through Ξ⁻¹ gives exactly that torque in MuJoCo, with the right sign."""
    plant = MujocoPlant(robot)
    plant.reset(RobotState(np.zeros(3), np.eye(3), np.zeros(11), robot.airframe.home_posture))
    command = np.array([robot.weight, 0.0, 0.0, 0.0])
    command[axis] = 0.05
    thrusts = Allocation(robot.airframe).thrusts(command)
    plant.data.ctrl[:4] = thrusts
    plant.data.ctrl[4:] = 0.0
    mujoco.mj_forward(plant.model, plant.data)
    generalised = plant.data.qfrc_actuator[:6]
    expected = np.zeros(6)
    expected[2] = robot.weight
    expected[2 + axis] = 0.05
    np.testing.assert_allclose(generalised, expected, atol=1e-12)


def test_paper_uncertainty(robot) -> None:
    model = paper_uncertainty(robot)
    assert model.mass_of(model.arm_links) == pytest.approx(0.9 * robot.mass_of(robot.arm_links), rel=1e-15)
    assert model.link(robot.base_link).inertial.mass == robot.link(robot.base_link).inertial.mass
    for name in model.arm_links:
        tensor = model.link(name).inertial.inertia
        assert np.count_nonzero(tensor - np.diag(np.diag(tensor))) == 0
        np.testing.assert_allclose(np.diag(tensor), 0.9 * np.diag(robot.link(name).inertial.inertia))
    # The true description has products of inertia on links 2, 3 and 5, so dropping them means something.
    assert sum(np.abs(robot.link(n).inertial.inertia[0, 2]) > 0 for n in robot.arm_links) == 3


def test_perturb_selected_links_only(robot) -> None:
    model = perturb(robot, links=["link2"], mass_scale=1.2)
    assert model.link("link2").inertial.mass == pytest.approx(1.2 * 0.15)
    assert model.link("link3").inertial.mass == robot.link("link3").inertial.mass


def test_singular_allocation_is_rejected(robot) -> None:
    collinear = tuple(Rotor(np.array([x, 0.0, 0.0]), s) for x, s in [(0.2, 1), (-0.2, 1), (0.1, -1), (-0.1, -1)])
    with pytest.raises(ValueError, match="singular"):
        Allocation(dataclasses.replace(robot.airframe, rotors=collinear))
