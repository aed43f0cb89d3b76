"""Velocity-aided (Hua-type) attitude observer with gyro-bias estimation, and the navigation filter that
couples it to the position/velocity complementary filter (docs/estimation.md, equations (1a)-(1f) and
"Discrete multi-rate implementation").

Frames: world ENU (z up), base FLU; R maps base to world. Inputs are the IMU readings of
:class:`aeroarm.sensors.IMU` (accelerometer in MATLAB sign, flipped here: ``a_m = -y``,
docs/estimation.md#accelerometer-sign) and GNSS fixes in local ENU.

Yaw is unobservable with a 6-axis IMU and a single-antenna GNSS (docs/estimation.md#yaw-is-unobservable):
one vector pair (a_m, a_I_hat) fixes only roll and pitch. Initialise ``R_hat`` from the true initial attitude
(what the paper appears to do) and the position/velocity from the first GNSS fix
(docs/estimation.md#initialisation); the body-z gyro bias is frozen.

Faults (docs/estimation.md#sensor-faults): without a fix the filter coasts on the IMU; IMU samples and GNSS
fixes that fail their innovation gates are rejected and counted.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import BaseModel, ConfigDict, Field, model_validator

from aeroarm.conventions import E3, GRAVITY, Matrix, Vector, constant, so3_exp
from aeroarm.estimation.gates import SampleGate, position_d2
from aeroarm.estimation.position import PositionVelocityFilter
from aeroarm.schema import Count, Real
from aeroarm.sensors.gnss import CarrierSolution, GnssAccuracy, GnssFix
from aeroarm.sensors.imu import specific_force

ACCEL_NORM_GUARD: float = 1e-3
"""Below this norm [m/s^2] of a_m or a_I_hat the attitude innovation is skipped
(docs/estimation.md#normalise-the-innovation)."""

_BIAS_PROJECTION = constant(np.diag([1.0, 1.0, 0.0]))
"""Pi of (1b): freezes the body-z gyro bias, unobservable without a heading reference."""


class EstimatorConfig(BaseModel):
    """Gains of the navigation filter (defaults: docs/estimation.md#gains-and-discrete-stability) and the attitude
    reference vector.

    ``reference="gnss"``: a_I_hat = R_hat (a_m - ba_hat) + delta_v (1e), the velocity-aided observer.
    ``reference="gravity"``: a_I_hat := g e3, the Mahony passive filter (only valid when pddot ~ 0).

    Gates (docs/estimation.md#sensor-faults): an IMU triad sample is rejected when it jumps from
    the previous one by more than ``imu_gate_sigma`` sqrt(2) sigma + (max rate) dt; a GNSS fix when its
    normalised position innovation exceeds ``gnss_gate``; ``None`` disables a gate.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    k_R: Real = Field(default=1.0, gt=0.0, description="attitude innovation gain [1/s]")
    k_v: Real = Field(default=0.3, ge=0.0, description="velocity-error gain [1/s]")
    k_pv: Real = Field(default=1.0, ge=0.0, description="position-error gain on velocity [1/s^2]")
    k_p: Real = Field(default=1.0, ge=0.0, description="position-error gain on position [1/s]")
    k_b: Real = Field(default=0.02, ge=0.0, description="gyro-bias gain [1/s]")
    k_ba: Real = Field(default=0.0, ge=0.0, description="accelerometer-bias gain [1/s^2]")
    reference: Literal["gnss", "gravity"] = "gnss"
    reorthonormalize_every: Count = Field(default=200, ge=1, description="IMU ticks between SVD projections")
    imu_gate_sigma: Real | None = Field(default=6.0, gt=0.0, description="IMU gate k [sigma]; null: no gate")
    accel_noise_std: Real = Field(default=7.09e-3, gt=0.0, description="accelerometer 1-sigma per sample [m/s^2]")
    gyro_noise_std: Real = Field(default=6.22e-4, gt=0.0, description="gyroscope 1-sigma per sample [rad/s]")
    max_jerk: Real = Field(default=200.0, ge=0.0, description="specific-force rate the IMU gate admits [m/s^3]")
    max_angular_acceleration: Real = Field(default=50.0, ge=0.0, description="what the gyro gate admits [rad/s^2]")
    gnss_gate: Real | None = Field(default=16.0, gt=0.0, description="chi-square bound on d^2 (3 dof); null: no gate")
    gnss_gate_acceleration: Real = Field(default=0.1, gt=0.0, description="acceleration uncertainty a_u [m/s^2]")

    @model_validator(mode="after")
    def _position_loop_hurwitz(self) -> EstimatorConfig:
        if not (self.k_p + self.k_v > 0.0 and self.k_p * self.k_v + self.k_pv > 0.0):
            raise ValueError(
                "k_p, k_v, k_pv: s^2 + (k_p + k_v) s + (k_p k_v + k_pv) must be Hurwitz "
                f"(got k_p={self.k_p}, k_v={self.k_v}, k_pv={self.k_pv})"
            )
        return self


def check_gain_stability(config: EstimatorConfig, gnss_rate_hz: float) -> None:
    """The discrete GNSS correction needs k T_G < 1 for every gain; ValueError names it
    (docs/estimation.md#gains-and-discrete-stability)."""
    for name in ("k_R", "k_v", "k_pv", "k_p", "k_b", "k_ba"):
        if getattr(config, name) / gnss_rate_hz >= 1.0:
            raise ValueError(
                f"{name} * T_G = {getattr(config, name) / gnss_rate_hz:.3g} >= 1: the discrete GNSS "
                "correction needs k T_G << 1 (docs/estimation.md#gains-and-discrete-stability)"
            )


class AttitudeObserver:
    """R_hat (base to world) and gyro bias b_hat [rad/s, body]: (1a), (1b), (1f) in discrete form."""

    def __init__(
        self, k_R: float, k_b: float, rotation0: ArrayLike, gyro_bias0: ArrayLike, reorthonormalize_every: int
    ) -> None:
        self.k_R = k_R
        self.k_b = k_b
        self._r = np.array(rotation0, dtype=float)
        self._b = np.array(gyro_bias0, dtype=float)
        self._every = reorthonormalize_every
        self._ticks = 0

    @property
    def rotation(self) -> Matrix:
        """R_hat, base to world."""
        return self._r.copy()

    @property
    def gyro_bias(self) -> Vector:
        """b_hat [rad/s, body]."""
        return self._b.copy()

    def propagate(self, gyro: ArrayLike, dt: float) -> None:
        """``R_hat <- R_hat Exp((w_m - b_hat) dt)``; SVD re-orthonormalisation every N ticks."""
        self._r = self._r @ so3_exp((np.asarray(gyro, dtype=float) - self._b) * dt)
        self._ticks += 1
        if self._ticks % self._every == 0:
            u, _, vt = np.linalg.svd(self._r)
            self._r = u @ vt

    def correct(self, specific_force_body: ArrayLike, reference_world: ArrayLike, period: float) -> Vector:
        """Apply (1f) once for a sample period T_G [s]; return sigma_R [rad/s, body].

        ``sigma = k_R (a_m/|a_m|) x (R_hat^T a_ref/|a_ref|)``, ``R_hat <- R_hat Exp(T_G sigma)``,
        ``b_hat <- b_hat - T_G k_b Pi sigma``. ``a_ref`` is a_I_hat (world, m/s^2). Skipped (sigma = 0) when
        either norm is below :data:`ACCEL_NORM_GUARD`. (Pi = I - a a^T would leave sigma unchanged, since
        sigma is orthogonal to a_m; Pi = diag(1, 1, 0) freezes the body-z bias.)
        """
        a_m = np.asarray(specific_force_body, dtype=float)
        a_ref = self._r.T @ np.asarray(reference_world, dtype=float)
        n_m, n_ref = float(np.linalg.norm(a_m)), float(np.linalg.norm(a_ref))
        if n_m <= ACCEL_NORM_GUARD or n_ref <= ACCEL_NORM_GUARD:
            return np.zeros(3)
        sigma = self.k_R * np.cross(a_m / n_m, a_ref / n_ref)
        self._r = self._r @ so3_exp(period * sigma)
        self._b = self._b - period * self.k_b * (_BIAS_PROJECTION @ sigma)
        return sigma


class NavigationFilter:
    """Multi-rate navigation filter: predict every IMU tick, correct at every GNSS fix
    (docs/estimation.md#discrete-multi-rate-implementation).

    Composes :class:`AttitudeObserver` (R_hat, b_hat) and :class:`PositionVelocityFilter` (p_hat, v_hat), which
    share delta_v through (1e), plus an optional accelerometer bias ba_hat (gain k_ba).

    Contract: the filter is built at the time t_0 of the first GNSS fix, with ``rotation0`` the true initial
    attitude (yaw is unobservable) and ``position0``/``velocity0`` that fix. Then call :meth:`step` at every IMU
    tick from t_0 on, passing the GNSS fix of that tick when there is one. Each IMU sample (taken at the end of
    its period) propagates the estimate over that period, so after a step the estimate refers to the time of
    that step's samples and the GNSS correction is time-aligned. In closed loop this matters: the command
    changes at the ticks, and the sample at t_k is the one taken under the command held over [t_k-1, t_k].

    Faults (docs/estimation.md#sensor-faults): without a fix the filter predicts only (coasts on the IMU). An IMU
    triad sample that fails its :class:`~aeroarm.estimation.gates.SampleGate` is replaced by the previous
    accepted one; a fix that fails the position gate is dropped. Fixes given as plain ``(p_G, v_G)`` report no
    accuracy and are not gated.
    """

    def __init__(
        self,
        config: EstimatorConfig,
        imu_rate_hz: float,
        gnss_rate_hz: float,
        rotation0: ArrayLike,
        position0: ArrayLike,
        velocity0: ArrayLike,
        gyro_bias0: ArrayLike | None = None,
        accel_bias0: ArrayLike | None = None,
    ) -> None:
        self.config = config
        self.dt: float = 1.0 / imu_rate_hz
        self.gnss_period: float = 1.0 / gnss_rate_hz
        check_gain_stability(config, gnss_rate_hz)
        self.attitude = AttitudeObserver(
            config.k_R,
            config.k_b,
            rotation0,
            np.zeros(3) if gyro_bias0 is None else gyro_bias0,
            config.reorthonormalize_every,
        )
        self.translation = PositionVelocityFilter(config.k_p, config.k_v, config.k_pv, position0, velocity0)
        self._ba = np.zeros(3) if accel_bias0 is None else np.array(accel_bias0, dtype=float)
        self._a_m: Vector | None = None
        self._w_m: Vector | None = None
        k = config.imu_gate_sigma
        self._gates = None if k is None else (
            SampleGate(k * math.sqrt(2.0) * config.accel_noise_std + config.max_jerk * self.dt),
            SampleGate(k * math.sqrt(2.0) * config.gyro_noise_std + config.max_angular_acceleration * self.dt),
        )
        self._ticks_since_fix = 0  # IMU ticks since the last accepted fix
        self._solution: CarrierSolution = "fixed"  # of the last accepted fix
        self._float_offset = np.zeros(3)  # float solution minus estimate when the RTK fix was lost [m, world]
        self.rejected_imu_samples = 0
        """IMU samples with at least one triad replaced by its previous sample."""
        self.rejected_gnss_fixes = 0
        """GNSS fixes dropped by the gate."""

    # Outputs -------------------------------------------------------------------------------------------------
    @property
    def rotation(self) -> Matrix:
        """R_hat, base to world."""
        return self.attitude.rotation

    @property
    def angular_velocity(self) -> Vector:
        """omega_hat = w_m - b_hat [rad/s, body] of the latest gyro sample."""
        return self._latest()[1] - self.attitude.gyro_bias

    @property
    def position(self) -> Vector:
        """p_hat [m, world]."""
        return self.translation.position

    @property
    def velocity(self) -> Vector:
        """v_hat [m/s, world]."""
        return self.translation.velocity

    @property
    def gyro_bias(self) -> Vector:
        """b_hat [rad/s, body]."""
        return self.attitude.gyro_bias

    @property
    def accel_bias(self) -> Vector:
        """ba_hat [m/s^2, body]."""
        return self._ba.copy()

    @property
    def time_since_fix(self) -> float:
        """Time [s] since the last GNSS fix the filter used (0 at that fix's tick)."""
        return self._ticks_since_fix * self.dt

    @property
    def specific_force(self) -> Vector:
        """Latest a_m = -(MATLAB accelerometer reading) [m/s^2, body]."""
        return self._latest()[0].copy()

    # Updates -------------------------------------------------------------------------------------------------
    def _latest(self) -> tuple[Vector, Vector]:
        if self._a_m is None or self._w_m is None:
            raise RuntimeError("NavigationFilter: no IMU sample yet; call update_imu()/step() first")
        return self._a_m, self._w_m

    def update_imu(self, accel_reading: ArrayLike, gyro_reading: ArrayLike) -> None:
        """Store this sample (or, per triad, the previous one when the sample fails its gate) and advance one IMU
        period with it (docs/estimation.md#discrete-multi-rate-implementation); the first sample, at t_0, only
        initialises.

        Args:
            accel_reading: accelerometer output in MATLAB sign, -(specific force) [m/s^2, body].
            gyro_reading: gyroscope output [rad/s, body].
        """
        first = self._a_m is None
        a_m, w_m = specific_force(accel_reading), np.array(gyro_reading, dtype=float)
        self._ticks_since_fix += 1
        if not first:
            a_m, w_m = self._gate_imu(a_m, w_m)
        self._a_m, self._w_m = a_m, w_m
        if not first:  # attitude first, then the acceleration in the world (docs/estimation.md)
            self.attitude.propagate(self._w_m, self.dt)
            a_w = self.attitude.rotation @ (self._a_m - self._ba) - GRAVITY * E3
            self.translation.propagate(a_w, self.dt)

    def _gate_imu(self, a_m: Vector, w_m: Vector) -> tuple[Vector, Vector]:
        """Per triad, the sample or, when its :class:`SampleGate` rejects it, the previous accepted one."""
        if self._gates is None:
            return a_m, w_m
        a_prev, w_prev = self._latest()
        accel_ok, gyro_ok = self._gates[0].accept(a_m, a_prev), self._gates[1].accept(w_m, w_prev)
        self.rejected_imu_samples += not (accel_ok and gyro_ok)
        return (a_m if accel_ok else a_prev), (w_m if gyro_ok else w_prev)

    def _gnss_outlier(self, position_fix: ArrayLike, accuracy: GnssAccuracy) -> bool:
        """:func:`position_d2` of the fix exceeds ``gnss_gate``; sigma_fix = (h, h, v) reported, and the filter's
        expected error sigma_f = a_u (1/(k_pv + k_p k_v) + tau^2/2): its steady state under an acceleration error
        a_u, plus coasting over the time tau since the last accepted fix."""
        cfg = self.config
        if cfg.gnss_gate is None:
            return False
        sigma_f = cfg.gnss_gate_acceleration * (1.0 / (cfg.k_pv + cfg.k_p * cfg.k_v) + 0.5 * self.time_since_fix**2)
        e_p = np.asarray(position_fix, dtype=float) - self.translation.position
        return position_d2(e_p, (accuracy.horizontal, accuracy.horizontal, accuracy.vertical), sigma_f) > cfg.gnss_gate

    def update_gnss(
        self,
        position_fix: ArrayLike,
        velocity_fix: ArrayLike,
        accuracy: GnssAccuracy | None = None,
        carrier_solution: CarrierSolution = "fixed",
    ) -> bool:
        """Sample-and-correct with the GNSS fix (p_G [m], v_G [m/s], world ENU) of the latest IMU tick; return
        whether it was used (docs/estimation.md#sensor-faults).

        With the receiver's reported ``accuracy`` the fix is gated first. RTK float fixes are used for their
        changes: the first one (fix lost) anchors the float solution where the estimate is, and the offset is
        taken off the following ones; the first fixed fix after float ones (fix regained) resets p_hat to itself.
        Neither transition fix is gated (its innovation is the float solution's error, not a glitch).
        """
        a_m, _ = self._latest()
        p_fix = np.asarray(position_fix, dtype=float)
        transition = carrier_solution != self._solution
        if carrier_solution == "float":
            if transition:
                self._float_offset = p_fix - self.translation.position
            p_fix = p_fix - self._float_offset
        elif transition:
            self.translation.reset_position(p_fix)
        if not transition and accuracy is not None and self._gnss_outlier(p_fix, accuracy):
            self.rejected_gnss_fixes += 1
            return False
        self._ticks_since_fix = 0
        self._solution = carrier_solution
        r_hat = self.attitude.rotation
        innovation = self.translation.correct(p_fix, velocity_fix, self.gnss_period)
        if self.config.reference == "gnss":
            a_ref = r_hat @ (a_m - self._ba) + innovation.velocity_correction  # (1e)
        else:
            a_ref = GRAVITY * E3
        self.attitude.correct(a_m - self._ba, a_ref, self.gnss_period)
        self._ba = self._ba - self.gnss_period * self.config.k_ba * (r_hat.T @ innovation.position_error)
        return True

    def step(
        self,
        accel_reading: ArrayLike,
        gyro_reading: ArrayLike,
        gnss_fix: GnssFix | tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        """One IMU tick: :meth:`update_imu`, then :meth:`update_gnss` if a fix ``(p_G, v_G)`` (or a receiver's
        :class:`~aeroarm.sensors.GnssFix`) arrived."""
        self.update_imu(accel_reading, gyro_reading)
        if gnss_fix is not None:
            self.update_gnss(*gnss_fix)
