"""One scenario seed, many independent random streams: each consumer of randomness draws from its own child of
``numpy.random.SeedSequence(seed)``, named here, so that adding a stream never changes another's draws.

Stream ``k`` is ``SeedSequence(seed).spawn(...)[k]`` (spawn key ``(k,)``); a stream used once per disturbance
entry adds the entry's index to the key, ``(k, entry)``.
"""

from __future__ import annotations

import numpy as np

STREAMS = ("imu", "gnss", "imu_outliers", "wind", "force_torque")
"""Stream names in key order (imu and gnss first: the order the sensing loop has always drawn them in)."""


def rng(seed: int, stream: str, *entry: int) -> np.random.Generator:
    """The generator of ``stream`` (one of :data:`STREAMS`) for the scenario ``seed`` (and disturbance ``entry``)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(STREAMS.index(stream), *entry)))
