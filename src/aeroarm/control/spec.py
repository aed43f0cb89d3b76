"""A scenario's ``controller`` section: the configuration class of each ``controller.type`` (the controllers
themselves are built by :mod:`aeroarm.control.factory`). Plain data: validating a scenario imports no model or
solver."""

from __future__ import annotations

from aeroarm.control.config import ControllerConfig
from aeroarm.control.geometric_config import GeometricConfig
from aeroarm.schema import tagged_union

CONFIGS: dict[str, type] = {"wbc-qp": ControllerConfig, "wbc-unconstrained": ControllerConfig,
                            "wbc-hqp": ControllerConfig, "geometric": GeometricConfig}
"""The configuration class of each ``controller.type``."""
CONTROLLER_TYPES = tuple(CONFIGS)


ControllerSpec = tagged_union(CONFIGS, default="wbc-qp")
"""The configuration of the section's ``type``. (The ``type=...`` tag is how pydantic names the branch in an
error's location; :func:`aeroarm.errors.describe_validation_error` reads it.)"""
