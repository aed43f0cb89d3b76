"""Run health: when a run has lost tracking, what it warns about, and the pre-flight hover margin.

A run that finishes without losing tracking but outside its limits (a commanded rotor thrust or joint torque
beyond its range, or a measured joint angle beyond its limits) is ``failed``: it did not do what was asked within
its limits.

Errors are on the true state against the reference (base position in the world frame and end effector in the
base frame, Euclidean norms [m]; yaw, wrapped, absolute [rad]), sampled at the control rate. A run is ``lost``
when an error stays above its ``lost_*`` threshold for ``lost_after_s`` without a break (the run stops there),
or is above it when the run ends. A run that finishes warns when an error peaked above its ``warn_*``
threshold, or when a rotor sat at a thrust bound on more than ``warn_saturation_fraction`` of the control steps.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from aeroarm.robot.description import RobotDescription
from aeroarm.schema import Real

AT_BOUND_TOLERANCE_N = 1e-6
"""A commanded rotor thrust within this of a bound [N] counts as saturated."""
VIOLATION_TOLERANCE = 1e-6
"""A commanded rotor thrust [N] or joint torque [N m] beyond its limit by more than this, or a measured joint angle
beyond its range by more than this [rad], is a violation: the run did not stay within its limits."""
LIMITS = ("thrust", "joint_torque", "joint_position")


TRACKED = (
    ("base position", "base_error_m", "m"),
    ("end-effector position", "ee_error_m", "m"),
    ("yaw", "yaw_error_rad", "rad"),
)
"""(what, the suffix of its ``health`` fields, unit) of each error the health checks watch."""


class HealthConfig(BaseModel):
    """Thresholds of the ``health`` section of a scenario (SI units)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    lost_base_error_m: Real = Field(0.5, gt=0.0)
    lost_ee_error_m: Real = Field(0.15, gt=0.0)
    lost_yaw_error_rad: Real = Field(1.0, gt=0.0)
    lost_after_s: Real = Field(1.0, gt=0.0)
    contact_lost_after_s: Real = Field(0.5, gt=0.0)
    """A contact loss (docs/contact.md) lasting longer than this ends the run ``lost``."""
    warn_base_error_m: Real = Field(0.15, gt=0.0)
    warn_ee_error_m: Real = Field(0.05, gt=0.0)
    warn_yaw_error_rad: Real = Field(0.75, gt=0.0)
    warn_saturation_fraction: Real = Field(0.05, ge=0.0, le=1.0)
    recovery_base_error_m: Real = Field(0.05, gt=0.0)
    recovery_ee_error_m: Real = Field(0.01, gt=0.0)
    """The band a disturbance's recovery time is measured to (metrics ``disturbances``): base and end-effector
    errors back below these and staying there until the next disturbance or the end of the run. The defaults
    sit above the undisturbed tracking error of both profiles on s2-tracking (peaks 33 / 9 mm base, 5.6 / 3.2
    mm end effector, paper / tuned)."""
    hover_margin: Real = Field(0.1, ge=0.0, lt=0.5)
    """Pre-flight: the static-hover thrust of every rotor must lie inside the thrust range shrunk by this
    fraction of its width at each end (and the static joint torques inside this fraction of their limits)."""

    @model_validator(mode="after")
    def _warn_below_lost(self):
        for _, key, unit in TRACKED:
            warn, lost = getattr(self, f"warn_{key}"), getattr(self, f"lost_{key}")
            if warn > lost:
                raise ValueError(f"warn_{key} ({warn} {unit}) must not exceed lost_{key} ({lost} {unit})")
        return self

    def lost_thresholds(self) -> tuple[float, ...]:
        """The ``lost_*`` thresholds in the order of :data:`TRACKED`."""
        return tuple(getattr(self, f"lost_{key}") for _, key, _ in TRACKED)


def violation_masks(robot: RobotDescription, thrusts: np.ndarray, torques: np.ndarray,
                    q: np.ndarray) -> dict[str, np.ndarray]:
    """Per control step (rows of the arrays) and per limit of :data:`LIMITS`: whether a commanded rotor thrust, a
    commanded joint torque or a measured joint angle is beyond its limit by more than VIOLATION_TOLERANCE."""
    airframe, tol = robot.airframe, VIOLATION_TOLERANCE
    return {
        "thrust": _any_along_last((thrusts > airframe.thrust_max + tol) | (thrusts < airframe.thrust_min - tol)),
        "joint_torque": _any_along_last(np.abs(torques) > robot.torque_max + tol),
        "joint_position": _any_along_last((q > robot.q_max + tol) | (q < robot.q_min - tol)),
    }


def _any_along_last(mask: np.ndarray) -> np.ndarray:
    return np.logical_or.reduce(mask, axis=-1)


class LimitMonitor:
    """Online count of the control steps that violate a limit (:func:`violation_masks`), and the first time."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self.steps = dict.fromkeys(LIMITS, 0)
        self.first: dict[str, float] = {}

    def update(self, t: float, thrusts: np.ndarray, torques: np.ndarray, q: np.ndarray) -> None:
        for limit, violated in violation_masks(self.robot, thrusts, torques, q).items():
            if violated:
                self.steps[limit] += 1
                self.first.setdefault(limit, t)

    def cause(self) -> str | None:
        """Why a run that finished is not ``ok`` for its limits ("t = FIRST s: ..."), or None."""
        if not self.first:
            return None
        first = min(self.first.values())
        broken = ", ".join(f"{limit} limit exceeded on {self.steps[limit]} control steps from "
                           f"t = {self.first[limit]:.3f} s" for limit in LIMITS if limit in self.first)
        return f"t = {first:.3f} s: outside the limits: {broken}"


class TrackingMonitor:
    """Online loss-of-tracking detector: feed it every control step's errors (in the order of :data:`TRACKED`)."""

    def __init__(self, config: HealthConfig) -> None:
        self.thresholds = config.lost_thresholds()
        self.window = config.lost_after_s
        self._since: list[float | None] = [None] * len(TRACKED)
        self._peak = [0.0] * len(TRACKED)
        self._now = [0.0] * len(TRACKED)

    def update(self, t: float, errors: tuple[float, ...]) -> str | None:
        """None while tracking holds; otherwise the cause (which error, how large, since when)."""
        for i, ((what, _, unit), error, threshold) in enumerate(zip(TRACKED, errors, self.thresholds)):
            self._now[i] = error
            if not error > threshold:
                self._since[i], self._peak[i] = None, 0.0
                continue
            since = self._since[i] = t if self._since[i] is None else self._since[i]
            self._peak[i] = max(self._peak[i], error)
            if t - since >= self.window - 1e-9:
                return (f"tracking lost: {what} error above {threshold} {unit} for {self.window} s since "
                        f"t = {since:.3f} s ({error:.3f} {unit} now, peak {self._peak[i]:.3f} {unit})")
        return None

    def finish(self) -> str | None:
        """At the end of the run: the cause when an error is above its threshold there (the window cut short)."""
        for (what, _, unit), since, now, threshold in zip(TRACKED, self._since, self._now, self.thresholds):
            if since is not None:
                return (f"tracking lost: {what} error above {threshold} {unit} at the end of the run (since "
                        f"t = {since:.3f} s; {now:.3f} {unit} at the end)")
        return None


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index pairs of the True stretches of a boolean array."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def error_warning(what: str, time: np.ndarray, error: np.ndarray, threshold: float, unit: str) -> str | None:
    """A warning when ``error`` (per control step) peaked above ``threshold``: peak, when, how long above."""
    above = error > threshold
    if not above.any():
        return None
    peak = int(np.argmax(error))
    dt = float(time[1] - time[0]) if time.size > 1 else 0.0
    stretches = _runs(above)
    return (f"{what} error peaked at {error[peak]:.3f} {unit} at t = {time[peak]:.2f} s (above {threshold} {unit} "
            f"for {dt * int(above.sum()):.2f} s in all, first at t = {time[stretches[0][0]]:.2f} s)")


def rotors_at_bound(thrusts: np.ndarray, thrust_min: float, thrust_max: float,
                    efficiencies: np.ndarray | None = None) -> np.ndarray:
    """Per rotor (entries of ``thrusts`` [N]): whether its commanded thrust is at a bound (within
    AT_BOUND_TOLERANCE_N). A lost rotor (``efficiencies`` 0) does not count: its command moves nothing."""
    at = (thrusts >= thrust_max - AT_BOUND_TOLERANCE_N) | (thrusts <= thrust_min + AT_BOUND_TOLERANCE_N)
    if efficiencies is not None:
        at &= efficiencies > 0.0
    return at


def rotor_at_bound(thrusts: np.ndarray, thrust_min: float, thrust_max: float,
                   efficiencies: np.ndarray | None = None) -> np.ndarray:
    """Per control step (rows of ``thrusts`` [N]): whether some working rotor's commanded thrust is at a bound."""
    return np.any(rotors_at_bound(thrusts, thrust_min, thrust_max, efficiencies), axis=-1)


def saturation_warning(time: np.ndarray, thrusts: np.ndarray, thrust_min: float, thrust_max: float,
                       fraction: float, efficiencies: np.ndarray | None = None) -> str | None:
    """A warning when some working rotor's commanded thrust [N] sat at a bound on more than ``fraction`` of the
    steps."""
    at_bound = rotor_at_bound(thrusts, thrust_min, thrust_max, efficiencies)
    share = float(at_bound.mean()) if at_bound.size else 0.0
    if share <= fraction or not at_bound.any():
        return None
    start, end = max(_runs(at_bound), key=lambda run: run[1] - run[0])
    dt = float(time[1] - time[0]) if time.size > 1 else 0.0
    return (f"rotor thrust at a bound on {100 * share:.1f} % of control steps (longest {dt * (end - start):.2f} s "
            f"from t = {time[start]:.2f} s)")
