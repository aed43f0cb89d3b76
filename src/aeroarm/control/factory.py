"""One factory from a controller configuration to a controller: the ``controller.type`` of a scenario.

- ``wbc-qp``: the paper's whole-body QP with every limit (thrust, joint torque, joint position rows).
- ``wbc-unconstrained``: the same tasks, weights and integral with the underactuation equality only, the
  command clipped to the actuator limits afterwards (the ablation of the paper's constraints).
- ``wbc-hqp``: the same tasks, limits and integral solved as a strict hierarchy of ``controller.priorities``
  (:mod:`aeroarm.control.hierarchy`).
- ``geometric``: Lee et al.'s SE(3) controller on the multirotor and the arm on its own
  (:mod:`aeroarm.control.geometric`).

The whole-body controller's tasks and limits are built here from the configuration, as lists; a task or a
limit of one's own is one more entry in them (see ``wbc_tasks`` and ``wbc_limits``).
"""

from __future__ import annotations

import numpy as np

from aeroarm.control.config import DEFAULT_PRIORITIES, ControllerConfig
from aeroarm.control.controller import ActuatorLimits, Controller
from aeroarm.control.geometric import GeometricController
from aeroarm.control.geometric_config import GeometricConfig
from aeroarm.control.integral import IntegralAction
from aeroarm.control.joint_observer import JointTorqueObserver
from aeroarm.control.limits import JointPositionLimit, JointTorqueLimit, Limit, ThrustLimit, UnderactuationLimit
from aeroarm.control.qp import make_solver
from aeroarm.control.tasks import (
    BasePositionTask,
    EndEffectorTask,
    PostureTask,
    RegularisationTask,
    RotorRedundancyTask,
    Task,
    ThrustDirectionTask,
    YawVectorTask,
)
from aeroarm.control.limits.contact import ContactLimit, FrictionLimit
from aeroarm.control.tasks.acceleration_limit import AccelerationLimit
from aeroarm.control.tasks.contact_force import ContactForceTask
from aeroarm.control.wbc import WholeBodyController
from aeroarm.errors import InputError
from aeroarm.model.dynamics import ControllerModel
from aeroarm.robot.description import RobotDescription



def wbc_tasks(config: ControllerConfig, description: RobotDescription) -> list[Task]:
    """The objective's terms, in the order they are summed: base position, yaw vector, end effector, thrust
    direction (on the base task's target), the regulariser, with more than four rotors the null-space thrust
    and, when enabled, the posture task."""
    g, w, reg = config.gains, config.weights, config.regularisation
    n = description.n_joints
    base = BasePositionTask(np.array(g.kp_base), np.array(g.kv_base), np.array(w.base),
                            AccelerationLimit(config.max_tilt_rad, config.min_thrust_share),
                            along_thrust=config.type == "wbc-hqp")
    tasks: list[Task] = [
        base,
        YawVectorTask(np.array(g.kp_yaw), np.array(g.kv_yaw), np.array(w.yaw)),
        EndEffectorTask(np.array(g.kp_ee), np.array(g.kv_ee), np.array(w.ee)),
        ThrustDirectionTask(base, np.array(g.lambda_p), np.array(g.lambda_v), np.array(w.thrust_direction),
                            config.thrust_direction_min_norm, config.integral_tilt),
        RegularisationTask(
            np.concatenate([np.full(3, reg.weight_base_position), np.full(3, reg.weight_base_attitude),
                            np.full(n, reg.weight_joints)]),
            np.concatenate([np.full(3, reg.damping_base_position), np.full(3, reg.damping_base_attitude),
                            np.full(n, reg.damping_joints)]),
        ),
    ]
    if len(description.airframe.rotors) > 4:
        tasks.append(RotorRedundancyTask(reg.weight_rotor_redundancy))
    if config.contact is not None:
        tasks.append(ContactForceTask(config.contact.force_weight, config.contact.tangential_weight))
    if config.posture.enabled or (config.posture.enabled is None and (config.type == "wbc-hqp" or config.contact)):
        p = config.posture
        tasks.append(PostureTask(description.airframe.home_posture.copy(), p.kp, p.kv, p.weight))
    return tasks


def wbc_limits(config: ControllerConfig, description: RobotDescription, dt: float) -> list[Limit]:
    """The underactuation equality, then (``wbc-qp`` only) the rotor thrust, joint torque and joint position
    rows."""
    limits: list[Limit] = [UnderactuationLimit()]
    if config.type in ("wbc-qp", "wbc-hqp"):
        rows = config.joint_limits
        limits += [
            ThrustLimit(),
            JointTorqueLimit(description.torque_max),
            JointPositionLimit(description.q_min, description.q_max, dt, rows.braking_acceleration,
                               margin=rows.margin_rad, barrier_gain=rows.barrier_gain),
        ]
    if config.contact is not None:
        limits += [ContactLimit(config.contact.normal_damping), FrictionLimit(config.contact.friction_margin)]
    return limits


def integral_action(config: ControllerConfig, actuators: ActuatorLimits) -> IntegralAction | None:
    """The passivity-based integral, its force bounded per coordinate by ``saturation`` times the actuator
    authority (half the full-thrust wrench of the rotors, the joint torque limits); None when off."""
    if not config.integral:
        return None
    integral = config.integral_action
    authority = 0.5 * actuators.thrust_max * np.abs(actuators.allocation.matrix).sum(axis=1)
    force_limit = integral.saturation * np.concatenate([np.full(3, authority[0]), authority[1:4], actuators.torque_max])
    return IntegralAction(integral.mass_gain, integral.identity_gain, force_limit)


def make_controller(config: ControllerConfig | GeometricConfig, model: ControllerModel, dt: float) -> Controller:
    """The controller ``config.type`` names, on ``model`` (the controller's model of the robot), stepping every
    ``dt`` [s]."""
    if isinstance(config, GeometricConfig):
        return GeometricController(model, config, dt)
    description = model.description
    actuators = ActuatorLimits.of(description)
    tasks = wbc_tasks(config, description)
    return WholeBodyController(
        f"{config.type} ({config.label}{'' if config.integral else ', no integral'})", model, tasks,
        wbc_limits(config, description, dt), make_solver(config.solver), integral_action(config, actuators),
        actuators, dt, clip=config.type == "wbc-unconstrained",
        priorities=task_levels(config, [task.name for task in tasks]) if config.type == "wbc-hqp" else None,
        observer=None if config.joint_observer_gain is None else
        JointTorqueObserver(config.joint_observer_gain, dt, actuators.torque_max, config.joint_observer_washout_s),
        level_damping=config.level_damping,
    )


def task_levels(config: ControllerConfig, names: list[str]) -> tuple[tuple[str, ...], ...]:
    """``wbc-hqp``'s levels over the tasks ``names`` it has: ``controller.priorities``, or the default order with
    the tasks it does not have left out; an :class:`InputError` naming ``controller.priorities.K`` for a task it
    does not have, or a task of its own in no level."""
    if config.priorities is None:
        levels = [tuple(name for name in level if name in names) for level in DEFAULT_PRIORITIES]
        return tuple(level for level in levels if level)
    for k, level in enumerate(config.priorities):
        absent = [name for name in level if name not in names]
        if absent:
            raise InputError(f"controller.priorities.{k}: this controller has no task {absent[0]!r} (its tasks: "
                             f"{', '.join(names)}; rotor_redundancy needs more than four rotors, posture "
                             "controller.posture.enabled)")
    listed = {name for level in config.priorities for name in level}
    missing = [name for name in names if name not in listed]
    if missing:
        raise InputError(f"controller.priorities: task {missing[0]!r} is in no level (every task of the controller "
                         f"must be: {', '.join(names)})")
    return tuple(tuple(level) for level in config.priorities)
