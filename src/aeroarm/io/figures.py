"""The paper's figure set from a run's arrays (matplotlib figures drawn on their own Agg canvas, PNG; pyplot and
the user's backend are left alone, so a notebook keeps its own): tracking of base position, yaw and
end effector (base frame), rotor thrusts, joint torques and joint angles with their limits dashed; with
disturbances, each one's window shaded on every time axis and a figure of what the world applied; with a contact
plan, its forces with the phases shaded.

Series longer than ``MAX_POINTS`` samples (a 200 Hz log beyond 50 s) are drawn as their min/max band over
consecutive buckets (:func:`plot_series`), which is what a line through every sample shows at figure resolution."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from aeroarm.conventions import BASE_LINEAR, JOINTS, so3_log
from aeroarm.robot.description import RobotDescription

POSITION_LABELS = ["x [m]", "y [m]", "z [m]"]
MM_LABELS = ["x [mm]", "y [mm]", "z [mm]"]
MAX_POINTS = 10_000
STYLE = {"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.2, "savefig.dpi": 150}



def new_figure(rows: int, columns: int = 1, **subplots: object) -> tuple[Figure, np.ndarray]:
    """A figure on its own Agg canvas and its axes (``rows`` x ``columns``, an array; ``figsize`` and the rest
    of ``Figure.subplots``' options in ``subplots``): no pyplot state, no backend switch."""
    figure = Figure(figsize=subplots.pop("figsize", None))
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False, **subplots)


Window = tuple[str, float, float | None]
"""A disturbance's label, start and end [s] (None: until the end of the run)."""


def shade(ax: Axes, windows: Sequence[Window], end: float) -> None:
    """Shade each window on a time axis (labelled once, in the first panel's legend if it has one)."""
    for k, (label, start, stop) in enumerate(windows):
        ax.axvspan(start, end if stop is None else stop, color=f"C{(k + 5) % 10}", alpha=0.12, linewidth=0,
                   label=label)


def plot_series(ax: Axes, time: np.ndarray, values: np.ndarray, color: str, dashed: bool = False,
                **line: object) -> None:
    """One series on ``ax``: a line through every sample, or, beyond ``MAX_POINTS`` samples, the band between the
    minimum and the maximum of each of MAX_POINTS / 2 buckets of consecutive samples, outlined in the line's
    colour and width (what a line through every sample shows at figure resolution, at a fraction of the cost)."""
    style = "--" if dashed else "-"
    n = len(values)
    if n <= MAX_POINTS:
        ax.plot(time, values, style, color=color, **line)
        return
    size = int(np.ceil(2 * n / MAX_POINTS))
    whole = n // size * size
    blocks = np.concatenate([values[:whole].reshape(-1, size), values[n - size:][None, :]])  # last: the tail
    centres = np.concatenate([time[:whole].reshape(-1, size).mean(axis=1), time[-1:]])
    ax.fill_between(centres, blocks.min(axis=1), blocks.max(axis=1), color=color, linestyle=style,
                    linewidth=line.pop("linewidth", matplotlib.rcParams["lines.linewidth"]), **line)


def _tracking(path: Path, time: np.ndarray, series: dict[str, np.ndarray], reference: np.ndarray | None, title: str,
              ylabels: list[str], scale: float = 1.0,
              bounds: tuple[np.ndarray, np.ndarray] | None = None, windows: Sequence[Window] = ()) -> None:
    """One panel per column: the reference (when given) dashed black, then each labelled series, the column's
    bounds (when given) dashed grey, and the disturbance windows shaded."""
    first = next(iter(series.values())).reshape(len(time), -1)
    n = first.shape[1]
    fig, axes = new_figure(n, 1, figsize=(6.4, 1.2 + 1.35 * n), sharex=True)
    for i, ax in enumerate(axes[:, 0]):
        if reference is not None:
            plot_series(ax, time, scale * reference.reshape(len(time), -1)[:, i], "k", dashed=True, label="reference")
        for k, (label, values) in enumerate(series.items()):
            plot_series(ax, time, scale * values.reshape(len(time), -1)[:, i], f"C{k}", label=label)
        if bounds is not None:
            for bound in (bounds[0][i], bounds[1][i]):
                if np.isfinite(bound):
                    ax.axhline(scale * bound, color="0.4", linestyle="--", linewidth=0.8)
        shade(ax, windows, float(time[-1]))
        ax.set_ylabel(ylabels[i])
    entries = len(series) + (reference is not None) + len(windows)
    wide = sum(len(label) for label in series) > 60  # long labels (e.g. a run's status): two per row
    axes[0, 0].legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=2 if wide else entries, frameon=False)
    fig.suptitle(title, fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path)


def yaw_of_log(arrays: Mapping[str, np.ndarray]) -> np.ndarray:
    """Continuous (unwrapped) yaw [rad] of the logged base rotations."""
    rotation = arrays["rotation"]
    return np.unwrap(np.arctan2(rotation[:, 1, 0], rotation[:, 0, 0]))


def _with_limits(path: Path, time: np.ndarray, values: np.ndarray, low: np.ndarray, high: np.ndarray,
                 title: str, ylabel: str, labels: list[str], windows: Sequence[Window] = ()) -> None:
    fig, axes = new_figure(1, figsize=(6.4, 3.9))
    ax = axes[0, 0]
    shade(ax, windows, float(time[-1]))
    for i in range(values.shape[1]):
        plot_series(ax, time, values[:, i], f"C{i}", label=labels[i])
    for i, (lo, hi) in enumerate(zip(low, high)):
        color = f"C{i}" if np.ptp(low) > 0 or np.ptp(high) > 0 else "k"
        for bound in (lo, hi):
            if np.isfinite(bound):
                ax.axhline(bound, color=color, linestyle="--", linewidth=0.8)
        if color == "k":
            break
    fig.suptitle(title, fontsize=10)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=min(5, len(labels) + len(windows)), fontsize=8,
              frameon=False)
    fig.tight_layout()
    fig.savefig(path)


def _disturbances(path: Path, arrays: Mapping[str, np.ndarray], windows: Sequence[Window]) -> None:
    """What the world applied, one panel per quantity that left its nominal value: external forces on the base
    and at the end effector [N, world], the air velocity [m/s, world], the rotor efficiencies and the payload
    mass [kg]."""
    t = arrays["time"]
    efficiency = arrays["rotor_efficiency"]
    candidates = [("base force [N]", arrays["disturbance_force_base"], ["x", "y", "z"], 0.0),
                  ("EE force [N]", arrays["disturbance_force_ee"], ["x", "y", "z"], 0.0),
                  ("air velocity [m/s]", arrays["air_velocity"], ["x", "y", "z"], 0.0),
                  ("rotor efficiency", efficiency, [f"rotor {i + 1}" for i in range(efficiency.shape[1])], 1.0),
                  ("payload [kg]", arrays["payload_mass"][:, None], ["mass"], 0.0)]
    panels = [(ylabel, values, labels) for ylabel, values, labels, nominal in candidates
              if np.any(values != nominal)] or [candidates[0][:3]]
    fig, axes = new_figure(len(panels), 1, figsize=(8.0, 1.3 + 1.6 * len(panels)), sharex=True)
    axes = axes[:, 0]
    for ax, (ylabel, values, labels) in zip(axes, panels):
        for i, label in enumerate(labels):
            plot_series(ax, t, values[:, i], f"C{i}", label=label, linewidth=0.8)
        shade(ax, windows, float(t[-1]))
        ax.set_ylabel(ylabel)
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, frameon=False)
    fig.suptitle("Disturbances applied by the world (windows shaded)", fontsize=10)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path)


def _estimation_errors(path: Path, arrays: Mapping[str, np.ndarray], joints: list[str]) -> None:
    """Estimate minus truth: base position and velocity (world), attitude (rotation vector of R^T R_hat, base
    frame: roll, pitch, yaw parts) and joint velocities (the joint angles differ by the encoder quantisation
    only, white within +-Delta/2; their RMS is in the legend)."""
    t = arrays["time"]
    attitude = so3_log(np.einsum("nji,njk->nik", arrays["rotation"], arrays["est_rotation"]))  # R^T R_hat
    velocity_error = arrays["est_nu"] - arrays["nu"]
    angle_rms = np.sqrt(np.mean((arrays["est_q"] - arrays["q"]) ** 2, axis=0))
    panels = [
        ("position [mm]", 1e3 * (arrays["est_position"] - arrays["base_position"]), ["x", "y", "z"]),
        ("velocity [mm/s]", 1e3 * velocity_error[:, BASE_LINEAR], ["x", "y", "z"]),
        ("attitude [mrad]", 1e3 * attitude, ["roll", "pitch", "yaw"]),
        ("joint velocity [rad/s]", velocity_error[:, JOINTS],
         [f"{name} (angle rms {1e3 * rms:.2f} mrad)" for name, rms in zip(joints, angle_rms)]),
    ]
    fig, axes = new_figure(len(panels), 1, figsize=(8.0, 7.6), sharex=True)
    axes = axes[:, 0]
    for ax, (ylabel, values, labels) in zip(axes, panels):
        for i, label in enumerate(labels):
            plot_series(ax, t, values[:, i], f"C{i}", label=label, linewidth=0.7, alpha=0.8)
        ax.set_ylabel(ylabel)
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, frameon=False)
    fig.suptitle("State estimation error (estimate - truth)", fontsize=10)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path)


RESIDUAL_FLOOR = 1e-6
"""The priority levels' residuals are drawn on a log scale from here (a level that met its targets sits on it)."""


def _priority_levels(path: Path, arrays: Mapping[str, np.ndarray], levels: Sequence[str],
                     windows: Sequence[Window]) -> None:
    """``wbc-hqp``: each priority level's weighted residual norm (strictest first), log scale."""
    t = arrays["time"]
    residual = np.maximum(arrays["hqp_residual"], RESIDUAL_FLOOR)
    fig, axes = new_figure(1, figsize=(8.0, 3.6))
    ax = axes[0, 0]
    shade(ax, windows, float(t[-1]))
    for k in range(residual.shape[1]):
        name = levels[k] if k < len(levels) else f"level {k}"
        plot_series(ax, t, residual[:, k], f"C{k}", label=f"{k}: {name}", linewidth=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("weighted residual")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, frameon=False)
    fig.suptitle(f"Priority levels: what each missed of its targets (floor {RESIDUAL_FLOOR:g}: all met)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path)


PHASE_NAMES = ("approach", "contact", "release")
"""The shaded contact phases (``contact_phase`` 1, 2, 3)."""


def phase_windows(time: np.ndarray, phase: np.ndarray) -> list[Window]:
    """The spans of each contact phase but free motion, as windows to shade."""
    windows: list[Window] = []
    changes = np.flatnonzero(np.diff(phase)) + 1
    starts = np.concatenate([[0], changes])
    ends = np.concatenate([changes, [len(phase)]])
    for start, end in zip(starts, ends):
        if phase[start] > 0:
            windows.append((PHASE_NAMES[int(phase[start]) - 1], float(time[start]),
                            float(time[min(end, len(time) - 1)])))
    return windows


def _contact(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    """The contact plan: the normal force set, told to the QP, measured by the wrist sensor and true (MuJoCo), and
    the true tangential force, the phases shaded."""
    t = arrays["time"]
    windows = phase_windows(t, arrays["contact_phase"])
    true = arrays["contact_force_true"]
    normal = arrays["contact_force_true_normal"]
    tangential = np.sqrt(np.maximum(np.einsum("ti,ti->t", true, true) - normal**2, 0.0))
    fig, axes = new_figure(2, figsize=(8.0, 5.2), sharex=True)
    seen: set[str] = set()
    for ax in axes[:, 0]:
        for label, start, stop in windows:
            ax.axvspan(start, stop, color=f"C{PHASE_NAMES.index(label) + 6}", alpha=0.12, linewidth=0,
                       label=None if label in seen else label)
            seen.add(label)
    ax = axes[0, 0]
    plot_series(ax, t, arrays["contact_force_set"], "k", dashed=True, label="set")
    plot_series(ax, t, arrays["contact_force_target"], "C1", label="told to the QP", linewidth=0.8)
    plot_series(ax, t, arrays["contact_force_measured"], "C0", label="measured (wrist sensor)")
    plot_series(ax, t, normal, "C3", label="true (MuJoCo)", linewidth=0.8)
    ax.set_ylabel("normal force [N]")
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax = axes[1, 0]
    plot_series(ax, t, tangential, "C2", label="true tangential")
    ax.set_ylabel("tangential force [N]")
    ax.set_xlabel("time [s]")
    fig.suptitle("Contact: normal force and the tangential force the surface gives (phases shaded)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)


def write_figures(out_dir: Path, arrays: Mapping[str, np.ndarray], robot: RobotDescription,
                  windows: Sequence[Window] = (), levels: Sequence[str] = ()) -> list[Path]:
    """Write the figure set into ``out_dir`` (plus the estimation errors when the run had sensing, the
    disturbances when the world applied any, and the priority levels' residuals, named ``levels``, for a
    hierarchy), the disturbance ``windows`` shaded. ``arrays`` may read each column when looked up
    (:class:`aeroarm.io.log.Columns`): each figure uses only its own."""
    out_dir.mkdir(parents=True, exist_ok=True)
    t = arrays["time"]
    airframe = robot.airframe
    paths = {name: out_dir / f"{name}.png" for name in
             ("base_position", "yaw", "end_effector", "rotor_thrusts", "joint_torques", "joint_angles")}
    joints = list(robot.joint_names)
    with matplotlib.rc_context(STYLE):
        _tracking(paths["base_position"], t, {"actual": arrays["base_position"]}, arrays["ref_base_position"],
                  "Base position (world)", POSITION_LABELS, windows=windows)
        _tracking(paths["yaw"], t, {"actual": yaw_of_log(arrays)}, arrays["ref_yaw"], "Yaw", ["yaw [rad]"],
                  windows=windows)
        _tracking(paths["end_effector"], t, {"actual": arrays["ee_position_base"]}, arrays["ref_ee_position_base"],
                  "End-effector position (base frame)", MM_LABELS, 1e3, windows=windows)
        thrusts = arrays["thrusts"]
        n_rotors = thrusts.shape[1]
        _with_limits(paths["rotor_thrusts"], t, thrusts, np.full(n_rotors, airframe.thrust_min),
                     np.full(n_rotors, airframe.thrust_max), "Commanded rotor thrusts (limits dashed)", "thrust [N]",
                     [f"F{i + 1}" for i in range(n_rotors)], windows)
        _with_limits(paths["joint_torques"], t, arrays["joint_torques"], -robot.torque_max, robot.torque_max,
                     "Commanded joint torques (limits dashed)", "torque [N m]", joints, windows)
        _with_limits(paths["joint_angles"], t, arrays["q"], robot.q_min, robot.q_max,
                     "Joint angles (limits dashed)", "angle [rad]", joints, windows)
        if "disturbance_force_base" in arrays:
            paths["disturbances"] = out_dir / "disturbances.png"
            _disturbances(paths["disturbances"], arrays, windows)
        if "contact_phase" in arrays:
            paths["contact"] = out_dir / "contact.png"
            _contact(paths["contact"], arrays)
        if "hqp_residual" in arrays:
            paths["priority_levels"] = out_dir / "priority_levels.png"
            _priority_levels(paths["priority_levels"], arrays, levels, windows)
        if "est_position" in arrays:
            paths["estimation_errors"] = out_dir / "estimation_errors.png"
            _estimation_errors(paths["estimation_errors"], arrays, joints)
            _tracking(out_dir / "estimate_base_position.png", t, {"truth": arrays["base_position"],
                      "estimate": arrays["est_position"]}, arrays["ref_base_position"],
                      "Base position (world): truth and estimate", POSITION_LABELS, windows=windows)
            paths["estimate_base_position"] = out_dir / "estimate_base_position.png"
    return list(paths.values())


def write_comparison(out_dir: Path, prefix: str, title: str, runs: dict[str, Mapping[str, np.ndarray]],
                     robot: RobotDescription | None = None, windows: Sequence[Window] = ()) -> list[Path]:
    """Overlay figures ``PREFIX_{base_position,yaw,end_effector}.png`` of several runs of one scenario (e.g.
    with and without the integral, or several controllers) against the common reference; ``runs`` maps a legend
    label to arrays. With ``robot``, also ``PREFIX_{rotor_thrusts,joint_angles}.png``: one panel per rotor and
    per joint, with its limits dashed. Runs that stopped early are drawn as far as they went; disturbance
    ``windows`` are shaded."""
    out_dir.mkdir(parents=True, exist_ok=True)
    longest = max(runs.values(), key=lambda a: len(a["time"]))
    t = longest["time"]
    names = ["base_position", "yaw", "end_effector"] + (["rotor_thrusts", "joint_angles"] if robot is not None else [])
    paths = [out_dir / f"{prefix}_{name}.png" for name in names]

    def padded(values: np.ndarray) -> np.ndarray:  # a run that stopped early: NaN (not drawn) after its end
        out = np.full((len(t), *values.shape[1:]), np.nan)
        out[:len(values)] = values
        return out

    with matplotlib.rc_context(STYLE):
        _tracking(paths[0], t, {k: padded(a["base_position"]) for k, a in runs.items()}, longest["ref_base_position"],
                  f"{title}: base position (world)", POSITION_LABELS, windows=windows)
        _tracking(paths[1], t, {k: padded(yaw_of_log(a)) for k, a in runs.items()}, longest["ref_yaw"],
                  f"{title}: yaw", ["yaw [rad]"], windows=windows)
        _tracking(paths[2], t, {k: padded(a["ee_position_base"]) for k, a in runs.items()},
                  longest["ref_ee_position_base"], f"{title}: end-effector position (base frame)", MM_LABELS, 1e3,
                  windows=windows)
        if robot is not None:
            thrusts = {k: padded(a["thrusts"]) for k, a in runs.items()}
            airframe = robot.airframe
            n_rotors = len(airframe.rotors)
            _tracking(paths[3], t, thrusts, None, f"{title}: rotor thrusts (limits dashed)",
                      [f"F{i + 1} [N]" for i in range(n_rotors)],
                      bounds=(np.full(n_rotors, airframe.thrust_min), np.full(n_rotors, airframe.thrust_max)),
                      windows=windows)
            _tracking(paths[4], t, {k: padded(a["q"]) for k, a in runs.items()}, None,
                      f"{title}: joint angles (limits dashed)", [f"{j} [rad]" for j in robot.joint_names],
                      bounds=(robot.q_min, robot.q_max), windows=windows)
    return paths
