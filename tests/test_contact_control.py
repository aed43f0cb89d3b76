"""The whole-body QP pressing the tool on a wall, in closed loop on MuJoCo with gravity: the contact force the QP
plans (lambda), the wrist F/T sensor's true reading (MuJoCo's force sensor) and the set force agree, the vehicle
tilts by tan(theta) = f / (m g) to hold it, the friction rows and the applied command use the same terms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroarm.control.config import ContactControl, ControllerConfig
from aeroarm.control.contact import ContactSample, ForceFeedback
from aeroarm.control.factory import make_controller
from aeroarm.model import ControllerModel
from aeroarm.plant import MujocoPlant
from aeroarm.sim.runner import build
from aeroarm.sim.scenario import load_scenario
from aeroarm.world.surfaces import Surface

CONTROL_DT, PHYSICS_STEPS = 0.005, 5
RAMP_S = 1.0  # the set force rises linearly from 0 over this time [s]


def press(force: float, seconds: float = 8.0, profile: str = "paper", kind: str = "wbc-qp"):
    """Hover at (0, 0, 1) m with the arm at home and its tool just touching a wall in front (normal -x); from t = 0
    the controller is in contact with a set normal force rising to ``force`` [N] over RAMP_S (PI on the true F/T
    reading). Returns per control step the measured normal force [N], the QP's planned one [N] and the thrust
    axis' tilt [rad]; the robot's weight m g [N]; per step the applied command's force along the body x and y axes
    [N] and the planned largest tangential component over the normal force."""
    hold = ["duration_s=5", "uncertainty.enabled=false", "reference.yaw.segments=[]", "reference.end_effector.segments=[]"]
    setup = build(load_scenario("s1-setpoint", hold))
    robot = setup.truth
    probe = MujocoPlant(robot)
    probe.reset(setup.initial)
    tip = probe.ee_point.copy()
    wall = Surface(type="plane", position=(tip[0] + robot.airframe.collision.tool_radius, 0.0, 1.0),
                   rpy=(0.0, -math.pi / 2, 0.0))
    plant = MujocoPlant(robot, timestep=CONTROL_DT / PHYSICS_STEPS, surfaces=[wall])
    truth = plant.reset(setup.initial, *setup.hover)
    config = ControllerConfig(type=kind, profile=profile, contact=ContactControl())
    controller = make_controller(config, ControllerModel(setup.model), CONTROL_DT)
    controller.reset(truth.robot)
    normal = np.array([-1.0, 0.0, 0.0])
    feedback = ForceFeedback(config.contact.kp_force, config.contact.ki_force, CONTROL_DT, limit=force)
    measured, planned, tilt, lateral, friction = [], [], [], [], []
    for k in range(int(round(seconds / CONTROL_DT))):
        wrench_world = truth.ee_rotation @ plant.tool_wrench()[:3]
        f_m = float(normal @ wrench_world)
        ramped = force * min(1.0, k * CONTROL_DT / RAMP_S)
        controller.engage(ContactSample(normal, feedback.target(ramped, f_m), friction=0.5, min_force=0.2))
        command = controller.step(truth.robot, setup.reference.at(k * CONTROL_DT))
        measured.append(f_m)
        plan = command.diagnostics["contact_force_qp"]
        planned.append(float(normal @ plan))
        friction.append(float(np.abs(plan[1:]).max() / (normal @ plan)))  # tangents y and z of the wall
        # the command applied is the one the rows saw: no force along the body x and y axes
        lateral.append(float(np.abs(truth.robot.rotation.T[0:2] @ command.generalised_force[0:3]).max()))
        tilt.append(math.acos(min(1.0, truth.robot.rotation[2, 2])))
        truth = plant.step(command.thrusts, command.joint_torques, n_steps=PHYSICS_STEPS)
        assert plant.strike is None
    return np.array(measured), np.array(planned), np.array(tilt), robot.weight, np.array(lateral), np.array(friction)


@pytest.mark.parametrize(("force", "profile", "kind"), [(1.0, "paper", "wbc-qp"), (3.0, "paper", "wbc-qp"),
                                                      (3.0, "tuned", "wbc-qp"), (3.0, "paper", "wbc-hqp")])
def test_planned_measured_and_set_force_agree_and_the_vehicle_tilts_for_it(force, profile, kind) -> None:
    measured, planned, tilt, weight, lateral, friction = press(force, profile=profile, kind=kind)
    held = slice(len(measured) * 3 // 4, None)  # the last 2 s
    assert abs(measured[held].mean() - force) <= 0.02 * force, measured[held].mean()
    assert abs(planned[held].mean() - measured[held].mean()) <= 0.02 * force, (planned[held].mean(),
                                                                               measured[held].mean())
    expected = math.atan(force / weight)
    assert abs(tilt[held].mean() - expected) <= 0.02 * expected, (tilt[held].mean(), expected)
    assert lateral.max() < 1e-8  # the underactuation rows hold on the command, contact force term included
    assert friction.max() <= 0.5 * (1.0 - ContactControl().friction_margin) + 1e-6  # inside the pyramid
