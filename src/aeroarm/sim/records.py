"""A run's metrics as a typed record: what ``metrics.json`` holds (:meth:`Record.to_json`, its keys as they have
always been), what a campaign's Parquet row holds (:meth:`RunMetrics.columns`), and what the command line, the
reports and the Python API read (attributes, or the JSON keys: a record is a read-only mapping of its JSON form).

Units are in the keys' names (``_m``, ``_rad``, ``_s``, ``_N``); per-axis lists are world x, y, z for the base and
base-frame x, y, z for the end effector; a value that was not finite (a diverged run) is None.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any

from aeroarm.sim.status import RunStatus

OMIT_NONE = {"omit_none": True}
"""Field metadata: left out of the JSON form when None (a section only some runs have)."""


@dataclass(frozen=True, eq=False)
class Record(Mapping[str, Any]):
    """A frozen record that is also the read-only mapping of its JSON form (equal to any mapping with the same
    items, a plain dict included)."""

    def to_json(self) -> dict[str, Any]:
        """The JSON form: fields in order, nested records as dicts, omitted optional sections left out."""
        return dict(self._json)

    @cached_property
    def _json(self) -> dict[str, Any]:
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.metadata.get("omit_none"):
                continue
            out[f.name] = _json(value)
        return out

    def __getitem__(self, key: str) -> Any:
        return self._json[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._json)

    def __len__(self) -> int:
        return len(self._json)


def _json(value: Any) -> Any:
    if isinstance(value, Record):
        return value.to_json()
    if isinstance(value, list | tuple):
        return [_json(v) for v in value]
    if isinstance(value, dict):
        return {k: _json(v) for k, v in value.items()}
    if isinstance(value, RunStatus):
        return value.value
    return value


@dataclass(frozen=True, eq=False)
class ControllerInfo(Record):
    type: str
    """``controller.type`` (``custom`` for a controller of one's own)."""
    name: str
    """What the controller calls itself (e.g. ``wbc-qp (paper)``)."""
    integral: bool | None = field(default=None, metadata=OMIT_NONE)
    """Whether the passivity-based integral was on (whole-body controllers)."""


@dataclass(frozen=True, eq=False)
class QPMetrics(Record):
    solver: str
    iterations_mean: float
    iterations_max: int
    solve_time_us_median: float
    failures: int
    """Control steps whose QP the solver did not solve."""
    fallbacks: int
    """Control steps that used a fallback (relaxed joint rows, then the safe command)."""
    active_fraction: dict[str, float]
    """Per limit, the share of control steps on which at least one of its rows was active."""


@dataclass(frozen=True, eq=False)
class LevelMetrics(Record):
    """One priority level of ``wbc-hqp`` over the run (the ``hqp_*`` columns)."""

    residual_mean: float | None
    """Mean of the level's weighted residual norm (what its tasks' rows missed of their targets; 0: all met)."""
    residual_max: float | None
    iterations_mean: float
    """The level's QP iterations per step (0 on a step whose unconstrained optimum met the limits)."""
    iterations_max: int
    active_fraction: float
    """The share of control steps on which a limit row was active at the level's solution."""


@dataclass(frozen=True, eq=False)
class HierarchyMetrics(Record):
    """``wbc-hqp``: each level, strictest first, named by its tasks (joined by +)."""

    levels: dict[str, LevelMetrics]


@dataclass(frozen=True, eq=False)
class Extremes(Record):
    thrust_min_N: float | None
    thrust_max_N: float | None
    joint_torque_abs_max_Nm: list[float | None]
    joint_position_min_rad: list[float | None]
    joint_position_max_rad: list[float | None]


@dataclass(frozen=True, eq=False)
class StepTimes(Record):
    """Controller step wall times [us]."""

    median: float
    p99: float


@dataclass(frozen=True, eq=False)
class EstimationMetrics(Record):
    """Estimate - truth at the control rate (runs with sensing)."""

    rmse_position_m: list[float | None]
    rmse_velocity_m_s: list[float | None]
    rmse_attitude_rad: float | None
    rmse_tilt_rad: float | None
    rmse_yaw_rad: float | None
    rmse_joint_rad: list[float | None]
    rmse_joint_velocity_rad_s: list[float | None]
    imu_spikes: int | None = field(default=None, metadata=OMIT_NONE)
    rejected_imu_samples: int | None = field(default=None, metadata=OMIT_NONE)
    rejected_gnss_fixes: int | None = field(default=None, metadata=OMIT_NONE)


@dataclass(frozen=True, eq=False)
class WindowMetrics(Record):
    """One disturbance entry's window and how the run went through it."""

    index: int
    type: str
    t_start: float
    t_end: float | None
    peak_base_error_m: float | None
    peak_ee_error_m: float | None
    recovery_time_s: float | None
    recovered: bool


@dataclass(frozen=True, eq=False)
class ContactMetrics(Record):
    """How the contact plan went (docs/contact.md#metrics): forces [N] measured by the wrist sensor against the set
    force, over the hold (after the ramp up, before the ramp down) unless named otherwise; times [s]; the tool's slip [m] along the surface
    during contact and the largest tangential over normal true force."""

    touched_at_s: float | None
    released_at_s: float | None
    force_rmse_n: float | None
    force_mean_error_n: float | None
    peak_force_n: float | None
    """The largest measured normal force in contact (the impact included)."""
    impact_peak_n: float | None
    """The largest measured normal force in the first 0.2 s after the touch."""
    losses: int
    lost_time_s: float
    slip_m: float | None
    peak_tangential_ratio: float | None


@dataclass(frozen=True, eq=False)
class RunMetrics(Record):
    """The metrics of one run (keys in the README and docs/simulation.md#metrics)."""

    scenario: str
    seed: int
    controller: ControllerInfo
    duration_s: float
    status: RunStatus
    cause: str
    rmse_base_m: list[float | None] | None
    rmse_ee_base_m: list[float | None] | None
    mean_abs_yaw_error_rad: float | None
    final_base_error_m: float | None
    final_ee_error_m: float | None
    final_yaw_error_rad: float | None
    peak_base_error_m: float | None
    peak_ee_error_m: float | None
    peak_yaw_error_rad: float | None
    qp: QPMetrics | None
    violations: dict[str, int] | None
    """Control steps beyond each limit (thrust, joint_torque, joint_position) by more than 1e-6."""
    clipped_steps: dict[str, int | None] | None
    time_at_limit_s: dict[str, float] | None
    extremes: Extremes | None
    wall_time_s: float | None
    real_time_factor: float | None
    control_step_us: StepTimes | None
    estimation: EstimationMetrics | None = field(default=None, metadata=OMIT_NONE)
    disturbances: list[WindowMetrics] | None = field(default=None, metadata=OMIT_NONE)
    hqp: HierarchyMetrics | None = field(default=None, metadata=OMIT_NONE)
    contact: ContactMetrics | None = field(default=None, metadata=OMIT_NONE)
    warnings: list[str] = field(default_factory=list)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> RunMetrics:
        """The record of a JSON form (``metrics.json``)."""
        def section(kind: type[Record], value: Mapping[str, Any] | None) -> Any:
            return None if value is None else kind(**value)

        return cls(**{
            **data,
            "status": RunStatus(data["status"]),
            "controller": ControllerInfo(**data["controller"]),
            "qp": section(QPMetrics, data["qp"]),
            "extremes": section(Extremes, data["extremes"]),
            "control_step_us": section(StepTimes, data["control_step_us"]),
            "estimation": section(EstimationMetrics, data.get("estimation")),
            "disturbances": None if data.get("disturbances") is None else
            [WindowMetrics(**window) for window in data["disturbances"]],
            "contact": section(ContactMetrics, data.get("contact")),
            "hqp": None if data.get("hqp") is None else
            HierarchyMetrics({name: LevelMetrics(**level) for name, level in data["hqp"]["levels"].items()}),
        })

    @property
    def ok(self) -> bool:
        return self.status is RunStatus.OK

    def columns(self, prefix: str = "metric.") -> dict[str, float | None]:
        """Every number as a column (a campaign's Parquet row): nested keys joined by dots, per-axis lists of three
        with _x/_y/_z, other lists by index; text and the warnings left out (they have their own columns)."""
        return flat_columns(self.to_json(), prefix)


def flat_columns(metrics: Mapping[str, Any], prefix: str = "metric.") -> dict[str, float | None]:
    """:meth:`RunMetrics.columns` of a JSON form."""
    out: dict[str, float | None] = {}
    for key, value in metrics.items():
        if key in ("warnings", "status", "cause", "scenario", "seed"):
            continue
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flat_columns(value, f"{name}."))
        elif isinstance(value, list) and all(isinstance(v, Mapping) for v in value):  # per disturbance entry
            for k, entry in enumerate(value):
                out.update(flat_columns(entry, f"{name}.{k}."))
        elif isinstance(value, list):
            labels = ("x", "y", "z") if len(value) == 3 and key.startswith("rmse") else range(len(value))
            out.update({f"{name}_{label}": _number(v) for label, v in zip(labels, value)})
        elif isinstance(value, bool) or isinstance(value, (int, float)) or value is None:
            out[name] = _number(value)
    return out


def _number(value: Any) -> float | None:
    if value is None or isinstance(value, (str, list, dict)):
        return None
    number = float(value)
    return number if math.isfinite(number) else None
