"""Controller configuration. Defaults are the paper's Table "Controller gains and optimization weights"."""

from __future__ import annotations

from importlib import resources
from typing import Annotated, Any, ClassVar, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from aeroarm.conventions import GRAVITY
from aeroarm.schema import Flag, PositiveVec3, Real
from aeroarm.tree import deep_merge, parse_yaml

PROFILES = ("paper", "tuned")
DEFAULT_MARGIN: float = 0.0262
"""Default margin on q_min/q_max [rad], the one default for every controller: 1.5 deg rounded to 0.0262 rad (1-2
deg recommended, docs/controller.md#margins-continuous-joints-and-conflicts)."""


Triple = PositiveVec3


class Gains(BaseModel):
    """Diagonal gains of the outer loop (paper eqs. outer_loop_pd, thrust_dir_pd)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    kp_base: Triple = (4.0, 4.0, 9.0)
    kv_base: Triple = (4.0, 4.0, 6.0)
    kp_yaw: Triple = (9.0, 9.0, 9.0)
    kv_yaw: Triple = (6.0, 6.0, 6.0)
    kp_ee: Triple = (49.0, 49.0, 49.0)
    kv_ee: Triple = (14.0, 14.0, 14.0)
    lambda_p: Triple = (100.0, 100.0, 100.0)
    lambda_v: Triple = (10.0, 10.0, 20.0)


class TaskWeights(BaseModel):
    """W1 = blkdiag(base, yaw, end effector, thrust direction), per axis (paper eq. joints_qp)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    base: Triple = (100.0, 100.0, 100.0)
    yaw: Triple = (50.0, 50.0, 50.0)
    ee: Triple = (500.0, 500.0, 500.0)
    thrust_direction: Triple = (500.0, 500.0, 500.0)


class Regularisation(BaseModel):
    """||nu_dot + lambda nu||^2_W2 with W2 and lambda per block: base position, base attitude, joints."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    weight_base_position: Real = Field(100.0, gt=0.0)
    weight_base_attitude: Real = Field(50.0, gt=0.0)
    weight_joints: Real = Field(0.01, gt=0.0)
    damping_base_position: Real = Field(1.0, ge=0.0)
    damping_base_attitude: Real = Field(10.0, ge=0.0)
    damping_joints: Real = Field(100.0, ge=0.0)
    weight_rotor_redundancy: Real = Field(0.01, gt=0.0)
    """On lambda [N], the thrust along the allocation's null space (airframes with more than four rotors only)."""


class IntegralAction(BaseModel):
    """Passivity-based integral (paper eqs. passivity_L, passivity_dynamics): K = mass_gain M + identity_gain I.

    ``saturation`` bounds the integral force L s per coordinate to that fraction of the actuator authority
    (anti-windup, docs/controller.md#anti-windup-saturation)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    mass_gain: Real = Field(10.0, gt=0.0)
    identity_gain: Real = Field(0.001, ge=0.0)
    saturation: Real = Field(0.3, gt=0.0, le=1.0)


class JointLimitRows(BaseModel):
    """Joint position rows (docs/controller.md#joint-position-limit-rows): Del Prete viability (hard), optional
    exponential barrier."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    margin_rad: Real = Field(DEFAULT_MARGIN, ge=0.0)
    braking_acceleration: Real = Field(40.0, gt=0.0)
    barrier_gain: Real | None = Field(None, gt=0.0)


class Posture(BaseModel):
    """Optional weak joint posture task for the arm's null space (off in the paper profile)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    enabled: Flag | None = None
    """null: on for ``wbc-hqp`` and with ``contact`` (in a strict hierarchy, and with the tool held on a surface,
    the arm's redundancy needs an owner: docs/controller.md#task-priorities), off otherwise."""
    weight: Real = Field(0.1, gt=0.0)
    kp: Real = Field(4.0, gt=0.0)
    kv: Real = Field(4.0, gt=0.0)


class ContactControl(BaseModel):
    """The whole-body QP in contact (docs/controller.md#contact): the contact force's task weights, the damping of the
    tool's normal velocity, the friction pyramid's margin, and the PI on the F/T sensor's normal-force error."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    force_weight: Real = Field(100.0, gt=0.0)
    """[1/N^2] of the normal force error."""
    tangential_weight: Real = Field(1.0, gt=0.0)
    """[1/N^2] of the tangential force (the least one among the solutions; the pyramid bounds it)."""
    normal_damping: Real = Field(10.0, gt=0.0)
    """k_d [1/s]: the tool's normal acceleration is -k_d times its normal velocity."""
    friction_margin: Real = Field(0.2, ge=0.0, lt=1.0)
    """The tangential force stays within (1 - margin) mu times the normal force."""
    kp_force: Real = Field(0.2, ge=0.0)
    """Proportional gain of the measured normal-force error (dimensionless)."""
    ki_force: Real = Field(10.0, ge=0.0)
    """[1/s] integral gain of the measured normal-force error."""


def profile_values(name: str) -> dict[str, Any]:
    """The fields a bundled profile sets (``control/profiles/NAME.yaml``); ``paper`` is the class defaults."""
    if name == "paper":
        return {}
    text = (resources.files("aeroarm") / "control" / "profiles" / f"{name}.yaml").read_text()
    return parse_yaml(text) or {}


DEFAULT_PRIORITIES = (("thrust_direction",), ("end_effector", "contact_force"), ("posture",), ("base_position",),
                      ("yaw_vector", "regularisation", "rotor_redundancy"))
"""``wbc-hqp``'s default order, strictest first (of the tasks the controller has): the thrust direction (roll and
pitch: the attitude that keeps the vehicle up and moves it sideways); the end effector; the posture, which then
decides the arm's redundancy so that no lower level swings the arm to push or turn the base; the base position
along the thrust axis (the collective thrust); last yaw, the one free degree of freedom of a multirotor, with the
regulariser that damps it and the rotor redundancy (docs/controller.md#task-priorities)."""


TaskName = Literal["thrust_direction", "end_effector", "base_position", "yaw_vector", "regularisation",
                   "rotor_redundancy", "posture", "contact_force"]


def _each_task_once(levels: list[list[str]]) -> list[list[str]]:
    """A task in one level only: a repeat is an error at its level (``priorities.K``)."""
    seen: dict[str, int] = {}
    for k, level in enumerate(levels):
        for name in level:
            if name in seen:
                raise ValidationError.from_exception_data("priorities", [InitErrorDetails(
                    type=PydanticCustomError("repeated_task", "task '{name}' is already in level {level}",
                                             {"name": name, "level": seen[name]}), loc=(k,), input=level)])
            seen[name] = k
    return levels


Priorities = Annotated[list[Annotated[list[TaskName], Field(min_length=1)]], AfterValidator(_each_task_once)]


class ControllerConfig(BaseModel):
    """The paper's whole-body QP controller (Section 3): ``type`` ``wbc-qp`` (with every limit row),
    ``wbc-unconstrained`` (the same law with the underactuation equality only, its command clipped to the
    actuator limits afterwards: the ablation of the paper's constraints) or ``wbc-hqp`` (the same tasks and limits
    solved as a strict hierarchy: each level of ``priorities`` keeps the optimum of the levels above).

    ``profile`` picks the defaults: ``paper`` (the paper's table) or ``tuned`` (``profiles/tuned.yaml``);
    any field given explicitly overrides the profile's value.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["wbc-qp", "wbc-unconstrained", "wbc-hqp"] = "wbc-qp"
    profile: Literal["paper", "tuned"] = "paper"
    integral: Flag = True
    solver: Literal["daqp", "quadprog"] = "daqp"
    gains: Gains = Gains()
    weights: TaskWeights = TaskWeights()
    regularisation: Regularisation = Regularisation()
    integral_action: IntegralAction = IntegralAction()
    joint_limits: JointLimitRows = JointLimitRows()
    posture: Posture = Posture()
    integral_tilt: Flag = False
    """The integral's world force joins the desired thrust direction (docs/controller.md#integral-tilt): the
    integral then rejects horizontal disturbances too. Off in the paper's law."""
    thrust_direction_min_norm: Real = Field(0.5, gt=0.0, lt=GRAVITY)
    """[m/s^2] below this |pddot* + g e3| the thrust direction is undefined (the step fails); under g, or hovering
    would fail."""
    max_tilt_rad: Real = Field(0.7, gt=0.0, lt=1.4)
    """The largest tilt of the thrust the commanded base acceleration may ask [rad] (40 deg; flight stacks use
    35-45): beyond it the position error grows rather than the tilt (docs/controller.md#acceleration-limit)."""
    min_thrust_share: Real = Field(0.3, gt=0.0, lt=1.0)
    """The least collective thrust the commanded base acceleration may ask, as a share of the weight (the thrust
    direction stays defined: a bump never asks the base to fall at g)."""
    joint_observer_gain: Real | None = Field(None, gt=0.0)
    """K_O [1/s] of the momentum observer of the external joint torques (docs/controller.md#joint-torque-observer);
    null: off (the paper's law)."""
    joint_observer_washout_s: Real = Field(1.0, gt=0.0)
    """[s] the observer's force at the tool reaches the base without its steady part, a first-order low-pass of this
    time constant: steady forces on the base are the integral action's (docs/controller.md#joint-torque-observer)."""
    level_damping: Real = Field(1e-3, ge=0.0, lt=1.0)
    """``wbc-hqp``: each level is a damped least squares, this times its largest eigenvalue on the diagonal
    (docs/controller.md#singularity-robust-levels); 0: the exact lexicographic solution."""
    contact: ContactControl | None = None
    """The contact force task and rows (docs/controller.md#contact); null: the controller never touches a surface."""
    priorities: Priorities | None = None
    """``wbc-hqp``: the task levels, strictest first, each a list of task names (weights inside a level keep their
    meaning); null: :data:`DEFAULT_PRIORITIES`. Every task the controller has must be in one level."""

    @model_validator(mode="after")
    def _priorities_for_the_hierarchy(self):
        if self.priorities is not None and self.type != "wbc-hqp":
            raise ValidationError.from_exception_data("priorities", [InitErrorDetails(
                type=PydanticCustomError("hierarchy_only", "only wbc-hqp orders its tasks (this controller is {type})",
                                         {"type": self.type}), loc=("priorities",), input=self.priorities)])
        return self

    @property
    def label(self) -> str:
        """The profile's name, with ", modified" when a field the profile sets was changed (integral, solver,
        priorities and the contact mode are choices of their own)."""
        pure = ControllerConfig(type=self.type, profile=self.profile, integral=self.integral, solver=self.solver,
                                priorities=self.priorities, contact=self.contact)
        return self.profile if pure == self else f"{self.profile}, modified"

    joint_margin_field: ClassVar[str] = "controller.joint_limits.margin_rad"
    """Where the joint-limit margin is set (named in pre-flight errors)."""

    @property
    def joint_margin_rad(self) -> float:
        """The margin [rad] inside the joint limits this controller keeps to (pre-flight checks reach with it)."""
        return self.joint_limits.margin_rad

    @model_validator(mode="before")
    @classmethod
    def _apply_profile(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("profile") in PROFILES:
            return deep_merge(profile_values(data["profile"]), data)
        return data
