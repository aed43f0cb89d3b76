"""6-axis IMU with MATLAB ``imuSensor`` semantics, in numpy (docs/sensing.md#imu).

Frames: world ENU (z up), base/sensor FLU (sensor axes aligned with the base axes). The accelerometer output
keeps MATLAB's sign, i.e. **minus** the specific force: a level IMU at rest reads ``[0, 0, -9.81]`` m/s^2.
Use :func:`specific_force` to get the physical specific force ``a_m`` an estimator needs
(docs/sensing.md#accelerometer-sign). Not modelled (zero in the paper's table): temperature terms and the
gyroscope's acceleration bias.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.conventions import GRAVITY, Matrix, Vector
from aeroarm.sensors.config import IMUConfig, TriadParams
from aeroarm.sensors.encoders import quantize

DRAWS_PER_TRIAD = 9
"""Standard normals per triad and sample: bias instability, white noise, random walk (3 axes each)."""


def specific_force(accel_reading: ArrayLike) -> NDArray[np.float64]:
    """Physical specific force ``a_m = R^T (pddot + g e3)`` [m/s^2, body] from a MATLAB-sign reading: ``-y``."""
    return -np.asarray(accel_reading, dtype=float)


class Triad:
    """One sensor triad: bulk model, bias instability (IIR), white noise, random walk, saturation, quantisation.

    Stateful across calls (filter and random-walk states start at zero, never reset),
    docs/sensing.md#per-sample-algorithm.
    """

    def __init__(self, params: TriadParams, rate_hz: float) -> None:
        bandwidth = rate_hz / 2.0 if params.noise_type == "double-sided" else rate_hz
        tau_c = 2.0 / rate_hz  # MATLAB's hard-coded correlation time
        self._sig_bi = math.sqrt(2.0 / (rate_hz * tau_c)) * params.bias_instability  # factor is exactly 1
        self._sig_w = math.sqrt(bandwidth) * params.noise_density
        self._sig_rw = params.random_walk / math.sqrt(bandwidth)
        self._gain = np.asarray(params.axes_misalignment, dtype=float) / 100.0
        self._bias = np.asarray(params.constant_bias, dtype=float)
        self._range = params.measurement_range
        self._draw_scale = np.repeat([self._sig_bi, self._sig_w, self._sig_rw], 3)  # per column of the draws
        self._resolution = params.resolution
        n = max(len(params.bias_instability_numerator), len(params.bias_instability_denominator))
        a0 = params.bias_instability_denominator[0]
        self._b = np.zeros(n)
        self._a = np.zeros(n)
        self._b[: len(params.bias_instability_numerator)] = np.asarray(params.bias_instability_numerator) / a0
        self._a[: len(params.bias_instability_denominator)] = np.asarray(params.bias_instability_denominator) / a0
        self._bi_state = np.zeros((n - 1, 3))  # direct-form II transposed delay line, one column per axis
        self._rw_state = np.zeros(3)

    def _bias_instability(self, x: Matrix) -> Matrix:
        """MATLAB ``filter(num, den, x, zi)`` along axis 0 (DF-II transposed), keeping the state."""
        b, a, z = self._b.tolist(), self._a.tolist(), self._bi_state
        if z.shape[0] == 0:
            return b[0] * x
        last = z.shape[0] - 1
        y = np.empty_like(x)
        for k in range(x.shape[0]):
            xk = x[k]
            yk = b[0] * xk + z[0]
            for i in range(last):
                z[i] = b[i + 1] * xk + z[i + 1] - a[i + 1] * yk
            z[last] = b[last + 1] * xk - a[last + 1] * yk
            y[k] = yk
        return y

    def simulate(self, ideal: Matrix, draws: Matrix) -> Matrix:
        """Readings for ideal sensor-frame inputs ``ideal`` (T, 3), given standard normals ``draws`` (T, 9)."""
        scaled = draws * self._draw_scale  # bias instability, white noise, random-walk increments
        y = ideal @ self._gain.T + self._bias
        y = y + self._bias_instability(scaled[:, 0:3])
        y = y + scaled[:, 3:6]
        random_walk = self._rw_state + np.add.accumulate(scaled[:, 6:9], axis=0)  # cumulative sum
        self._rw_state = random_walk[-1].copy()
        y = y + random_walk
        if math.isfinite(self._range):  # saturate first (docs/sensing.md#noise-terms) ...
            y = np.minimum(np.maximum(y, -self._range), self._range)
        return quantize(y, self._resolution)  # ... then quantise


class IMU:
    """Accelerometer + gyroscope at ``config.rate_hz``; every random draw comes from ``rng``.

    Per sample, 18 standard normals are drawn (9 accelerometer, then 9 gyroscope), so one call of
    :meth:`measure_sequence` over T samples gives exactly the readings of T calls of :meth:`measure`.
    """

    def __init__(self, config: IMUConfig, rng: np.random.Generator) -> None:
        self.config = config
        self.dt: float = 1.0 / config.rate_hz
        self._rng = rng
        self._accel = Triad(config.accelerometer, config.rate_hz)
        self._gyro = Triad(config.gyroscope, config.rate_hz)
        self._mount = np.asarray(config.mount_position, dtype=float)
        self._mounted_off_centre = bool(np.any(self._mount))

    def measure(
        self,
        rotation: ArrayLike,
        angular_velocity_body: ArrayLike,
        linear_acceleration_world: ArrayLike,
        angular_acceleration_body: ArrayLike | None = None,
    ) -> tuple[Vector, Vector]:
        """One sample; see :meth:`measure_sequence` (same arguments without the leading time axis)."""
        accel, gyro = self.measure_sequence(
            np.asarray(rotation, dtype=float)[None],
            np.asarray(angular_velocity_body, dtype=float)[None],
            np.asarray(linear_acceleration_world, dtype=float)[None],
            None if angular_acceleration_body is None else np.asarray(angular_acceleration_body, dtype=float)[None],
        )
        return accel[0], gyro[0]

    def measure_sequence(
        self,
        rotations: ArrayLike,
        angular_velocities_body: ArrayLike,
        linear_accelerations_world: ArrayLike,
        angular_accelerations_body: ArrayLike | None = None,
    ) -> tuple[Matrix, Matrix]:
        """Readings for T consecutive samples.

        Args:
            rotations: (T, 3, 3) base-to-world rotations R.
            angular_velocities_body: (T, 3) base angular velocity omega_B in the base frame [rad/s]; fed to
                the gyro model directly (docs/sensing.md#orientation-and-rate-inputs: never rotate it twice).
            linear_accelerations_world: (T, 3) acceleration pddot_B of the base origin (CoM), world [m/s^2].
            angular_accelerations_body: (T, 3) omegadot_B, base frame [rad/s^2]; only matters with a nonzero
                mount offset r, where the accelerometer sees pddot_B + R (omegadot x r + omega x (omega x r)).

        Returns:
            ``(accel, gyro)``, each (T, 3) in the sensor (= base) frame: ``accel`` in MATLAB sign,
            ``-(specific force)`` [m/s^2]; ``gyro`` [rad/s].
        """
        r = np.asarray(rotations, dtype=float)
        w = np.asarray(angular_velocities_body, dtype=float)
        a = np.asarray(linear_accelerations_world, dtype=float)
        n_samples = r.shape[0]
        # Specific force at the base origin, base frame: R^T (pddot + g e3).
        force = np.einsum("tji,tj->ti", r, a + np.array([0.0, 0.0, GRAVITY]))
        if self._mounted_off_centre:
            wd = np.zeros_like(w) if angular_accelerations_body is None else np.asarray(
                angular_accelerations_body, dtype=float
            )
            force = force + np.cross(wd, self._mount) + np.cross(w, np.cross(w, self._mount))
        draws = self._rng.standard_normal((n_samples, 2 * DRAWS_PER_TRIAD))
        accel = self._accel.simulate(-force, draws[:, :DRAWS_PER_TRIAD])  # MATLAB: x = -acc + g_vec (ENU)
        gyro = self._gyro.simulate(w, draws[:, DRAWS_PER_TRIAD:])
        return accel, gyro
