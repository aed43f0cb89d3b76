"""State estimation: velocity-aided attitude observer and position/velocity complementary filter
(docs/estimation.md)."""

from aeroarm.estimation.attitude import (
    ACCEL_NORM_GUARD,
    AttitudeObserver,
    EstimatorConfig,
    NavigationFilter,
    check_gain_stability,
)
from aeroarm.estimation.position import GnssInnovation, PositionVelocityFilter

__all__ = [
    "ACCEL_NORM_GUARD",
    "AttitudeObserver",
    "check_gain_stability",
    "EstimatorConfig",
    "GnssInnovation",
    "NavigationFilter",
    "PositionVelocityFilter",
]
