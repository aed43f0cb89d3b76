"""The wrist force/torque sensor (docs/sensing.md#wrist-force-torque-sensor).

Per sample the true contact wrench on the tool (tool = end-effector frame: force [N], torque [N m]) goes through the
triad model of the IMU (bias, bias instability, white noise, random walk, saturation, quantisation) for the force and
for the torque, then through a first-order low-pass ``y_k = a y_(k-1) + (1 - a) x_k``, ``a = exp(-2 pi f_c / f_s)``,
which starts at the first sample.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from aeroarm.conventions import Vector
from aeroarm.sensors.config import ForceTorqueConfig
from aeroarm.sensors.imu import DRAWS_PER_TRIAD, Triad


class ForceTorqueSensor:
    """Stateful F/T sensor at ``config.rate_hz``; every random draw comes from ``rng`` (18 normals per sample: force,
    then torque)."""

    def __init__(self, config: ForceTorqueConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng
        self._force = Triad(config.force, config.rate_hz)
        self._torque = Triad(config.torque, config.rate_hz)
        cutoff = config.cutoff_hz
        self.smoothing: float = math.exp(-2.0 * math.pi * cutoff / config.rate_hz) if cutoff else 0.0
        self.reading: Vector | None = None
        """The last output [force (N); torque (N m)], tool frame; None before the first sample."""

    def measure(self, wrench: ArrayLike) -> Vector:
        """One sample of the true wrench ``wrench`` [force (N); torque (N m)] (tool frame): the sensor's output."""
        true = np.asarray(wrench, dtype=float)
        draws = self._rng.standard_normal((1, 2 * DRAWS_PER_TRIAD))
        raw = np.concatenate([self._force.simulate(true[None, :3], draws[:, :DRAWS_PER_TRIAD])[0],
                              self._torque.simulate(true[None, 3:], draws[:, DRAWS_PER_TRIAD:])[0]])
        a = self.smoothing
        self.reading = raw if self.reading is None else a * self.reading + (1.0 - a) * raw
        return self.reading
