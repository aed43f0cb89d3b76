"""Sensor configuration models (pydantic v2, ``extra="forbid"``).

Defaults are the paper's sensor set: TDK ICM-42688-P IMU (paper table ``tab:imu_params``), u-blox ZED-F9P
RTK-GNSS at 10 Hz, 12-bit absolute joint encoders; and a wrist force/torque sensor of the ATI Nano17 class
(docs/sensing.md#wrist-force-torque-sensor). Property names follow MATLAB's ``accelparams``,
``gyroparams`` and ``gpsSensor`` (docs/sensing.md#paper-parameters, docs/sensing.md#gnss) in snake case.
SI units throughout.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from aeroarm.schema import Count, Real, Vec3

Mat3 = tuple[Vec3, Vec3, Vec3]

_IDENTITY_PERCENT: Mat3 = ((100.0, 0.0, 0.0), (0.0, 100.0, 0.0), (0.0, 0.0, 100.0))


class TriadParams(BaseModel):
    """Noise and bulk-error parameters of one sensor triad (MATLAB ``accelparams``/``gyroparams``).

    Units are those of the measured quantity ``u`` (m/s^2 for the accelerometer, rad/s for the gyroscope).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    measurement_range: float = Field(default=math.inf, gt=0.0, allow_inf_nan=True, strict=True,
                                     description="saturation |y| <= range [u]; inf: none")
    resolution: Real = Field(default=0.0, ge=0.0, description="quantisation step [u/LSB]; 0 disables it")
    constant_bias: Vec3 = (0.0, 0.0, 0.0)
    axes_misalignment: Mat3 = Field(
        default=_IDENTITY_PERCENT, description="MATLAB AxesMisalignment [%]; Gain = AxesMisalignment/100"
    )
    noise_density: Real = Field(default=0.0, ge=0.0, description="white-noise density [u/sqrt(Hz)]")
    bias_instability: Real = Field(default=0.0, ge=0.0, description="bias-instability drive std [u]")
    bias_instability_numerator: tuple[Real, ...] = Field(default=(1.0,), min_length=1)
    bias_instability_denominator: tuple[Real, ...] = Field(default=(1.0, -0.5), min_length=1)
    random_walk: Real = Field(default=0.0, ge=0.0, description="rate random walk [u*sqrt(Hz)]")
    noise_type: Literal["double-sided", "single-sided"] = "double-sided"

    @field_validator("bias_instability_denominator")
    @classmethod
    def _leading_coefficient_nonzero(cls, den: tuple[float, ...]) -> tuple[float, ...]:
        if den[0] == 0.0:
            raise ValueError("bias_instability_denominator[0] must be nonzero (filter normalises by it)")
        return den


class AccelerometerParams(TriadParams):
    """Accelerometer triad [m/s^2]; defaults: paper table (ICM-42688-P, docs/sensing.md#paper-parameters)."""

    measurement_range: float = Field(default=156.9064, gt=0.0, allow_inf_nan=True, strict=True)
    resolution: Real = Field(default=0.004787, ge=0.0)
    noise_density: Real = Field(default=6.86e-4, ge=0.0)
    bias_instability: Real = Field(default=1.0e-3, ge=0.0)


class GyroscopeParams(TriadParams):
    """Gyroscope triad [rad/s]; defaults: paper table (ICM-42688-P, docs/sensing.md#paper-parameters)."""

    measurement_range: float = Field(default=34.9066, gt=0.0, allow_inf_nan=True, strict=True)
    resolution: Real = Field(default=0.001065, ge=0.0)
    noise_density: Real = Field(default=4.89e-5, ge=0.0)
    bias_instability: Real = Field(default=2.0e-4, ge=0.0)


class ForceParams(TriadParams):
    """The F/T sensor's force triad [N], tool frame; defaults: ATI Nano17 (SI-12-0.12) range and resolution, white
    noise of one resolution step (1 sigma) at 1 kHz (docs/sensing.md#wrist-force-torque-sensor)."""

    measurement_range: float = Field(default=12.0, gt=0.0, allow_inf_nan=True, strict=True)
    resolution: Real = Field(default=1.0 / 320.0, ge=0.0)
    noise_density: Real = Field(default=1.4e-4, ge=0.0)


class TorqueParams(TriadParams):
    """The F/T sensor's torque triad [N m], tool frame; defaults as :class:`ForceParams` (Nano17: 0.12 N m,
    1/64 N mm)."""

    measurement_range: float = Field(default=0.12, gt=0.0, allow_inf_nan=True, strict=True)
    resolution: Real = Field(default=1.0 / 64000.0, ge=0.0)
    noise_density: Real = Field(default=7.0e-7, ge=0.0)


class ForceTorqueConfig(BaseModel):
    """6-axis wrist force/torque sensor between the last link and the tool: sample rate, the force and torque triads
    (bias, noise, range, resolution) and the first-order low-pass of its output (``cutoff_hz``; 0: none)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    rate_hz: Real = Field(default=1000.0, gt=0.0, le=1e5)
    force: ForceParams = ForceParams()
    torque: TorqueParams = TorqueParams()
    cutoff_hz: Real = Field(default=200.0, ge=0.0)


class IMUConfig(BaseModel):
    """6-axis IMU: sample rate, the two triads and the mount position in the base (FLU) frame [m].

    The sensor axes are aligned with the base axes.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    rate_hz: Real = Field(default=200.0, gt=0.0, le=1e5)
    accelerometer: AccelerometerParams = AccelerometerParams()
    gyroscope: GyroscopeParams = GyroscopeParams()
    mount_position: Vec3 = (0.0, 0.0, 0.0)


class GNSSConfig(BaseModel):
    """GNSS receiver (MATLAB ``gpsSensor``, local ENU output); defaults: the paper's RTK-GNSS.

    ``model="matlab"``: Gauss-Markov position error and speed/course velocity error (docs/sensing.md#gnss).
    ``model="gaussian"``: white position and velocity noise with the same standard deviations.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    rate_hz: Real = Field(default=10.0, gt=0.0)
    horizontal_position_accuracy: Real = Field(default=0.02, ge=0.0, description="1-sigma [m]")
    vertical_position_accuracy: Real = Field(default=0.02, ge=0.0, description="1-sigma [m]")
    velocity_accuracy: Real = Field(default=0.05, ge=0.0, description="1-sigma [m/s]")
    decay_factor: Real = Field(default=0.999, ge=0.0, le=1.0, description="Gauss-Markov pole (matlab model)")
    model: Literal["matlab", "gaussian"] = "matlab"


class EncoderConfig(BaseModel):
    """Absolute joint encoder: quantisation step 2*pi / 2**bits [rad]."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    bits: Count = Field(default=12, ge=1, le=32)


class JointVelocityFilterConfig(BaseModel):
    """First-order low-pass after the finite difference (docs/sensing.md#joint-encoders-and-velocity-filter); 0 means
    no filtering."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    time_constant_s: Real = Field(default=0.02, ge=0.0)


def is_integer_ratio(numerator: float, denominator: float) -> bool:
    """numerator / denominator is a whole number >= 1 (to 1e-9 relative): one rate nests in another."""
    ratio = numerator / denominator
    return ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) <= 1e-9 * ratio


def check_rates(imu: IMUConfig, gnss: GNSSConfig, control_rate_hz: float) -> None:
    """Check the multi-rate schedule (docs/simulation.md#rates-and-schedule); raise ValueError naming the
    offending field.

    The estimator applies a GNSS correction every ``imu.rate_hz / gnss.rate_hz`` IMU ticks, so that ratio must
    be an integer; the controller reads the latest estimate, so the IMU and control rates must be integer
    multiples of one another.
    """
    if not control_rate_hz > 0.0:
        raise ValueError(f"control_rate_hz must be > 0, got {control_rate_hz}")
    if not is_integer_ratio(imu.rate_hz, gnss.rate_hz):
        raise ValueError(
            f"gnss.rate_hz ({gnss.rate_hz} Hz) must divide imu.rate_hz ({imu.rate_hz} Hz) "
            f"to an integer ratio, got {imu.rate_hz / gnss.rate_hz:.6g}"
        )
    if not (is_integer_ratio(imu.rate_hz, control_rate_hz) or is_integer_ratio(control_rate_hz, imu.rate_hz)):
        raise ValueError(
            f"imu.rate_hz ({imu.rate_hz} Hz) and control_rate_hz ({control_rate_hz} Hz) "
            "must be integer multiples of one another"
        )
