"""Multi-set-point minimum-jerk (quintic) trajectories for a vector quantity of any dimension.

A trajectory starts at a value ``start`` and visits a sequence of set-points. Segment ``k`` moves from
the previous set-point to ``target_k`` over ``[t_start_k, t_end_k]`` along the minimum-jerk quintic

    x(t) = x_prev + (target_k - x_prev) s(tau),   tau = (t - t_start_k) / (t_end_k - t_start_k),
    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,

which has zero velocity and acceleration at both ends. Before the first segment, between segments and
after the last one the value holds. Time in s; the value's unit and frame are the caller's (see
:mod:`aeroarm.reference.tasks`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from aeroarm.conventions import Vector

TrajectorySample = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
"""(value, first time derivative, second time derivative)."""


def minimum_jerk(tau: ArrayLike) -> TrajectorySample:
    """s(tau), ds/dtau, d2s/dtau2 of the minimum-jerk profile for tau in [0, 1] (values not clipped)."""
    tau = np.asarray(tau, dtype=float)
    one_minus = 1.0 - tau
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * one_minus**2
    dds = 60.0 * tau * one_minus * (1.0 - 2.0 * tau)
    return s, ds, dds


@dataclass(frozen=True)
class Segment:
    """One move to ``target`` over ``[t_start, t_end]`` [s]."""

    target: Vector
    t_start: float
    t_end: float


SegmentLike = Segment | tuple[ArrayLike, float, float]


def _as_segment(segment: SegmentLike) -> Segment:
    if isinstance(segment, Segment):
        target, t_start, t_end = segment.target, segment.t_start, segment.t_end
    else:
        target, t_start, t_end = segment
    target_arr = np.atleast_1d(np.array(target, dtype=float))
    target_arr.setflags(write=False)
    return Segment(target_arr, float(t_start), float(t_end))


class QuinticTrajectory:
    """Piecewise minimum-jerk trajectory through set-points, value held between segments.

    ``start`` is a scalar or a 1-D array (dimension ``dim``); ``segments`` are :class:`Segment` or
    ``(target, t_start, t_end)`` tuples, time-ordered and non-overlapping (a segment may start exactly
    when the previous one ends).
    """

    def __init__(self, start: ArrayLike, segments: Sequence[SegmentLike] = ()) -> None:
        start_arr = np.atleast_1d(np.array(start, dtype=float))
        if start_arr.ndim != 1 or not np.all(np.isfinite(start_arr)):
            raise ValueError(f"start must be a finite scalar or 1-D array, got {start!r}")
        start_arr.setflags(write=False)
        segs = tuple(_as_segment(s) for s in segments)
        previous_end = -np.inf
        for k, seg in enumerate(segs):
            if seg.target.shape != start_arr.shape:
                raise ValueError(
                    f"segment {k}: target has shape {seg.target.shape}, expected {start_arr.shape}"
                )
            if not (np.all(np.isfinite(seg.target)) and np.isfinite(seg.t_start) and np.isfinite(seg.t_end)):
                raise ValueError(f"segment {k}: target and times must be finite")
            if not seg.t_end > seg.t_start:
                raise ValueError(f"segment {k}: t_end ({seg.t_end} s) must be > t_start ({seg.t_start} s)")
            if seg.t_start < previous_end:
                raise ValueError(
                    f"segment {k}: starts at {seg.t_start} s, before segment {k - 1} ends at {previous_end} s"
                )
            previous_end = seg.t_end
        self.start: Vector = start_arr
        self.segments: tuple[Segment, ...] = segs
        # waypoints[k] is the value at the start of segment k, waypoints[k + 1] at its end.
        self._waypoints = np.vstack([start_arr, *(s.target for s in segs)])
        self._t_start = np.array([s.t_start for s in segs])
        self._duration = np.array([s.t_end - s.t_start for s in segs])

    @property
    def dim(self) -> int:
        """Dimension of the value."""
        return int(self.start.shape[0])

    def evaluate(self, t: ArrayLike) -> TrajectorySample:
        """Value, first and second time derivative at time(s) ``t`` [s].

        A scalar ``t`` gives three arrays of shape ``(dim,)``; an array of shape ``(N,)`` gives ``(N, dim)``.
        Derivatives are the exact analytic ones (per s, per s^2).
        """
        t_arr = np.asarray(t, dtype=float)
        if t_arr.ndim > 1:
            raise ValueError(f"t must be a scalar or a 1-D array, got shape {t_arr.shape}")
        times = np.atleast_1d(t_arr)
        if not self.segments:
            value = np.broadcast_to(self.start, (times.size, self.dim)).copy()
            zeros = np.zeros_like(value)
            result: TrajectorySample = (value, zeros, zeros.copy())
        else:
            # Index of the last segment that has started; times before the first one use segment 0
            # at tau = 0, and times after a segment's end use tau = 1 (hold at its target).
            k = np.clip(np.searchsorted(self._t_start, times, side="right") - 1, 0, len(self.segments) - 1)
            duration = self._duration[k]
            tau = np.clip((times - self._t_start[k]) / duration, 0.0, 1.0)
            s, ds, dds = minimum_jerk(tau)
            delta = self._waypoints[k + 1] - self._waypoints[k]
            result = (
                self._waypoints[k] + delta * s[:, None],
                delta * (ds / duration)[:, None],
                delta * (dds / duration**2)[:, None],
            )
        if t_arr.ndim == 0:
            return result[0][0], result[1][0], result[2][0]
        return result
