"""Value types shared by the input schemas (scenario, airframe, controller, sensors, estimator).

A number in an input file is a number: not a boolean and not a numeric string (pydantic would otherwise turn
``true`` into 1.0 and ``'1'`` into 1.0), finite (the models set ``allow_inf_nan=False``), and of a size an SI
input can have: |x| <= ``MAX_MAGNITUDE``. A flag is ``true`` or ``false``, not ``'yes'``, ``1`` or ``'on'``.
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Union

from pydantic import AfterValidator, Discriminator, Field, Tag

from aeroarm.errors import UNKNOWN_TYPE

MAX_MAGNITUDE = 1e9


def _bounded(value: float) -> float:
    if abs(value) > MAX_MAGNITUDE:
        raise ValueError(f"{value:.3g} is beyond {MAX_MAGNITUDE:.0e} in magnitude, not a plausible SI value")
    return value


Real = Annotated[float, Field(strict=True), AfterValidator(_bounded)]
"""A finite float (an integer is accepted) of magnitude at most MAX_MAGNITUDE."""
Count = Annotated[int, Field(strict=True)]
"""An integer (not a boolean, not a float)."""
Flag = Annotated[bool, Field(strict=True)]
"""A boolean: YAML ``true`` or ``false`` (not a string, not a number)."""
Vec3 = tuple[Real, Real, Real]
"""Three reals: a vector [x, y, z] in the frame its field names."""


def _positive(values: tuple[float, ...]) -> tuple[float, ...]:
    if any(v <= 0.0 for v in values):
        raise ValueError(f"every entry must be positive, got {list(values)}")
    return values


PositiveVec3 = Annotated[tuple[Real, Real, Real], AfterValidator(_positive)]
"""Three positive reals: per-axis gains, half-sizes."""


def _plain(name: str) -> str:
    if not PLAIN_NAME.fullmatch(name):
        raise ValueError(f"expected a plain name (letters, digits, '.', '_', '-'; a letter or digit first: it names a "
                         f"folder), got {name!r}")
    return name


PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
PlainName = Annotated[str, Field(strict=True), AfterValidator(_plain)]
"""A name that is also a folder's: ``runs/NAME``, ``campaigns/NAME`` (no separator, no ``..``, not absolute)."""


def tagged_union(branches: dict[str, type], default: str | None = None) -> Any:
    """A section chosen by its ``type`` field: validated as ``branches[type]`` (``default`` when ``type`` is not
    given). An unknown type is one error of kind :data:`~aeroarm.errors.UNKNOWN_TYPE` listing the known ones; the
    branch appears in an error's location as ``type=NAME``, which
    :func:`aeroarm.errors.describe_validation_error` leaves out of the field's name."""

    def tag(value: Any) -> str | None:
        kind = value.get("type", default) if isinstance(value, dict) else getattr(value, "type", None)
        return f"type={kind}" if kind in branches else None

    return Annotated[
        Union[tuple(Annotated[model, Tag(f"type={kind}")] for kind, model in branches.items())],  # type: ignore[misc]
        Discriminator(tag, custom_error_type=UNKNOWN_TYPE, custom_error_message=f"expected one of {', '.join(branches)}"),
    ]
