"""The paper's figure set from a run's arrays (matplotlib, Agg, PNG): tracking of base position, yaw and
end effector (base frame), rotor thrusts, joint torques and joint angles with their limits dashed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from aeroarm.robot.description import RobotDescription  # noqa: E402

AXES = ("x", "y", "z")
STYLE = {"font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.2, "savefig.dpi": 150}


def _tracking(path: Path, time: np.ndarray, actual: np.ndarray, reference: np.ndarray, title: str, unit: str,
              scale: float) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 5.2), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(time, scale * reference[:, i], "k--", label="reference")
        ax.plot(time, scale * actual[:, i], "C0", label="actual")
        ax.set_ylabel(f"{AXES[i]} [{unit}]")
    axes[0].legend(loc="best", ncols=2)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _with_limits(path: Path, time: np.ndarray, values: np.ndarray, low: np.ndarray, high: np.ndarray,
                 title: str, ylabel: str, labels: list[str]) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for i in range(values.shape[1]):
        ax.plot(time, values[:, i], color=f"C{i}", label=labels[i])
    for i, (lo, hi) in enumerate(zip(low, high)):
        color = f"C{i}" if np.ptp(low) > 0 or np.ptp(high) > 0 else "k"
        for bound in (lo, hi):
            if np.isfinite(bound):
                ax.axhline(bound, color=color, linestyle="--", linewidth=0.8)
        if color == "k":
            break
    ax.set_title(title)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.legend(loc="best", ncols=min(5, len(labels)), fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_figures(out_dir: Path, arrays: dict[str, np.ndarray], robot: RobotDescription) -> list[Path]:
    """Write the figure set into ``out_dir``; returns the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    t = arrays["time"]
    airframe = robot.airframe
    rotation = arrays["rotation"]
    yaw = np.unwrap(np.arctan2(rotation[:, 1, 0], rotation[:, 0, 0]))
    paths = {name: out_dir / f"{name}.png" for name in
             ("base_position", "yaw", "end_effector", "rotor_thrusts", "joint_torques", "joint_angles")}
    joints = list(robot.joint_names)
    with plt.rc_context(STYLE):
        _tracking(paths["base_position"], t, arrays["base_position"], arrays["ref_base_position"],
                  "Base position (world)", "m", 1.0)
        fig, ax = plt.subplots(figsize=(6.4, 3.0))
        ax.plot(t, arrays["ref_yaw"], "k--", label="reference")
        ax.plot(t, yaw, "C0", label="actual")
        ax.set(title="Yaw", xlabel="time [s]", ylabel="yaw [rad]")
        ax.legend(loc="best")
        fig.tight_layout()
        fig.savefig(paths["yaw"])
        plt.close(fig)
        _tracking(paths["end_effector"], t, arrays["ee_position_base"], arrays["ref_ee_position_base"],
                  "End-effector position (base frame)", "mm", 1e3)
        n_rotors = arrays["thrusts"].shape[1]
        _with_limits(paths["rotor_thrusts"], t, arrays["thrusts"], np.full(n_rotors, airframe.thrust_min),
                     np.full(n_rotors, airframe.thrust_max), "Commanded rotor thrusts (limits dashed)", "thrust [N]",
                     [f"F{i + 1}" for i in range(n_rotors)])
        _with_limits(paths["joint_torques"], t, arrays["joint_torques"], -robot.torque_max, robot.torque_max,
                     "Commanded joint torques (limits dashed)", "torque [N m]", joints)
        _with_limits(paths["joint_angles"], t, arrays["q"], robot.q_min, robot.q_max,
                     "Joint angles (limits dashed)", "angle [rad]", joints)
    return list(paths.values())
