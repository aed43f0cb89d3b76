"""The momentum observer of the external joint torques against MuJoCo: a known force at the end-effector point is
J_J^T F on the joints (MuJoCo's own site Jacobian), read as a force at the tool it is J^T F on every coordinate (the
base's too), and fed back it holds the arm against the push."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.control.joint_observer import JointTorqueObserver
from aeroarm.conventions import JOINTS
from aeroarm.model import ControllerModel
from aeroarm.plant import MujocoPlant
from aeroarm.state import RobotState

CONTROL_DT, PHYSICS_DT = 0.005, 0.001
GAIN = 100.0  # [1/s]: a 10 ms time constant


def pushed_arm(robot, force: np.ndarray, compensate: bool, seconds: float = 0.3, washout_s: float = 1e9):
    """A hovering vehicle (equal thrusts for the whole weight) whose joints hold the home posture (computed torque:
    gravity plus M_JJ times a 10 rad/s PD, minus the observer's estimate when ``compensate``) while ``force`` [N,
    world] acts at the end-effector point from t = 0. Returns the estimates, MuJoCo's J_J^T F at the same steps, the
    observer's generalised force and MuJoCo's J^T F on every coordinate, and the joint error from home at the end
    [rad]."""
    model, plant = ControllerModel(robot), MujocoPlant(robot, timestep=PHYSICS_DT)
    home = robot.airframe.home_posture
    state = RobotState(np.array([0.0, 0.0, 1.0]), np.eye(3), np.zeros(6 + robot.n_joints), home)
    plant.reset(state)
    thrusts = np.full(len(robot.airframe.rotors), robot.weight / len(robot.airframe.rotors))
    observer = JointTorqueObserver(GAIN, CONTROL_DT, robot.torque_max, washout_s)
    link = robot.end_effector

    def push(p: MujocoPlant) -> None:
        p.apply_external_wrench(link, force, p.point_to_com(link, p.ee_point, force))

    estimates, truths, generalised, generalised_truths = [], [], [], []
    for _ in range(int(round(seconds / CONTROL_DT))):
        now = plant.observe().robot
        terms = model.evaluate(now)
        estimate = observer.update(now.nu, terms).copy()
        estimates.append(estimate)
        truths.append(plant.ee_jacobian()[:, JOINTS].T @ force)
        generalised.append(observer.generalised_force(terms, now.rotation))
        generalised_truths.append(plant.ee_jacobian().T @ force)
        hold = terms.mass[JOINTS, JOINTS] @ (100.0 * (home - now.q) - 20.0 * now.dq)
        torques = terms.gravity[JOINTS] + hold - (estimate if compensate else 0.0)
        observer.record(now.nu, terms, torques)
        plant.step(thrusts, torques, n_steps=int(round(CONTROL_DT / PHYSICS_DT)), before_step=push)
    return (np.array(estimates), np.array(truths), np.array(generalised), np.array(generalised_truths),
            float(np.abs(plant.observe().robot.q - home).max()))


@pytest.mark.parametrize("force", [np.array([1.5, -0.8, 0.6]), np.array([-0.4, 1.2, -1.0])])
def test_the_estimate_is_the_push_on_the_joints(robot, force) -> None:
    estimates, truths, *_ = pushed_arm(robot, force, compensate=True)
    settled = slice(len(estimates) // 2, None)  # after 15 time constants
    error = np.abs(estimates[settled] - truths[settled]).max()
    # within 2 % of the push, above the floor it reads without one (its Euler integral over a control period while
    # the vehicle pitches under equal thrusts)
    floor = np.abs(pushed_arm(robot, np.zeros(3), compensate=True)[0][settled]).max()
    assert floor < 0.01
    assert error <= 0.02 * np.abs(truths[settled]).max() + floor, (estimates[-1], truths[-1])
    # the first estimate is zero (no history) and the first step after the push sees its share of a time constant
    assert not estimates[0].any() and 0.0 < np.linalg.norm(estimates[2]) < np.linalg.norm(truths[2])


def test_read_as_a_force_at_the_tool_it_is_the_push_on_the_base_too(robot) -> None:
    # the home posture's arm (five joints) determines the three force components: the base's force (world) and
    # torque (base frame) follow from the fit, the joints keep the whole estimate
    force = np.array([1.5, -0.8, 0.6])
    _, _, generalised, truths, _ = pushed_arm(robot, force, compensate=True)
    settled = slice(len(generalised) // 2, None)
    error = np.abs(generalised[settled] - truths[settled]).max(axis=0)
    assert np.all(error[:6] <= 0.03 * np.abs(truths[-1][:6]).max()), (generalised[-1], truths[-1])
    assert np.allclose(generalised[-1][:3], force, rtol=0.03, atol=0.03), generalised[-1][:3]
    # with a washout the base's share fades as exp(-t / washout_s) (the steady part is the integral action's); the
    # joints keep the whole estimate
    washout = 0.1
    estimates, _, faded, truths, _ = pushed_arm(robot, force, compensate=True, washout_s=washout)
    expected = np.exp(-(len(faded) - 1) * CONTROL_DT / washout)  # the estimate settles in a few ms: about a step
    share = faded[-1][:3] @ truths[-1][:3] / (truths[-1][:3] @ truths[-1][:3])
    assert 0.5 * expected < share < 2.0 * expected and share < 0.1, (share, expected)
    np.testing.assert_array_equal(faded[-1][6:], estimates[-1])


def test_fed_back_it_keeps_the_arm_at_home_where_the_push_alone_bends_it(robot) -> None:
    force = np.array([1.5, -0.8, 0.6])
    *_, held = pushed_arm(robot, force, compensate=True)
    *_, swung = pushed_arm(robot, force, compensate=False)
    assert held < 0.1 and swung > 5.0 * held, (held, swung)


def test_reset_forgets_the_history(robot) -> None:
    observer = JointTorqueObserver(GAIN, CONTROL_DT, robot.torque_max)
    estimates, *_ = pushed_arm(robot, np.array([1.0, 0.0, 0.0]), compensate=True, seconds=0.05)
    assert np.abs(estimates[-1]).max() > 0.0
    observer.estimate = estimates[-1]
    observer.reset()
    assert not observer.estimate.any()
