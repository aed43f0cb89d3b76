"""Joint encoders and the joint-velocity filter (docs/sensing.md#joint-encoders-and-velocity-filter).

Angles in rad, velocities in rad/s, one entry per joint.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.sensors.config import EncoderConfig, JointVelocityFilterConfig


def quantize(x: ArrayLike, step: float) -> NDArray[np.float64]:
    """``step * round(x / step)`` with round-half-away-from-zero (MATLAB ``round``; docs/sensing.md#rounding).

    ``step == 0`` returns ``x`` unchanged.
    """
    x = np.asarray(x, dtype=float)
    if step == 0.0:
        return x.copy()
    u = x / step
    return step * np.sign(u) * np.floor(np.abs(u) + 0.5)


class Encoder:
    """Absolute encoder: ``q_m = Delta * round(q / Delta)``, ``Delta = 2*pi / 2**bits`` (12 bit: 1.534e-3 rad)."""

    def __init__(self, config: EncoderConfig) -> None:
        self.config = config
        self.step: float = 2.0 * math.pi / 2**config.bits

    def measure(self, q: ArrayLike) -> NDArray[np.float64]:
        """Quantised joint angles [rad] of the true angles ``q`` [rad] (any shape)."""
        return quantize(q, self.step)


class JointVelocityFilter:
    """Finite difference of measured angles, then a first-order low-pass
    (docs/sensing.md#joint-encoders-and-velocity-filter).

    ``qd_raw = (q_m,k - q_m,k-1) / dt``; ``qd_f,k = alpha qd_f,k-1 + (1 - alpha) qd_raw``,
    ``alpha = exp(-dt / tau_f)`` (``tau_f = 0`` gives the raw difference). The first sample only initialises
    the filter; its output is ``initial_velocity`` (zero by default).
    """

    def __init__(
        self,
        config: JointVelocityFilterConfig,
        dt: float,
        initial_velocity: ArrayLike | None = None,
    ) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.config = config
        self.dt = dt
        tau = config.time_constant_s
        self.alpha: float = math.exp(-dt / tau) if tau > 0.0 else 0.0
        self._initial_velocity = None if initial_velocity is None else np.asarray(initial_velocity, dtype=float)
        self._q_prev: NDArray[np.float64] | None = None
        self._qd: NDArray[np.float64] | None = None

    @property
    def velocity(self) -> NDArray[np.float64]:
        """Filtered joint velocities [rad/s]; requires at least one :meth:`update`."""
        if self._qd is None:
            raise RuntimeError("JointVelocityFilter.velocity read before the first update()")
        return self._qd.copy()

    def update(self, q_measured: ArrayLike) -> NDArray[np.float64]:
        """Feed the measured angles [rad] of this sample; return the filtered velocities [rad/s]."""
        q = np.asarray(q_measured, dtype=float)
        if self._q_prev is None or self._qd is None:
            self._qd = np.zeros_like(q) if self._initial_velocity is None else np.broadcast_to(
                self._initial_velocity, q.shape
            ).copy()
        else:
            qd_raw = (q - self._q_prev) / self.dt
            self._qd = self.alpha * self._qd + (1.0 - self.alpha) * qd_raw
        self._q_prev = q.copy()
        return self._qd.copy()
