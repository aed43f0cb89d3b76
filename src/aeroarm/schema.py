"""Value types shared by the input schemas (scenario, airframe, controller, sensors, estimator).

A number in an input file is a number: not a boolean and not a numeric string (pydantic would otherwise turn
``true`` into 1.0 and ``'1'`` into 1.0), finite (the models set ``allow_inf_nan=False``), and of a size an SI
input can have: |x| <= ``MAX_MAGNITUDE``.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, Field

MAX_MAGNITUDE = 1e9


def _bounded(value: float) -> float:
    if abs(value) > MAX_MAGNITUDE:
        raise ValueError(f"{value:.3g} is beyond {MAX_MAGNITUDE:.0e} in magnitude, not a plausible SI value")
    return value


Real = Annotated[float, Field(strict=True), AfterValidator(_bounded)]
"""A finite float (an integer is accepted) of magnitude at most MAX_MAGNITUDE."""
Count = Annotated[int, Field(strict=True)]
"""An integer (not a boolean, not a float)."""
