"""A scenario's contact plan (docs/contact.md): which surface the tool touches, when and how.

Phases, in order: ``free`` (the scenario's references) until ``start_s``; ``approach``: the tool moves along the
surface's inward normal at ``approach_speed`` until the wrist F/T sensor's normal force exceeds ``detect_n``;
``contact``: the set force rises from the detection to ``force`` over ``ramp_s``, is held for ``hold_s`` and falls back
over ``ramp_s``, the tool held where it touched; ``release``: free motion again, the tool retreating ``retreat_m`` along the normal at
``approach_speed``; then ``free``. In contact a normal force below ``lost_n`` (hysteresis: ``lost_n`` < ``detect_n``)
is a contact loss; the tool re-approaches until it detects the surface again. SI units; the normal is the
surface's, as the controller believes it (the scenario's surface pose, not a campaign's drawn offset).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

from aeroarm.schema import Count, Real


class ContactPlan(BaseModel):
    """One touch of one surface (module docstring)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    surface: Count = Field(0, ge=0)
    """Index into the scenario's ``surfaces``: a plane or a box face the tool approaches along its normal."""
    start_s: Real = Field(ge=0.0)
    approach_speed: Real = Field(0.05, gt=0.0, le=1.0)
    """[m/s] of the approach and of the retreat."""
    approach_timeout_s: Real = Field(5.0, gt=0.0)
    """An approach that detects no contact within this time ends the run ``lost``."""
    force: Real = Field(gt=0.0)
    """[N] the normal force to hold."""
    ramp_s: Real = Field(2.0, ge=0.0)
    hold_s: Real = Field(gt=0.0)
    retreat_m: Real = Field(0.1, ge=0.0)
    detect_n: Real = Field(0.5, gt=0.0)
    """[N] a measured normal force above this is a touch."""
    lost_n: Real = Field(0.2, ge=0.0)
    """[N] in contact a measured normal force below this is a loss."""
    min_force: Real = Field(0.3, ge=0.0)
    """[N] the least normal force the controller plans in contact."""
    friction: Real | None = Field(None, gt=0.0)
    """The friction coefficient the controller assumes; null: the surface's."""

    @model_validator(mode="after")
    def _hysteresis(self):
        if not self.lost_n < self.detect_n:
            raise ValueError(f"lost_n ({self.lost_n} N) must be below detect_n ({self.detect_n} N): the hysteresis")
        if not self.min_force < self.force:
            raise ValueError(f"min_force ({self.min_force} N) must be below force ({self.force} N)")
        return self
