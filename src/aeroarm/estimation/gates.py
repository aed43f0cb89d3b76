"""Innovation gates of the navigation filter (docs/estimation.md#sensor-faults): IMU outlier rejection per triad
and the GNSS position-innovation test."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from aeroarm.conventions import Vector

MAX_HELD_SAMPLES = 2
"""An IMU triad never holds its previous sample for more than this many samples in a row."""


class SampleGate:
    """Outlier gate of one IMU triad: a sample is rejected (the filter keeps the previous accepted one) when it
    differs from that one by more than ``bound`` (Euclidean norm, sensor units), unless

    - it is within ``bound`` of the sample rejected just before: the jump persisted, it is motion;
    - the triad has already held for :data:`MAX_HELD_SAMPLES` samples: faster motion than the bound admits.
    """

    def __init__(self, bound: float) -> None:
        self.bound = bound
        self._rejected: Vector | None = None
        self._held = 0

    def accept(self, sample: Vector, accepted: Vector) -> bool:
        """Whether ``sample`` passes, given the last ``accepted`` sample; updates the held state."""
        if (
            _norm(sample - accepted) <= self.bound
            or (self._rejected is not None and _norm(sample - self._rejected) <= self.bound)
            or self._held >= MAX_HELD_SAMPLES
        ):
            self._rejected, self._held = None, 0
            return True
        self._rejected, self._held = sample, self._held + 1
        return False


def _norm(v: Vector) -> float:
    return math.sqrt(v.dot(v))


def position_d2(innovation: ArrayLike, sigma_fix: ArrayLike, sigma_filter: float) -> float:
    """d^2 = sum_i e_p,i^2 / (sigma_fix,i^2 + sigma_filter^2): the position innovation e_p [m, world] normalised
    by the fix's reported 1-sigma accuracy per axis and the filter's expected error [m]; chi-square with 3
    degrees of freedom when both are right and independent."""
    e_p, sigma = np.asarray(innovation, dtype=float), np.asarray(sigma_fix, dtype=float)
    return float(np.sum(e_p**2 / (sigma**2 + sigma_filter**2)))
