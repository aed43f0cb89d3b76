"""Run health: when a run has lost tracking, what it warns about, and the pre-flight hover margin.

Errors are on the true state against the reference (base position in the world frame, end effector in the base
frame, Euclidean norms [m]), sampled at the control rate. A run is ``lost`` when either error stays above its
``lost_*`` threshold for ``lost_after_s`` without a break; the run stops there. A run that finishes warns when
an error peaked above its ``warn_*`` threshold, or when a rotor sat at a thrust bound on more than
``warn_saturation_fraction`` of the control steps.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

AT_BOUND_TOLERANCE_N = 1e-6
"""A commanded rotor thrust within this of a bound [N] counts as saturated."""


class HealthConfig(BaseModel):
    """Thresholds of the ``health`` section of a scenario (SI units)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    lost_base_error_m: float = Field(0.5, gt=0.0)
    lost_ee_error_m: float = Field(0.15, gt=0.0)
    lost_after_s: float = Field(1.0, gt=0.0)
    warn_base_error_m: float = Field(0.15, gt=0.0)
    warn_ee_error_m: float = Field(0.05, gt=0.0)
    warn_saturation_fraction: float = Field(0.05, ge=0.0, le=1.0)
    hover_margin: float = Field(0.1, ge=0.0, lt=0.5)
    """Pre-flight: the static-hover thrust of every rotor must lie inside the thrust range shrunk by this
    fraction of its width at each end (and the static joint torques inside this fraction of their limits)."""

    @model_validator(mode="after")
    def _warn_below_lost(self):
        for what in ("base", "ee"):
            warn, lost = getattr(self, f"warn_{what}_error_m"), getattr(self, f"lost_{what}_error_m")
            if warn > lost:
                raise ValueError(f"warn_{what}_error_m ({warn} m) must not exceed lost_{what}_error_m ({lost} m)")
        return self


class TrackingMonitor:
    """Online loss-of-tracking detector: feed it every control step's errors."""

    def __init__(self, config: HealthConfig) -> None:
        self.config = config
        self._since: dict[str, float | None] = {"base": None, "end-effector": None}
        self._peak = {"base": 0.0, "end-effector": 0.0}

    def update(self, t: float, base_error_m: float, ee_error_m: float) -> str | None:
        """None while tracking holds; otherwise the cause (which error, how large, since when)."""
        c = self.config
        for name, error, threshold in (("base", base_error_m, c.lost_base_error_m),
                                       ("end-effector", ee_error_m, c.lost_ee_error_m)):
            if not error > threshold:
                self._since[name], self._peak[name] = None, 0.0
                continue
            since = self._since[name] = t if self._since[name] is None else self._since[name]
            self._peak[name] = max(self._peak[name], error)
            if t - since >= c.lost_after_s - 1e-9:
                return (f"tracking lost: {name} position error above {threshold} m for {c.lost_after_s} s "
                        f"since t = {since:.3f} s ({error:.3f} m now, peak {self._peak[name]:.3f} m)")
        return None


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index pairs of the True stretches of a boolean array."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def error_warning(name: str, time: np.ndarray, error: np.ndarray, threshold: float) -> str | None:
    """A warning when ``error`` [m] (per control step) peaked above ``threshold``: peak, when, how long above."""
    above = error > threshold
    if not above.any():
        return None
    peak = int(np.argmax(error))
    dt = float(time[1] - time[0]) if time.size > 1 else 0.0
    stretches = _runs(above)
    return (f"{name} position error peaked at {error[peak]:.3f} m at t = {time[peak]:.2f} s (above {threshold} m "
            f"for {dt * int(above.sum()):.2f} s in all, first at t = {time[stretches[0][0]]:.2f} s)")


def saturation_warning(time: np.ndarray, thrusts: np.ndarray, thrust_min: float, thrust_max: float,
                       fraction: float) -> str | None:
    """A warning when some rotor's commanded thrust [N] sat at a bound on more than ``fraction`` of the steps."""
    at_bound = np.any((thrusts >= thrust_max - AT_BOUND_TOLERANCE_N) | (thrusts <= thrust_min + AT_BOUND_TOLERANCE_N),
                      axis=1)
    share = float(at_bound.mean()) if at_bound.size else 0.0
    if share <= fraction or not at_bound.any():
        return None
    start, end = max(_runs(at_bound), key=lambda run: run[1] - run[0])
    dt = float(time[1] - time[0]) if time.size > 1 else 0.0
    return (f"rotor thrust at a bound on {100 * share:.1f} % of control steps (longest {dt * (end - start):.2f} s "
            f"from t = {time[start]:.2f} s)")
