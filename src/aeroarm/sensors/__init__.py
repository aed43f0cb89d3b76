"""Sensor models: MATLAB-style IMU and GNSS, joint encoders, the joint-velocity filter and the wrist force/torque
sensor (docs/sensing.md)."""

from aeroarm.sensors.config import (
    AccelerometerParams,
    EncoderConfig,
    ForceParams,
    ForceTorqueConfig,
    GNSSConfig,
    GyroscopeParams,
    IMUConfig,
    JointVelocityFilterConfig,
    TorqueParams,
    TriadParams,
    check_rates,
)
from aeroarm.sensors.encoders import Encoder, JointVelocityFilter, quantize
from aeroarm.sensors.force_torque import ForceTorqueSensor
from aeroarm.sensors.gnss import GNSS, CarrierSolution, GnssAccuracy, GnssFix
from aeroarm.sensors.imu import IMU, specific_force

__all__ = [
    "GNSS",
    "IMU",
    "AccelerometerParams",
    "CarrierSolution",
    "Encoder",
    "EncoderConfig",
    "ForceParams",
    "ForceTorqueConfig",
    "ForceTorqueSensor",
    "GNSSConfig",
    "GnssAccuracy",
    "GnssFix",
    "GyroscopeParams",
    "IMUConfig",
    "JointVelocityFilter",
    "JointVelocityFilterConfig",
    "TorqueParams",
    "TriadParams",
    "check_rates",
    "quantize",
    "specific_force",
]
