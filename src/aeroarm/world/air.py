"""The air around the vehicle: the airframe's quadratic drag in the air velocity the effects set this step
(docs/disturbances.md#wind). The drag acts whenever an effect moves air (a wind entry, even outside its window:
the vehicle's own motion through still air), on the base always and on the arm links when an effect asks."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from aeroarm.conventions import Vector
from aeroarm.robot.description import RobotDescription

if TYPE_CHECKING:
    from aeroarm.world.plant_access import PlantAccess


class AirDrag:
    """The drag of ``truth``'s airframe (``drag`` areas and air density)."""

    def __init__(self, truth: RobotDescription) -> None:
        drag = truth.airframe.drag
        self.density = drag.air_density
        self.base_areas = np.array(drag.base_area_coefficients, dtype=float)
        self.links = tuple(drag.link_area_coefficients.items())

    def act(self, access: PlantAccess) -> None:
        """Add this step's drag [N, world]: on the base at its origin, on each arm link with an area at its
        centre of mass (when ``access.drag_on_links``)."""
        base = access.base
        air, rotation = access.air_velocity, access.rotation(base)
        access.add_wrench(base, drag_force(air, access.base_velocity, rotation, self.base_areas, self.density))
        if access.drag_on_links:
            for link, area in self.links:
                access.add_wrench(link, drag_force(air, access.link_velocity(link), rotation, np.full(3, area),
                                                   self.density), at="com")


def drag_force(air_velocity_world: ArrayLike, body_velocity_world: ArrayLike, rotation: ArrayLike,
               area_coefficients_body: ArrayLike, air_density: float) -> Vector:
    """Quadratic drag [N, world]: F = ½ ρ |v_r| R diag(CdA) Rᵀ v_r with v_r = v_air − v_body [m/s, world] the
    air's velocity relative to the body, R body-to-world, CdA [m²] per body axis (three values) or one value
    (isotropic, R then plays no part), ρ [kg/m³]."""
    relative = np.subtract(air_velocity_world, body_velocity_world)
    r = np.asarray(rotation, dtype=float)
    speed = math.sqrt(float(relative @ relative))
    return 0.5 * air_density * speed * (r @ (np.asarray(area_coefficients_body, dtype=float) * (r.T @ relative)))
