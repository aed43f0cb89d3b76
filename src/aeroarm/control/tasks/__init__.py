"""Outer-loop tasks. Each returns its rows Xddot = J nu_dot + drift and the target Xddot* (paper eq.
new_task_acceleration); :meth:`TaskRows.objective` turns them into the QP objective (H, c)."""

from aeroarm.control.tasks.base_position import base_position_task
from aeroarm.control.tasks.end_effector import end_effector_task
from aeroarm.control.tasks.posture import posture_objective
from aeroarm.control.tasks.regularisation import regularisation_objective
from aeroarm.control.tasks.rows import TaskRows
from aeroarm.control.tasks.thrust_direction import desired_thrust_direction, thrust_direction_task
from aeroarm.control.tasks.yaw_vector import yaw_vector_task

__all__ = [
    "TaskRows",
    "base_position_task",
    "desired_thrust_direction",
    "end_effector_task",
    "posture_objective",
    "regularisation_objective",
    "thrust_direction_task",
    "yaw_vector_task",
]
