"""QP limits: each turns a physical bound into named rows, equalities A nu_dot = b or inequalities G nu_dot <= h."""

from aeroarm.control.limits.joint_position import JointPositionLimit
from aeroarm.control.limits.joint_torque import JointTorqueLimit
from aeroarm.control.limits.limit import Limit
from aeroarm.control.limits.thrust import ThrustLimit
from aeroarm.control.limits.underactuation import UnderactuationLimit

__all__ = ["JointPositionLimit", "JointTorqueLimit", "Limit", "ThrustLimit", "UnderactuationLimit"]
