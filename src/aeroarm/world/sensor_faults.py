"""Sensor faults (docs/disturbances.md#sensor-faults): a GNSS outage, an RTK float solution and IMU outliers,
each over its window of scenario time [s], acting on the samples of the sensing loop
(:class:`aeroarm.sim.sensing.SensingLoop`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field, model_validator

from aeroarm.conventions import Vector
from aeroarm.schema import Real
from aeroarm.sensors.config import GNSSConfig
from aeroarm.sensors.gnss import GNSS, GnssFix
from aeroarm.world.effect import Effect, EffectContext, ImuSample
from aeroarm.world.entry import Entry

if TYPE_CHECKING:
    from aeroarm.state import RobotState

GNSS_GROUP = ("gnss", "one GNSS condition at a time")


class GnssOutage(Entry):
    """No GNSS fix inside the window. The receiver keeps running (its error process evolves and draws as without
    the outage), so the fixes after the outage are those of the fault-free run. It cannot cover t = 0: the
    navigation filter starts from the fix at t = 0."""

    type: Literal["gnss_outage"] = "gnss_outage"
    requires_sensing = True
    exclusive = GNSS_GROUP

    @model_validator(mode="after")
    def _after_first_fix(self) -> GnssOutage:
        if not self.t_start > 0.0:
            raise ValueError("t_start must be > 0: the navigation filter starts from the GNSS fix at t = 0")
        return self

    def effect(self, context: EffectContext) -> Effect:
        return GnssOutageEffect(self)


class GnssOutageEffect(Effect):
    def __init__(self, entry: GnssOutage) -> None:
        self.entry = entry

    def sense_gnss(self, t: float, truth: RobotState, fix: GnssFix | None) -> GnssFix | None:
        return None if self.entry.active(t) else fix


class RtkFloat(Entry):
    """RTK float instead of fixed inside the window: the fixes come from a float receiver with these 1-sigma
    accuracies (the fixed one's model and decay factor, its error started stationary) and report them
    (``carrier_solution="float"``, u-blox carrSoln, hAcc, vAcc, sAcc). The fixed receiver keeps running, so the
    fixes after the window are those of the fault-free run.

    Defaults: typical of a u-blox ZED-F9P float solution (decimetres; the fixed solution is 0.01 m + 1 ppm CEP).
    """

    type: Literal["rtk_float"] = "rtk_float"
    requires_sensing = True
    exclusive = GNSS_GROUP
    horizontal_position_accuracy: Real = Field(default=0.3, gt=0.0, description="1-sigma [m]")
    vertical_position_accuracy: Real = Field(default=0.5, gt=0.0, description="1-sigma [m]")
    velocity_accuracy: Real = Field(default=0.1, gt=0.0, description="1-sigma [m/s]")

    def float_receiver(self, gnss: GNSSConfig) -> GNSSConfig:
        """The receiver of ``gnss`` with this entry's float accuracies."""
        return gnss.model_copy(update={
            "horizontal_position_accuracy": self.horizontal_position_accuracy,
            "vertical_position_accuracy": self.vertical_position_accuracy,
            "velocity_accuracy": self.velocity_accuracy,
        })

    def effect(self, context: EffectContext) -> Effect:
        return RtkFloatEffect(self, GNSS(self.float_receiver(context.sensing.gnss), context.rng("gnss"),
                                         carrier_solution="float"))


class RtkFloatEffect(Effect):
    """Inside the window, the float receiver's fix (drawn only then) instead of the fixed one's."""

    def __init__(self, entry: RtkFloat, receiver: GNSS) -> None:
        self.entry, self.receiver = entry, receiver

    def sense_gnss(self, t: float, truth: RobotState, fix: GnssFix | None) -> GnssFix | None:
        return self.receiver.fix(truth.position, truth.linear_velocity) if self.entry.active(t) else fix


class ImuOutliers(Entry):
    """Spikes on IMU samples inside the window: Poisson arrivals at ``rate_hz``; a spike adds
    ``accel_magnitude`` [m/s^2] to the accelerometer reading and ``gyro_magnitude`` [rad/s] to the gyroscope
    reading, each in a uniformly random direction, for one IMU sample. A magnitude of 0 spares that triad."""

    type: Literal["imu_outliers"] = "imu_outliers"
    requires_sensing = True
    exclusive = ("imu_outliers", "one outlier process at a time")
    rate_hz: Real = Field(gt=0.0, le=1e3, description="mean spike arrival rate [1/s]")
    accel_magnitude: Real = Field(default=20.0, ge=0.0, description="[m/s^2]")
    gyro_magnitude: Real = Field(default=5.0, ge=0.0, description="[rad/s]")

    @model_validator(mode="after")
    def _spikes_something(self) -> ImuOutliers:
        if self.accel_magnitude == 0.0 and self.gyro_magnitude == 0.0:
            raise ValueError("accel_magnitude and gyro_magnitude are both 0: the entry would do nothing")
        return self

    def effect(self, context: EffectContext) -> Effect:
        return ImuOutliersEffect(SpikeTrain(self, context.rng("imu_outliers")))


def _unit_vector(rng: np.random.Generator) -> Vector:
    """A direction uniform on the sphere."""
    n = rng.standard_normal(3)
    return n / np.linalg.norm(n)


class SpikeTrain:
    """The spikes of one :class:`ImuOutliers` entry; every draw from ``rng`` (its ``imu_outliers`` stream):
    exponential inter-arrival times from ``t_start``, then two directions (accelerometer, gyroscope) per spike."""

    def __init__(self, entry: ImuOutliers, rng: np.random.Generator) -> None:
        self.entry = entry
        self._rng = rng
        self._next = entry.t_start + rng.exponential(1.0 / entry.rate_hz)
        self.count = 0
        """Spikes injected so far."""

    def spike(self, t: float) -> tuple[Vector, Vector] | None:
        """``(accel, gyro)`` to add to the IMU readings [m/s^2, rad/s, sensor frame] of the sample taken at ``t``
        [s], or None. Call once per sample, in time order: the sample spikes when at least one arrival (before
        ``t_end``) fell since the previous sample."""
        if self._next > t or self._next >= self.entry.end:
            return None
        while self._next <= t:
            self._next += self._rng.exponential(1.0 / self.entry.rate_hz)
        self.count += 1
        return self.entry.accel_magnitude * _unit_vector(self._rng), self.entry.gyro_magnitude * _unit_vector(self._rng)


class ImuOutliersEffect(Effect):
    """The spikes of one entry added to the IMU samples they fall on."""

    def __init__(self, train: SpikeTrain) -> None:
        self.train = train

    def sense_imu(self, t: float, sample: ImuSample) -> None:
        spike = self.train.spike(t)
        if spike is not None:
            sample.accel, sample.gyro = sample.accel + spike[0], sample.gyro + spike[1]
            sample.spiked += 1
