"""The time window every disturbance entry has: [t_start, t_end) in s, given by its end or by its length
``duration_s`` (so that a campaign can draw the start of a fixed-length push), open-ended when neither is given."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field, model_validator

from aeroarm.schema import Real


def window_end(t_start: float, t_end: float | None, duration_s: float | None) -> float:
    """The end [s] of a window given by its end or its length; +inf when neither is given."""
    if duration_s is not None:
        return float(t_start) + float(duration_s)
    return math.inf if t_end is None else float(t_end)


class Window(BaseModel):
    """Active for t_start <= t < t_end [s] (scenario time), t_end = t_start + ``duration_s`` when the length is
    given instead; neither: until the end of the run."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    t_start: Real = Field(0.0, ge=0.0)
    t_end: Real | None = None
    duration_s: Real | None = Field(None, gt=0.0)

    @model_validator(mode="after")
    def _ordered(self):
        if self.t_end is not None and self.duration_s is not None:
            raise ValueError("give t_end or duration_s, not both")
        if self.t_end is not None and not self.t_end > self.t_start:
            raise ValueError(f"t_end ({self.t_end} s) must be after t_start ({self.t_start} s)")
        return self

    @property
    def end(self) -> float:
        """The end [s], or +inf when open-ended."""
        return window_end(self.t_start, self.t_end, self.duration_s)

    @property
    def finite_end(self) -> float | None:
        """The end [s], or None when open-ended."""
        return None if math.isinf(self.end) else self.end

    def active(self, t: float) -> bool:
        return self.t_start <= t < self.end

    def overlaps(self, other: Window) -> bool:
        return self.t_start < other.end and other.t_start < self.end
