"""Reference trajectories: multi-set-point quintics for base position, yaw (X_psi,d) and end effector."""

from aeroarm.reference.quintic import QuinticTrajectory, Segment, minimum_jerk
from aeroarm.reference.tasks import TaskReference, TaskSample, YawTrajectory, yaw_vector

__all__ = [
    "QuinticTrajectory",
    "Segment",
    "TaskReference",
    "TaskSample",
    "YawTrajectory",
    "minimum_jerk",
    "yaw_vector",
]
