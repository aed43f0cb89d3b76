"""Sensors and estimators in the loop (paper Section 4, S3): the true plant state goes into the IMU, GNSS and
encoder models; the navigation filter and the joint-velocity filter turn their readings into the state the
controller sees (docs/sensing.md, docs/estimation.md).

Schedule (docs/simulation.md#rates-and-schedule): IMU ticks at ``imu.rate_hz`` carry a GNSS fix every
``imu.rate_hz / gnss.rate_hz`` ticks (sample-and-correct, time-aligned); encoders are read at the control rate.
The IMU sits at the base origin (the base CoM on the default robot) plus ``imu.mount_position``; the GNSS antenna
at the base origin. Initialisation (docs/estimation.md#initialisation): attitude from the true initial state
(yaw is unobservable with a 6-axis IMU and one antenna), position and velocity from the first GNSS fix, gyro
bias zero.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from aeroarm.estimation import EstimatorConfig, NavigationFilter
from aeroarm.plant.mujoco_plant import MujocoPlant
from aeroarm.sensors import GNSS, IMU, Encoder, EncoderConfig, GNSSConfig, IMUConfig, JointVelocityFilter
from aeroarm.sensors import JointVelocityFilterConfig
from aeroarm.state import RobotState


class SensingConfig(BaseModel):
    """Sensor and estimator parameters (defaults: the paper's, docs/estimation.md#gains-and-discrete-stability and
    docs/sensing.md#paper-parameters).

    ``enabled`` simulates the sensors and estimators and logs the estimate; ``controller_input`` says which
    state the controller reads (``estimate`` closes the loop through the sensors).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    enabled: bool = False
    controller_input: Literal["estimate", "truth"] = "estimate"
    imu: IMUConfig = IMUConfig()
    gnss: GNSSConfig = GNSSConfig()
    encoder: EncoderConfig = EncoderConfig()
    joint_velocity_filter: JointVelocityFilterConfig = JointVelocityFilterConfig()
    estimator: EstimatorConfig = EstimatorConfig()


class SensingLoop:
    """Stateful sensors + estimators of one run. Random draws from ``seed`` (IMU and GNSS streams apart)."""

    def __init__(self, config: SensingConfig, seed: int, control_period: float) -> None:
        self.config = config
        imu_seed, gnss_seed = np.random.SeedSequence(seed).spawn(2)
        self.imu = IMU(config.imu, np.random.default_rng(imu_seed))
        self.gnss = GNSS(config.gnss, np.random.default_rng(gnss_seed))
        self.encoder = Encoder(config.encoder)
        self.joint_filter = JointVelocityFilter(config.joint_velocity_filter, control_period)
        self.gnss_every = int(round(config.imu.rate_hz / config.gnss.rate_hz))
        self.navigation: NavigationFilter | None = None
        self._imu_ticks = 0
        self._q: np.ndarray | None = None
        self._dq: np.ndarray | None = None

    def imu_tick(self, plant: MujocoPlant, truth: RobotState) -> None:
        """Sample the IMU (and the GNSS when due) at the plant's current state and update the navigation filter."""
        acceleration, angular_acceleration = plant.base_acceleration()
        accel, gyro = self.imu.measure(truth.rotation, truth.angular_velocity, acceleration, angular_acceleration)
        fix = self.gnss.measure(truth.position, truth.linear_velocity) if self._imu_ticks % self.gnss_every == 0 else None
        if self.navigation is None:
            assert fix is not None  # the first IMU tick carries a fix
            self.navigation = NavigationFilter(self.config.estimator, self.config.imu.rate_hz,
                                               self.config.gnss.rate_hz, truth.rotation, fix[0], fix[1])
        self.navigation.step(accel, gyro, fix)
        self._imu_ticks += 1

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
