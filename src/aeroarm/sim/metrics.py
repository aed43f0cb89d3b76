"""Metrics of a run, from its log, on the true state at the control rate (the keys are in the README).

error = reference - actual; RMSE per axis; yaw error wrapped to (-pi, pi]; violations count control steps
whose commanded value exceeds its limit by more than 1e-6 (joint position: the measured plant angle).
With sensing, ``estimation`` holds the estimate-vs-truth errors; with disturbances, ``disturbances`` holds the
peak errors during each window and the recovery after it (:func:`disturbance_metrics`). ``warnings`` flag a run
that should not be trusted blindly (:func:`run_warnings`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from aeroarm.conventions import BASE_LINEAR, JOINTS, wrap_angle
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.health import (TRACKED, VIOLATION_TOLERANCE, error_warning, rotor_at_bound, saturation_warning,
                                violation_masks)
from aeroarm.sim.recording import RunLog
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.scenario import Scenario

MEASURED_KEYS = ("rmse_base_m", "rmse_ee_base_m", "mean_abs_yaw_error_rad", "final_base_error_m", "final_ee_error_m",
                 "final_yaw_error_rad", "peak_base_error_m", "peak_ee_error_m", "peak_yaw_error_rad", "qp", "violations",
                 "clipped_steps", "time_at_limit_s", "extremes",
                 "wall_time_s", "real_time_factor", "control_step_us")
"""Keys that are null in the metrics of a run that stopped before its first logged control step."""


def _rmse(error: np.ndarray) -> list[float]:
    return np.sqrt(np.mean(error**2, axis=0)).tolist()


def _rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Angle [rad] of R_a^T R_b for stacks of rotations (N, 3, 3)."""
    cos = (np.einsum("nji,nji->n", r_a, r_b) - 1.0) / 2.0
    return np.arccos(np.clip(cos, -1.0, 1.0))


def estimation_metrics(a: Mapping[str, np.ndarray]) -> dict:
    """Estimate-vs-truth errors at the control rate: position [m] and velocity [m/s] per world axis, attitude
    (angle of R_hat^T R) plus its tilt (angle between body z axes) and yaw parts [rad], joints per joint [rad];
    and how many IMU samples outlier entries spiked and the gates rejected, and GNSS fixes the gate rejected."""
    rotation, estimate = a["rotation"], a["est_rotation"]
    tilt = np.arccos(np.clip(np.einsum("ni,ni->n", rotation[:, :, 2], estimate[:, :, 2]), -1.0, 1.0))
    yaw = wrap_angle(np.arctan2(estimate[:, 1, 0], estimate[:, 0, 0]) - np.arctan2(rotation[:, 1, 0], rotation[:, 0, 0]))
    attitude = _rotation_angle(estimate, rotation)
    del rotation, estimate  # a long run's columns are read one group at a time
    velocity_error = a["est_nu"] - a["nu"]
    return {
        "rmse_position_m": _rmse(a["est_position"] - a["base_position"]),
        "rmse_velocity_m_s": _rmse(velocity_error[:, BASE_LINEAR]),
        "rmse_attitude_rad": float(np.sqrt(np.mean(attitude**2))),
        "rmse_tilt_rad": float(np.sqrt(np.mean(tilt**2))),
        "rmse_yaw_rad": float(np.sqrt(np.mean(yaw**2))),
        "rmse_joint_rad": _rmse(a["est_q"] - a["q"]),
        "rmse_joint_velocity_rad_s": _rmse(velocity_error[:, JOINTS]),
        **({key: int(a[key][-1]) for key in ("imu_spikes", "rejected_imu_samples", "rejected_gnss_fixes")}
           if "rejected_imu_samples" in a else {}),
    }


def compute_metrics(scenario: Scenario, robot: RobotDescription, log: RunLog) -> RunMetrics:
    """The metrics of a run as a typed record (:class:`~aeroarm.sim.records.RunMetrics`); ``robot`` is the true
    (plant) description. A value that is not finite (a run that diverged) is None, so the metrics are standard
    JSON."""
    with np.errstate(all="ignore"):  # non-finite values of a diverged run are expected here
        return RunMetrics.from_json(_finite(_metrics(scenario, robot, log)))


def _finite(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (recursively through dicts and lists)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _metrics(scenario: Scenario, robot: RobotDescription, log: RunLog) -> dict:
    a = log.columns()  # each column read when used: a long run's log is not held in memory at once
    controller = scenario.controller
    header = {
        "scenario": scenario.name,
        "seed": scenario.seed,
        "controller": {"type": log.controller_type, "name": log.controller,
                       **({"integral": controller.integral}
                          if hasattr(controller, "integral") and log.controller_type != "custom" else {})},
        "duration_s": 0.0,
        "status": log.status,
        "cause": log.cause,
    }
    if "time" not in a:  # stopped before its first control step was logged: nothing to measure
        return {**header, **dict.fromkeys(MEASURED_KEYS), "warnings": []}
    base_error = a["ref_base_position"] - a["base_position"]
    ee_error = a["ref_ee_position_base"] - a["ee_position_base"]
    rotation = a["rotation"]
    yaw = np.arctan2(rotation[:, 1, 0], rotation[:, 0, 0])
    del rotation
    yaw_error = wrap_angle(a["ref_yaw"] - yaw)
    errors = (np.linalg.norm(base_error, axis=1), np.linalg.norm(ee_error, axis=1), np.abs(yaw_error))
    thrusts, torques, q = a["thrusts"], a["joint_torques"], a["q"]
    step_us = np.asarray(log.control_step_us)
    simulated = float(a["time"][-1])
    metrics = {
        **header,
        "duration_s": simulated,
        "rmse_base_m": _rmse(base_error),
        "rmse_ee_base_m": _rmse(ee_error),
        "mean_abs_yaw_error_rad": float(np.mean(np.abs(yaw_error))),
        "final_base_error_m": float(np.linalg.norm(base_error[-1])),
        "final_ee_error_m": float(np.linalg.norm(ee_error[-1])),
        "final_yaw_error_rad": float(abs(yaw_error[-1])),
        "peak_base_error_m": float(errors[0].max()),
        "peak_ee_error_m": float(errors[1].max()),
        "peak_yaw_error_rad": float(errors[2].max()),
        "qp": qp_metrics(a, getattr(controller, "solver", "")) if "qp_iterations" in a else None,
        "violations": {limit: int(np.sum(mask)) for limit, mask in violation_masks(robot, thrusts, torques, q).items()},
        "clipped_steps": {group: int(np.sum(a[f"clipped_{group}"])) if f"clipped_{group}" in a else None
                          for group in ("thrust", "joint_torque")},
        "time_at_limit_s": time_at_limit(a, robot, scenario.control_period),
        "extremes": {
            "thrust_min_N": float(thrusts.min()),
            "thrust_max_N": float(thrusts.max()),
            "joint_torque_abs_max_Nm": np.abs(torques).max(axis=0).tolist(),
            "joint_position_min_rad": q.min(axis=0).tolist(),
            "joint_position_max_rad": q.max(axis=0).tolist(),
        },
        "wall_time_s": log.wall_time_s,
        "real_time_factor": simulated / log.wall_time_s if log.wall_time_s > 0 else 0.0,
        "control_step_us": {
            "median": float(np.median(step_us)) if step_us.size else 0.0,
            "p99": float(np.percentile(step_us, 99)) if step_us.size else 0.0,
        },
    }
    if "est_position" in a:
        metrics["estimation"] = estimation_metrics(a)
    if scenario.disturbances:
        metrics["disturbances"] = disturbance_metrics(scenario, a["time"], errors[0], errors[1],
                                                      finished=log.status == "ok")
    if "hqp_residual" in a:
        metrics["hqp"] = hierarchy_metrics(a, log.attrs["hqp_levels"])
    if "contact_phase" in a:
        metrics["contact"] = contact_metrics(scenario, a)
    metrics["warnings"] = run_warnings(scenario, robot, metrics, a, errors)
    return metrics


IMPACT_WINDOW_S = 0.2
"""The impact peak is the largest normal force within this time of the touch [s]."""


def contact_metrics(scenario: Scenario, a: Mapping[str, np.ndarray]) -> dict:
    """The ``contact`` section (:class:`~aeroarm.sim.records.ContactMetrics`) from the logged phases and forces."""
    t, phase = a["time"], a["contact_phase"]
    measured, set_force = a["contact_force_measured"], a["contact_force_set"]
    touching = phase == 2
    first = np.flatnonzero(touching)
    touched = float(t[first[0]]) if first.size else None
    released = np.flatnonzero(phase == 3)
    released_at = float(t[released[0]]) if released.size else None
    after_touch = (t >= touched) & (t < (np.inf if released_at is None else released_at)) if touched is not None \
        else np.zeros_like(touching)
    start = (touched or 0.0) + scenario.contact.ramp_s
    hold = touching & (t >= start) & (t < start + scenario.contact.hold_s)
    error = measured[hold] - set_force[hold]
    tool = a["base_position"] + np.einsum("tij,tj->ti", a["rotation"], a["ee_position_base"])
    normal = np.array(scenario.surfaces[scenario.contact.surface].normal_towards(tuple(a["base_position"][0])))
    in_plane = tool[touching] - np.outer(tool[touching] @ normal, normal)
    true = a["contact_force_true"][touching]
    true_normal = true @ normal
    pressing = true_normal > 0.0
    tangential = np.linalg.norm(true - np.outer(true_normal, normal), axis=1)
    return {
        "touched_at_s": touched,
        "released_at_s": released_at,
        "force_rmse_n": float(np.sqrt(np.mean(error**2))) if error.size else None,
        "force_mean_error_n": float(error.mean()) if error.size else None,
        "peak_force_n": float(measured[touching].max()) if touching.any() else None,
        "impact_peak_n": float(measured[touching & (t <= (touched or 0.0) + IMPACT_WINDOW_S)].max())
        if touching.any() else None,
        "losses": int(np.count_nonzero((phase[1:] == 1) & (phase[:-1] == 2))),
        "lost_time_s": float(np.count_nonzero(after_touch & (phase == 1)) * scenario.control_period),
        "slip_m": float(np.linalg.norm(in_plane - in_plane[0], axis=1).max()) if touching.any() else None,
        "peak_tangential_ratio": float((tangential[pressing] / true_normal[pressing]).max()) if pressing.any()
        else None,
    }


def disturbance_metrics(scenario: Scenario, time: np.ndarray, base_error: np.ndarray, ee_error: np.ndarray,
                        finished: bool) -> list[dict]:
    """Per disturbance entry: its window, the peak base (world) and end-effector (base frame) error norms [m]
    during it, and the recovery time [s]: from the window's end (its start when open-ended or ending after the
    run: a lasting change such as a fault or a grasp) until both errors are inside the ``health.recovery_*`` band and stay there up to
    the next disturbance's start or the end of the run (0 if they never left it; null, with ``recovered``
    false, if they did not come back, or the run stopped first)."""
    health = scenario.health
    inside = (base_error <= health.recovery_base_error_m) & (ee_error <= health.recovery_ee_error_m)
    starts = sorted(entry.t_start for entry in scenario.disturbances)
    result = []
    for k, entry in enumerate(scenario.disturbances):
        during = (time >= entry.t_start) & (time < entry.end)
        origin = entry.t_start if entry.end >= scenario.duration_s else entry.end  # open-ended: from its start
        horizon = next((t for t in starts if t > origin), math.inf)
        after = (time >= origin) & (time < horizon)
        reaches = finished or (time.size and time[-1] >= min(horizon, scenario.duration_s))
        recovery = None
        if after.any() and reaches:
            outside = np.flatnonzero(after & ~inside)
            if outside.size == 0:
                recovery = 0.0
            elif outside[-1] + 1 < time.size and after[outside[-1] + 1]:
                recovery = float(time[outside[-1] + 1] - origin)
        result.append({
            "index": k, "type": entry.type, "t_start": entry.t_start, "t_end": entry.finite_end,
            "peak_base_error_m": float(base_error[during].max()) if during.any() else None,
            "peak_ee_error_m": float(ee_error[during].max()) if during.any() else None,
            "recovery_time_s": recovery,
            "recovered": recovery is not None,
        })
    return result


def qp_metrics(a: Mapping[str, np.ndarray], solver: str) -> dict:
    """The QP's iterations, solve time, failures and fallbacks, and the fraction of control steps on which each
    limit's rows were active (``active_NAME`` columns)."""
    return {
        "solver": solver,
        "iterations_mean": float(np.mean(a["qp_iterations"])),
        "iterations_max": int(np.max(a["qp_iterations"])),
        "solve_time_us_median": float(np.median(a["qp_solve_time_us"])),
        "failures": int(np.sum(~a["qp_ok"])),
        "fallbacks": int(np.sum(a["qp_fallback"] > 0)),
        "active_fraction": {key.removeprefix("active_"): float(np.mean(a[key] > 0))
                            for key in sorted(a) if key.startswith("active_")},
    }


def hierarchy_metrics(a: Mapping[str, np.ndarray], levels: str) -> dict:
    """Per priority level (``levels``: the log's ``hqp_levels`` attribute, levels by ';', tasks by ','): its
    residual's mean and max (steps with the safe command, NaN, left out), its QP iterations and the share of
    steps with a limit row active at its solution."""
    residual, iterations, active = a["hqp_residual"], a["hqp_iterations"], a["hqp_active"]
    names = [level.replace(",", "+") for level in str(levels).split(";")]
    solved = ~np.isnan(residual).any(axis=1)
    return {"levels": {name: {
        "residual_mean": float(np.mean(residual[solved, k])) if solved.any() else None,
        "residual_max": float(np.max(residual[solved, k])) if solved.any() else None,
        "iterations_mean": float(np.mean(iterations[:, k])),
        "iterations_max": int(np.max(iterations[:, k])),
        "active_fraction": float(np.mean(active[:, k] > 0)),
    } for k, name in enumerate(names)}}


def time_at_limit(a: Mapping[str, np.ndarray], robot: RobotDescription, period: float) -> dict:
    """Time [s] (control steps times the period) the applied command had a rotor thrust at a bound or a joint
    torque at its limit (within 1e-6), and a joint within 1e-3 rad of its position limit (measured angle):
    the same measure for every controller."""
    airframe, tol = robot.airframe, VIOLATION_TOLERANCE
    thrusts, torques, q = a["thrusts"], a["joint_torques"], a["q"]
    at_thrust = rotor_at_bound(thrusts, airframe.thrust_min, airframe.thrust_max, a.get("rotor_efficiency"))
    at_torque = np.any(np.abs(torques) >= robot.torque_max - tol, axis=1)
    at_position = np.any((q >= robot.q_max - 1e-3) | (q <= robot.q_min + 1e-3), axis=1)
    return {group: float(np.sum(steps) * period) for group, steps in
            (("thrust", at_thrust), ("joint_torque", at_torque), ("joint_position", at_position))}


def run_warnings(scenario: Scenario, robot: RobotDescription, metrics: dict, a: Mapping[str, np.ndarray],
                 errors: tuple[np.ndarray, ...]) -> list[str]:
    """Plain-language flags of a run that should not be trusted blindly (the status is unchanged): limit
    overruns, QP fallbacks, large but bounded tracking errors (``errors``: per step, in the order of
    :data:`~aeroarm.sim.health.TRACKED`) and sustained rotor saturation, each with when."""
    time = a["time"]
    warnings = []
    for limit, count in metrics["violations"].items():
        if count:
            warnings.append(f"{limit} limit exceeded on {count} control steps")
    fallback = a["qp_fallback"] > 0 if "qp_fallback" in a else np.zeros(0, dtype=bool)
    if fallback.any():
        warnings.append(f"QP fallback on {int(fallback.sum())} control steps, first at "
                        f"t = {time[np.argmax(fallback)]:.2f} s (see qp_fallback in the log)")
    health = scenario.health
    for (what, key, unit), error in zip(TRACKED, errors):
        warning = error_warning(what, time, error, getattr(health, f"warn_{key}"), unit)
        if warning is not None:
            warnings.append(warning)
    contact = metrics.get("contact")
    if contact is not None and contact["losses"]:
        warnings.append(f"contact lost {contact['losses']} times ({contact['lost_time_s']:.2f} s in all), each for less "
                        f"than health.contact_lost_after_s")
    airframe = robot.airframe
    warning = saturation_warning(time, a["thrusts"], airframe.thrust_min, airframe.thrust_max,
                                 health.warn_saturation_fraction, a.get("rotor_efficiency"))
    if warning is not None:
        warnings.append(warning)
    return warnings
