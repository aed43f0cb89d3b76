"""The MuJoCo plant: the true robot the simulation integrates."""

from aeroarm.plant.mujoco_plant import MujocoPlant, PlantState

__all__ = ["MujocoPlant", "PlantState"]
