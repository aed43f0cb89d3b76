"""The scenario's ``disturbances`` list: one entry per disturbance, chosen by its ``type``
(docs/disturbances.md), and the checks of the list against the robot and the rest of the scenario.

Registering a new type is one name in :data:`ENTRY_TYPES` (its file in :mod:`aeroarm.world` says what it does:
:class:`~aeroarm.world.entry.Entry`, :class:`~aeroarm.world.effect.Effect`); nothing else in aeroarm lists types.
"""

from __future__ import annotations

from collections.abc import Sequence

from aeroarm.robot.description import RobotDescription
from aeroarm.schema import tagged_union
from aeroarm.world.entry import Entry
from aeroarm.world.payload import Payload
from aeroarm.world.push import Push
from aeroarm.world.rotor_fault import RotorFault
from aeroarm.world.sensor_faults import GnssOutage, ImuOutliers, RtkFloat
from aeroarm.world.wind import Wind

ENTRY_TYPES: tuple[type[Entry], ...] = (Wind, RotorFault, Payload, Push, GnssOutage, RtkFloat, ImuOutliers)
"""Every entry type a scenario may list."""

TYPES = {model.model_fields["type"].default: model for model in ENTRY_TYPES}
"""Each entry's class by its ``type``."""
Disturbance = tagged_union(TYPES)


def check_disturbances(entries: Sequence[Entry], truth: RobotDescription, sensing_enabled: bool,
                       duration_s: float) -> None:
    """Raise ``ValueError("disturbances.K.FIELD: ...")`` for an entry the robot or the scenario cannot take: one
    that starts after the run ends, acts on sensors the scenario does not simulate, fails its own check
    (:meth:`~aeroarm.world.entry.Entry.check`, e.g. a rotor the airframe does not have) or overlaps an earlier
    entry it may not (:meth:`~aeroarm.world.entry.Entry.conflict`)."""
    for k, entry in enumerate(entries):
        where = f"disturbances.{k}"
        if entry.t_start >= duration_s:
            raise ValueError(f"{where}.t_start: {entry.t_start} s is not before the end of the run ({duration_s} s)")
        if entry.requires_sensing and not sensing_enabled:
            raise ValueError(f"{where}.type: {entry.type} acts on the sensors; it needs sensing.enabled: true")
        entry.check(where, truth)
        for j, earlier in enumerate(entries[:k]):
            why = entry.conflict(earlier) if entry.overlaps(earlier) else None
            if why is not None:
                raise ValueError(f"{where}.t_start: overlaps disturbances.{j} ({earlier.type}): {why}")
