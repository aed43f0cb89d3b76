"""Robot description: URDF + airframe YAML, perturbations, rotor allocation."""

from aeroarm.robot.allocation import Allocation
from aeroarm.robot.description import Airframe, Inertial, Joint, Link, RobotDescription, Rotor
from aeroarm.robot.loader import load_robot
from aeroarm.robot.perturbation import paper_uncertainty, perturb

__all__ = [
    "Airframe",
    "Allocation",
    "Inertial",
    "Joint",
    "Link",
    "RobotDescription",
    "Rotor",
    "load_robot",
    "paper_uncertainty",
    "perturb",
]
