"""Model mismatch: a new description with chosen links' mass and inertia scaled and/or products removed."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from aeroarm.errors import InputError
from aeroarm.robot.description import Inertial, RobotDescription


def perturb(
    description: RobotDescription,
    links: Iterable[str] | None = None,
    mass_scale: float = 1.0,
    inertia_scale: float = 1.0,
    drop_products_of_inertia: bool = False,
) -> RobotDescription:
    """Scale mass and inertia of ``links`` (default: every arm link); optionally zero their products of inertia.

    The centres of mass are unchanged. The airframe (rotors, limits, plant-only damping) is copied as is.
    """
    names = tuple(description.arm_links if links is None else links)
    known = {link.name for link in description.links}
    unknown = sorted(set(names) - known)
    if unknown:
        raise InputError(f"uncertainty.links: unknown link(s) {unknown}")
    if mass_scale <= 0.0 or inertia_scale <= 0.0:
        raise InputError("uncertainty: mass_scale and inertia_scale must be positive")
    new_links = []
    for link in description.links:
        if link.name in names and link.inertial is not None:
            tensor = link.inertial.inertia * inertia_scale
            if drop_products_of_inertia:
                tensor = np.diag(np.diag(tensor))
            link = replace(
                link,
                inertial=Inertial(mass=link.inertial.mass * mass_scale, com=link.inertial.com.copy(), inertia=tensor),
            )
        new_links.append(link)
    return replace(description, links=tuple(new_links))


def paper_uncertainty(description: RobotDescription) -> RobotDescription:
    """The paper's controller model: every arm link's mass and inertia x 0.9, no products of inertia."""
    return perturb(description, mass_scale=0.9, inertia_scale=0.9, drop_products_of_inertia=True)
