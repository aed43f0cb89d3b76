"""The controller's Pinocchio model of the robot, in the paper's generalised velocity."""

from aeroarm.model.dynamics import ControllerModel, ModelTerms

__all__ = ["ControllerModel", "ModelTerms"]
