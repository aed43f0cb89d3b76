"""Wind: a mean wind, discrete 1 − cos gusts and Dryden turbulence (MIL-F-8785C) (docs/disturbances.md#wind); the
drag it causes is the airframe's, :mod:`aeroarm.world.air`.

Air velocities are in the world frame (ENU) [m/s]; a :class:`WindField` precomputes one run's series at the
physics step so that :meth:`WindField.velocity` is a lookup.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator

from aeroarm.conventions import E1, E3, Matrix, Vector
from aeroarm.schema import Flag, Real, Vec3
from aeroarm.world.effect import Effect, EffectContext
from aeroarm.world.entry import Entry
from aeroarm.world.window import window_end

if TYPE_CHECKING:
    from aeroarm.world.plant_access import PlantAccess

FOOT = 0.3048
"""[m]"""
KNOT = 1852.0 / 3600.0
"""[m/s]"""
W20_KNOTS = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
"""Wind speed at 20 ft [kn] of each turbulence intensity (MIL-HDBK-1797 low-altitude model)."""
ALTITUDE_RANGE_FT = (10.0, 1000.0)
"""The low-altitude model's altitudes [ft]: below 10 ft the spec uses 10 ft; above 1000 ft aeroarm keeps the
1000 ft values (the spec blends into its medium/high-altitude model, which aeroarm does not implement)."""
MIN_AIRSPEED = 1.0
"""Floor [m/s] of the default airspeed (the norm of the mean wind) that carries the frozen turbulence field."""
NOISE_INTENSITY = math.pi
"""Intensity q of the filters' white noise, E[η(t) η(t')] = q δ(t − t'): a one-sided PSD of 1 per rad/s, the
MIL-F-8785C convention in which |H(jω)|² is the one-sided PSD Φ(ω) with ∫₀^∞ Φ dω = σ²."""


class Gust(BaseModel):
    """A discrete 1 − cos gust (MIL-F-8785C): ``amplitude``/2 (1 − cos(2π (t − t_start)/duration_s)) on
    [t_start, t_start + duration_s), zero elsewhere; its peak, ``amplitude``, is at mid-duration."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, use_attribute_docstrings=True)
    t_start: Real = Field(ge=0.0)
    """Onset [s], absolute scenario time."""
    duration_s: Real = Field(gt=0.0)
    """Length of the gust [s]."""
    amplitude: Vec3
    """Peak air velocity [m/s, world ENU]."""


class Turbulence(BaseModel):
    """Dryden turbulence, MIL-F-8785C / MIL-HDBK-1797 low-altitude intensities and scale lengths."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, use_attribute_docstrings=True)
    intensity: Literal["light", "moderate", "severe"] = "light"
    """W20 = 15, 30, 45 kn; σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4 (h in ft)."""
    sigma: Vec3 | None = None
    """Override of (σ_u, σ_v, σ_w) [m/s] (along-wind, cross-wind, vertical); null: from ``intensity``."""
    altitude_m: Real | None = Field(None, ge=0.0)
    """Altitude h [m] of the scale lengths and intensities; null: the vehicle's initial altitude."""
    airspeed_m_s: Real | None = Field(None, gt=0.0)
    """Speed V [m/s] at which the frozen field passes the vehicle; null: |mean| floored at 1 m/s."""

    @field_validator("sigma")
    @classmethod
    def _non_negative(cls, value: tuple[float, float, float] | None) -> tuple[float, float, float] | None:
        if value is not None and min(value) < 0.0:
            raise ValueError(f"intensities must be non-negative, got {list(value)}")
        return value

    def scales(self, altitude_m: float) -> tuple[Vector, Vector]:
        """(σ_u, σ_v, σ_w) [m/s] and (L_u, L_v, L_w) [m] at ``altitude_m`` [m] (clamped to 10–1000 ft)."""
        h = min(max(altitude_m / FOOT, ALTITUDE_RANGE_FT[0]), ALTITUDE_RANGE_FT[1])
        ratio = 0.177 + 0.000823 * h
        sigma_w = 0.1 * W20_KNOTS[self.intensity] * KNOT
        sigma = np.array([sigma_w / ratio**0.4, sigma_w / ratio**0.4, sigma_w])
        if self.sigma is not None:
            sigma = np.array(self.sigma, dtype=float)
        length = FOOT * np.array([h / ratio**1.2, h / ratio**1.2, h])
        return sigma, length


class Wind(Entry):
    """Air velocity mean + gusts + turbulence [m/s, world] while the window is active, zero outside."""

    model_config = ConfigDict(use_attribute_docstrings=True)
    type: Literal["wind"] = "wind"
    """Selects this disturbance."""
    exclusive = ("wind", "one wind at a time (put gusts in its gusts list)")
    mean: Vec3 = (0.0, 0.0, 0.0)
    """Mean wind, the velocity of the air [m/s, world ENU] (the direction it blows towards)."""
    gusts: list[Gust] = []
    """Discrete gusts added to the mean; each must lie inside the window."""
    turbulence: Turbulence | None = None
    """Dryden turbulence added to the mean; null: none."""
    on_links: Flag = False
    """Drag on the arm links (airframe ``drag.link_area_coefficients``) as well as on the base."""

    @field_validator("gusts")
    @classmethod
    def _inside_window(cls, gusts: list[Gust], info: ValidationInfo) -> list[Gust]:
        t_start = info.data.get("t_start")
        end = window_end(t_start or 0.0, info.data.get("t_end"), info.data.get("duration_s"))
        for k, gust in enumerate(gusts):
            if t_start is not None and not (t_start <= gust.t_start and gust.t_start + gust.duration_s <= end):
                raise ValueError(f"gust {k} spans [{gust.t_start}, {gust.t_start + gust.duration_s}] s, outside "
                                 f"the window [{t_start}, {end}) s")
        return gusts


    def effect(self, context: EffectContext) -> Effect:
        return WindEffect(self, WindField(self, context.rng("wind"), context.dt, context.duration_s,
                                          context.altitude_m))


class WindEffect(Effect):
    """The air velocity of one wind entry over its window (the sample at the physics step's start); the drag of
    the airframe in it is the world's (:mod:`aeroarm.world.air`)."""

    on_plant = True
    moves_air = True

    def __init__(self, entry: Wind, field: WindField) -> None:
        self.entry, self.field = entry, field

    def act(self, plant: PlantAccess, t: float) -> None:
        if self.entry.active(t):
            plant.add_air_velocity(self.field.velocity(plant.time), on_links=self.entry.on_links)


class WindField:
    """One run's air velocity [m/s, world], sampled at the physics step ``dt`` [s] over [0, duration_s]."""

    times: Vector
    """Sample times k dt [s]."""
    series: Matrix
    """Air velocity [m/s, world] at each sample time, (N, 3), read-only."""
    on_links: bool
    """Whether the arm links feel the wind too."""

    def __init__(self, wind: Wind, rng: np.random.Generator, dt: float, duration_s: float,
                 altitude_m: float) -> None:
        """``rng``: the entry's stream (``seeding.rng(seed, "wind", entry)``); ``altitude_m``: the vehicle's
        initial altitude [m], used when the turbulence gives none."""
        if not (dt > 0.0 and duration_s >= 0.0):
            raise ValueError(f"expected dt > 0 and duration_s >= 0, got dt={dt}, duration_s={duration_s}")
        times = np.arange(round(duration_s / dt) + 1) * dt
        mean = np.array(wind.mean, dtype=float)
        air = np.broadcast_to(mean, (times.size, 3)).copy()
        for gust in wind.gusts:
            phase = (times - gust.t_start) / gust.duration_s
            shape = np.where((phase >= 0.0) & (phase < 1.0), 0.5 * (1.0 - np.cos(2.0 * np.pi * phase)), 0.0)
            air += shape[:, None] * np.array(gust.amplitude, dtype=float)
        if wind.turbulence is not None:
            turbulence = wind.turbulence
            height = altitude_m if turbulence.altitude_m is None else turbulence.altitude_m
            airspeed = (max(float(np.linalg.norm(mean)), MIN_AIRSPEED) if turbulence.airspeed_m_s is None
                        else turbulence.airspeed_m_s)
            sigma, length = turbulence.scales(height)
            air += (turbulence_axes(mean) @ dryden_series(sigma, length, airspeed, dt, times.size, rng)).T
        tol = 1e-9 * dt  # a sample within this of a window edge is on it
        active = (times >= wind.t_start - tol) & (times < wind.end - tol)
        air[~active] = 0.0
        air.setflags(write=False)
        self.times, self.series, self.on_links = times, air, wind.on_links
        self._rate = 1.0 / dt
        self._last = times.size - 1

    def velocity(self, t: float) -> Vector:
        """Air velocity [m/s, world] at time ``t`` [s]: sample round(t/dt), clipped to the series (read-only)."""
        return self.series[min(max(int(round(t * self._rate)), 0), self._last)]


def turbulence_axes(mean: ArrayLike) -> Matrix:
    """Columns: the along-wind (horizontal, along the mean wind; world x when it has no horizontal part),
    cross-wind (horizontal, to its left) and vertical axes in world ENU."""
    horizontal = np.array([mean[0], mean[1], 0.0], dtype=float)
    norm = float(np.linalg.norm(horizontal))
    along = horizontal / norm if norm > 0.0 else E1
    return np.column_stack([along, np.cross(E3, along), E3])


def dryden_series(sigma: Vector, length: Vector, airspeed: float, dt: float, n: int,
                  rng: np.random.Generator) -> Matrix:
    """``n`` samples at ``dt`` [s] of stationary Dryden turbulence, rows (u, v, w) [m/s], (3, n), with
    intensities ``sigma`` [m/s], scale lengths ``length`` [m] and airspeed [m/s]: the filters' exact
    discretisation, started from their stationary distribution, so that every sample has the continuous
    covariance. The draws are taken sample by sample, so a longer series starts with the shorter one; the
    arrays are then state-major (one row per state), which keeps the products cheap."""
    from scipy.linalg import block_diag, solve_continuous_lyapunov  # here: a scenario's schema imports no scipy

    blocks = [_shaping_filter(s, lg, airspeed, order) for s, lg, order in zip(sigma, length, (1, 2, 2))]
    a, b, c = (block_diag(*parts) for parts in zip(*blocks))
    spread = NOISE_INTENSITY * b @ b.T
    phi, noise = _discretise(a, spread, dt)
    stationary = solve_continuous_lyapunov(a, -spread)
    draws = np.ascontiguousarray(rng.standard_normal((n, a.shape[0])).T)  # sample-major: a longer run extends
    kicks = _square_root(noise) @ draws
    kicks[:, 0] = _square_root(stationary) @ draws[:, 0]
    return c @ _propagate(phi, kicks)


def _shaping_filter(sigma: float, length: float, airspeed: float, order: int) -> tuple[Matrix, Matrix, Matrix]:
    """(A, B, C) of H_u = σ √(2L/(πV)) / (1 + T s) (order 1) or H_v,w = σ √(L/(πV)) (1 + √3 T s)/(1 + T s)²
    (order 2), T = L/V, realised as a cascade of first-order lags (A lower bidiagonal)."""
    lag = length / airspeed
    a = (np.eye(order, k=-1) - np.eye(order)) / lag
    b = np.eye(order, 1) / lag
    if order == 1:
        c = sigma * math.sqrt(2.0 * length / (math.pi * airspeed)) * np.ones((1, 1))
    else:  # y = K (x2 + √3 T x2'), x2' = (x1 − x2)/T
        c = sigma * math.sqrt(length / (math.pi * airspeed)) * np.array([[math.sqrt(3.0), 1.0 - math.sqrt(3.0)]])
    return a, b, c


def _discretise(a: Matrix, spread: Matrix, dt: float) -> tuple[Matrix, Matrix]:
    """Φ = e^(A dt) and Q = ∫₀^dt e^(A s) W e^(Aᵀ s) ds (W = ``spread``) by Van Loan's method over dt/2^k,
    doubled k times (Q(2h) = Φ(h) Q(h) Φ(h)ᵀ + Q(h)) to keep e^(−A h) in the block exponential tame."""
    steps = max(0, math.ceil(math.log2(max(dt * np.abs(a).max(), 1e-300))))
    h, n = dt / 2**steps, a.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n], block[:n, n:], block[n:, n:] = -a, spread, a.T
    from scipy.linalg import expm

    exponential = expm(block * h)
    phi = exponential[n:, n:].T
    noise = phi @ exponential[:n, n:]
    for _ in range(steps):
        noise = phi @ noise @ phi.T + noise
        phi = phi @ phi
    return phi, 0.5 * (noise + noise.T)


def _square_root(covariance: Matrix) -> Matrix:
    """S with S Sᵀ = ``covariance`` (eigen-decomposition: robust where the covariance is nearly singular)."""
    values, vectors = np.linalg.eigh(covariance)
    return vectors * np.sqrt(np.clip(values, 0.0, None))


def _propagate(phi: Matrix, kicks: Matrix) -> Matrix:
    """States (one row each) x_0 = kicks_0, x_k = Φ x_(k−1) + kicks_k for lower-triangular Φ: state by
    state, each a first-order recursion (lfilter) driven by its kick and the earlier states' previous values."""
    from scipy.signal import lfilter  # here, not at import: scipy.signal costs a run ~0.8 s of start-up

    states = np.empty_like(kicks)
    for m in range(phi.shape[0]):
        drive = kicks[m].copy()
        drive[1:] += phi[m, :m] @ states[:m, :-1]
        states[m] = lfilter([1.0], [1.0, -phi[m, m]], drive)
    return states
