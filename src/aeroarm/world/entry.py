"""A disturbance entry of the scenario: its window, the checks it needs against the robot and the rest of the
scenario, and the :class:`~aeroarm.world.effect.Effect` it has over a run. Each type is one file in
:mod:`aeroarm.world` and one name in :data:`aeroarm.world.disturbances.ENTRY_TYPES`."""

from __future__ import annotations

from typing import ClassVar

from aeroarm.robot.description import RobotDescription
from aeroarm.world.effect import Effect, EffectContext
from aeroarm.world.window import Window


class Entry(Window):
    """``type`` selects the entry (a ``Literal`` field of each type). ``requires_sensing``: acts on the sensors,
    so the scenario must simulate them; ``exclusive``: (group, why) when no two entries of the group may be
    active at once."""

    type: str
    requires_sensing: ClassVar[bool] = False
    exclusive: ClassVar[tuple[str, str] | None] = None

    def check(self, where: str, truth: RobotDescription) -> None:
        """Raise ``ValueError("WHERE.FIELD: ...")`` when the robot cannot take this entry (``where``:
        ``disturbances.K``)."""

    def conflict(self, other: Entry) -> str | None:
        """Why this entry may not overlap ``other`` (an earlier entry whose window it overlaps), or None."""
        if self.exclusive is not None and other.exclusive is not None and self.exclusive[0] == other.exclusive[0]:
            return self.exclusive[1]
        return None

    def effect(self, context: EffectContext) -> Effect:
        """What the entry does over a run."""
        raise NotImplementedError
