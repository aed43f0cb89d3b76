"""Sensors and estimators in the loop (paper Section 4, S3): the true plant state goes into the IMU, GNSS and
encoder models; the navigation filter and the joint-velocity filter turn their readings into the state the
controller sees (docs/sensing.md, docs/estimation.md).

Schedule (docs/simulation.md#rates-and-schedule): IMU ticks at ``imu.rate_hz`` carry a GNSS fix every
``imu.rate_hz / gnss.rate_hz`` ticks (sample-and-correct, time-aligned); encoders are read at the control rate.
The IMU sits at the base origin (the base CoM on the default robot) plus ``imu.mount_position``; the GNSS antenna
at the base origin. Initialisation (docs/estimation.md#initialisation): attitude from the true initial state
(yaw is unobservable with a 6-axis IMU and one antenna), position and velocity from the first GNSS fix, gyro
bias zero.

Sensor faults (docs/disturbances.md#sensor-faults), by scenario time: an outage withholds the fixes (the
receiver keeps running and drawing); RTK float replaces them by those of a float receiver (its own stream,
``rng(seed, "gnss", k)`` for fault entry k, drawing only inside its window); IMU outliers add spikes to the
readings (after the sensor model; stream ``rng(seed, "imu_outliers", k)``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from aeroarm.estimation import EstimatorConfig, NavigationFilter
from aeroarm.schema import Flag
from aeroarm.seeding import rng
from aeroarm.sensors import GNSS, IMU, Encoder, EncoderConfig, GNSSConfig, GnssFix, IMUConfig, JointVelocityFilter
from aeroarm.sensors import ForceTorqueConfig, JointVelocityFilterConfig
from aeroarm.state import RobotState
from aeroarm.world.effect import ImuSample

if TYPE_CHECKING:  # the plant only passes through: a scenario's schema imports no physics engine
    from aeroarm.plant.mujoco_plant import MujocoPlant
    from aeroarm.world.world import World


class SensingConfig(BaseModel):
    """Sensor and estimator parameters (defaults: the paper's, docs/estimation.md#gains-and-discrete-stability and
    docs/sensing.md#paper-parameters).

    ``enabled`` simulates the sensors and estimators and logs the estimate; ``controller_input`` says which
    state the controller reads (``estimate`` closes the loop through the sensors).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    enabled: Flag = False
    controller_input: Literal["estimate", "truth"] = "estimate"
    imu: IMUConfig = IMUConfig()
    gnss: GNSSConfig = GNSSConfig()
    encoder: EncoderConfig = EncoderConfig()
    joint_velocity_filter: JointVelocityFilterConfig = JointVelocityFilterConfig()
    estimator: EstimatorConfig = EstimatorConfig()
    force_torque: ForceTorqueConfig = ForceTorqueConfig()
    """The wrist F/T sensor, simulated whenever the scenario has surfaces (whether or not ``enabled``)."""


class SensingLoop:
    """Stateful sensors + estimators of one run. Random draws from ``seed``, one stream per consumer
    (:mod:`aeroarm.seeding`). ``world`` (the run's :class:`~aeroarm.world.world.World`, if any) acts on each IMU
    sample and GNSS fix: its sensor faults."""

    def __init__(self, config: SensingConfig, seed: int, control_period: float, world: World | None = None) -> None:
        self.config = config
        self.world = world
        self.imu = IMU(config.imu, rng(seed, "imu"))
        self.gnss = GNSS(config.gnss, rng(seed, "gnss"))
        self.encoder = Encoder(config.encoder)
        self.joint_filter = JointVelocityFilter(config.joint_velocity_filter, control_period)
        self.gnss_every = int(round(config.imu.rate_hz / config.gnss.rate_hz))
        self.navigation: NavigationFilter | None = None
        self.imu_spikes = 0
        """IMU samples the world spiked so far (compare ``navigation.rejected_imu_samples``)."""
        self._imu_ticks = 0
        self._q: np.ndarray | None = None
        self._dq: np.ndarray | None = None

    def imu_tick(self, plant: MujocoPlant, truth: RobotState, t: float) -> None:
        """Sample the IMU (and the GNSS when due) at the plant's current state, scenario time ``t`` [s], let the
        world act on the samples and update the navigation filter."""
        acceleration, angular_acceleration = plant.base_acceleration()
        accel, gyro = self.imu.measure(truth.rotation, truth.angular_velocity, acceleration, angular_acceleration)
        if self.world is not None:
            sample = ImuSample(accel, gyro)
            self.world.sense_imu(t, sample)
            accel, gyro = sample.accel, sample.gyro
            self.imu_spikes += sample.spiked
        fix = self._gnss_fix(truth, t) if self._imu_ticks % self.gnss_every == 0 else None
        if self.navigation is None:
            assert fix is not None  # the first IMU tick carries a fix (no outage covers t = 0)
            self.navigation = NavigationFilter(self.config.estimator, self.config.imu.rate_hz,
                                               self.config.gnss.rate_hz, truth.rotation, fix.position, fix.velocity)
        self.navigation.step(accel, gyro, fix)
        self._imu_ticks += 1

    def _gnss_fix(self, truth: RobotState, t: float) -> GnssFix | None:
        """The receiver's fix at ``t`` as the world lets it through (none inside an outage, a float receiver's
        inside an RTK float window); the receiver runs through every fault."""
        fix = self.gnss.fix(truth.position, truth.linear_velocity)
        return fix if self.world is None else self.world.sense_gnss(t, truth, fix)

    def encoder_tick(self, q: np.ndarray) -> None:
        """Read the encoders (true angles ``q`` [rad]) and update the joint-velocity filter (control rate)."""
        self._q = self.encoder.measure(q)
        self._dq = self.joint_filter.update(self._q)

    def estimate(self) -> RobotState:
        """The estimated state (nu convention: world linear velocity, body angular velocity, joint rates)."""
        nav = self.navigation
        if nav is None or self._q is None or self._dq is None:
            raise RuntimeError("SensingLoop.estimate() before the first IMU and encoder ticks")
        nu = np.concatenate([nav.velocity, nav.angular_velocity, self._dq])
        return RobotState(nav.position, nav.rotation, nu, self._q.copy())
