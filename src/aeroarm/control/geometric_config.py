"""The geometric baseline's configuration (``controller.type: geometric``, :mod:`aeroarm.control.geometric`):
gains as natural frequencies and damping ratios, the arm's IK and joint loop. Plain data: no model or solver is
imported with it."""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field

from aeroarm.control.config import DEFAULT_MARGIN, Triple
from aeroarm.conventions import GRAVITY
from aeroarm.schema import Real


class BaseGains(BaseModel):
    """Lee's position and attitude loops as natural frequencies [rad/s] and damping ratios [-].

    Defaults (default robot, 2.0 kg, 200 Hz control): the position loop critically damped at 2 rad/s in x and
    y (settling in ~2 s), where the attitude loop must first tilt the thrust; z acts on the thrust directly and
    is stiffer (3 rad/s) against the model's mass error, which this law has no integral to remove (the z
    offset scales as 1/w_z^2). The attitude loop at 18 rad/s (zeta 0.9) is 6-9 times faster than the position
    loop (the cascade's time-scale separation) with w_R dt = 0.09 at 200 Hz; on S2 it keeps the attitude error
    below 0.013 rad and flies unchanged with a 0.03 s rotor lag. Its x/y offset from the arm's model error
    scales as 1/w_R^2 (S2 base x RMSE 11, 7.8, 4.3 mm at 15, 18, 25 rad/s).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    position_frequency: Triple = (2.0, 2.0, 3.0)
    """w_x per world axis [rad/s]: k_x = m w_x^2 [N/m]."""
    position_damping: Triple = (1.0, 1.0, 1.0)
    """zeta_x per world axis [-]: k_v = 2 zeta_x m w_x [N s/m]."""
    attitude_frequency: Real = Field(18.0, gt=0.0)
    """w_R [rad/s]: k_R = w_R^2 J [N m/rad]."""
    attitude_damping: Real = Field(0.9, gt=0.0)
    """zeta_R [-]: k_Omega = 2 zeta_R w_R J [N m s/rad]."""


class ArmGains(BaseModel):
    """The arm's differential IK and joint-space computed-torque law.

    Defaults: the joint loop critically damped at 7 rad/s (K_p = 49 /s^2, K_d = 14 /s), the whole-body
    controller's end-effector gains, so that a comparison of the two is one of architecture, not bandwidth
    (the end-effector offset from the model's arm-mass error scales as 1/w^2: S2 RMSE 27, 9.2, 3.3 mm at 7, 12,
    20 rad/s). The IK correction at 10 /s (k_ik dt = 0.05 at 200 Hz, inside k_ik dt < 1, where the explicit
    step converges monotonically) brings the target onto the reference faster than the joints follow it.
    lambda = 0.02 m is below the smallest singular value of J_E^B at the home posture (0.05 m; the correction
    makes up the 14 % it slows that direction, IK residual < 0.2 mm on S2) and bounds qdot_r where J loses
    rank (the arm stretched straight down).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    frequency: Real = Field(7.0, gt=0.0)
    """w [rad/s]: K_p = w^2 [1/s^2]."""
    damping: Real = Field(1.0, gt=0.0)
    """zeta [-]: K_d = 2 zeta w [1/s]."""
    ik_gain: Real = Field(10.0, gt=0.0)
    """k_ik [1/s], the IK's end-effector position feedback."""
    ik_damping: Real = Field(0.02, gt=0.0)
    """lambda [m], the damping of the least-squares pseudo-inverse."""
    joint_limit_margin_rad: Real = Field(DEFAULT_MARGIN, ge=0.0)
    """[rad] q_r stays this far inside each joint limit (the margin the whole-body controller keeps)."""


class GeometricConfig(BaseModel):
    """The decoupled baseline: Lee's geometric base controller plus an independent IK + computed-torque arm."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["geometric"] = "geometric"
    base: BaseGains = BaseGains()
    arm: ArmGains = ArmGains()
    thrust_direction_min_norm: Real = Field(0.5, gt=0.0, lt=GRAVITY)
    """[m/s^2] below this |f_d| / m the desired thrust direction is undefined (the step fails); under g, or
    hovering would fail."""

    joint_margin_field: ClassVar[str] = "controller.arm.joint_limit_margin_rad"
    """Where the joint-limit margin is set (named in pre-flight errors)."""

    @property
    def joint_margin_rad(self) -> float:
        """The margin [rad] inside the joint limits this controller keeps to (pre-flight checks reach with it)."""
        return self.arm.joint_limit_margin_rad
