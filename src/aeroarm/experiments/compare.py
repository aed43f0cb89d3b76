"""Controllers side by side: one scenario run once per controller type, a table and overlay figures.

Each controller runs with its own configuration: the scenario's ``controller`` section configures the types of
its family (``wbc-qp`` and ``wbc-unconstrained`` share one), the others start from their defaults; a
``--set controller.FIELD=...`` applies to every type that has FIELD. Everything else in the scenario is the same
for all.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

from aeroarm.control.config import ControllerConfig
from aeroarm.control.spec import CONFIGS, CONTROLLER_TYPES
from aeroarm.errors import InputError
from aeroarm.experiments.execution import checked_jobs, run_jobs
from aeroarm.io.figures import Window, write_comparison
from aeroarm.io.report import write_table_report
from aeroarm.io.log import Columns
from aeroarm.robot.description import RobotDescription
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.scenario import Scenario, load_scenario, scenario_tree


def controller_types(text: str | None, contact: bool = False) -> list[str]:
    """The ``--controllers`` list (comma-separated), each a known type, no repeats; when not given, all types, or with
    a scenario that has a contact plan (``contact``) the types with a contact mode (the whole-body controllers)."""
    if text is None:
        return [kind for kind in CONTROLLER_TYPES if not contact or CONFIGS[kind] is ControllerConfig]
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in CONFIGS]
    if unknown or not names or len(set(names)) != len(names):
        raise InputError(f"--controllers {text}: expected distinct names from {', '.join(CONTROLLER_TYPES)}, "
                         "separated by commas")
    return names


def scenarios_per_controller(name_or_path: str, types: Sequence[str], overrides: Sequence[str]) -> dict[str, Scenario]:
    """The scenario as each controller type runs it (see the module docstring), validated."""
    for item in overrides:
        if item.split("=", 1)[0].strip() in ("controller", "controller.type"):
            raise InputError(f"{item}: compare sets the controller type itself (use --controllers)", option="--set")
    section = scenario_tree(name_or_path).get("controller") or {}
    if not isinstance(section, dict):
        raise InputError(f"{name_or_path}: controller: expected a mapping of controller fields")
    given = section.get("type", "wbc-qp")
    if given not in CONFIGS:
        raise InputError(f"{name_or_path}: controller.type: unknown type {given!r} (expected one of "
                         f"{', '.join(CONTROLLER_TYPES)})")
    fields = {item: _controller_field(item) for item in overrides}
    for item, field in fields.items():
        if field is not None and not any(field in CONFIGS[kind].model_fields for kind in types):
            raise InputError(f"{item}: controller.{field}: none of the compared controllers "
                             f"({', '.join(types)}) takes it", option="--set")
    scenarios = {}
    for kind in types:
        config = CONFIGS[kind]
        kept = {k: v for k, v in section.items() if k != "type"} if config is CONFIGS[given] else {}
        sets = [item for item, field in fields.items() if field is None or field in config.model_fields]
        scenarios[kind] = load_scenario(name_or_path, [f"controller={json.dumps({**kept, 'type': kind})}", *sets])
    return scenarios


def _controller_field(item: str) -> str | None:
    """The controller field a ``--set controller.FIELD...=value`` changes; None for any other field."""
    key = item.split("=", 1)[0].strip()
    return key.removeprefix("controller.").split(".", 1)[0] if key.startswith("controller.") else None


def run_comparison(out: Path, scenarios: dict[str, Scenario], workers: int = 2,
                   done: Callable[[str, RunMetrics], None] | None = None,
                   scheduler: str | None = None) -> tuple[dict[str, RunMetrics], RobotDescription]:
    """Run every scenario into ``out/runs/TYPE`` (on ``workers`` local processes or the Dask ``scheduler``); the
    metrics by type and the true robot. All are built (and so checked) before the first run starts."""
    jobs, metrics = run_jobs(lambda: checked_jobs(out, scenarios), workers, done, scheduler)
    return metrics, jobs[0].setup.truth


def _mm(values: list[float] | None) -> str:
    return "—" if values is None else ", ".join(f"{1e3 * v:.1f}" for v in values)


def _groups(values: dict | None, fmt: str = "{}") -> str:
    return "—" if values is None else " / ".join(fmt.format(v) for v in values.values())


def table_markdown(metrics: dict[str, RunMetrics]) -> str:
    """One row per controller: status, tracking, limits and cost."""
    header = ("| Controller | Status | RMSE base x, y, z [mm] | RMSE EE (base) x, y, z [mm] | mean abs yaw err. [rad] "
              "| final base / EE err. [mm] | violations thrust / torque / position [steps] "
              "| clipped thrust / torque [steps] | time at limit thrust / torque / position [s] "
              "| QP rows active thrust / torque / position [% steps] | control step median [µs] |")
    lines = [header, "|" + "---|" * (header.count("|") - 1)]
    for kind, m in metrics.items():
        status = m["status"] if not m["cause"] else f"{m['status']}: {m['cause']}"
        if m["rmse_base_m"] is None:
            lines.append(f"| {m['controller']['name']} | {status} |" + " — |" * 9)
            continue
        qp = m["qp"]
        fractions = {} if qp is None else qp["active_fraction"]
        active = "—" if qp is None else " / ".join(f"{100 * fractions[k]:.1f}" if k in fractions else "none"
                                                   for k in ("thrust", "joint_torque", "joint_position"))
        finals = f"{1e3 * m['final_base_error_m']:.1f} / {1e3 * m['final_ee_error_m']:.1f}"
        lines.append(f"| {m['controller']['name']} | {status} | {_mm(m['rmse_base_m'])} | {_mm(m['rmse_ee_base_m'])} "
                     f"| {m['mean_abs_yaw_error_rad']:.4f} | {finals} | {_groups(m['violations'])} "
                     f"| {_groups(m['clipped_steps'])} | {_groups(m['time_at_limit_s'], '{:.2f}')} | {active} "
                     f"| {m['control_step_us']['median']:.0f} |")
    return "\n".join(lines) + "\n"


def _label(metrics: RunMetrics) -> str:
    """A run's legend entry: the controller's name, and how and when it stopped if it is not ``ok``."""
    name = metrics["controller"]["name"]
    return name if metrics["status"] == "ok" else f"{name}: {metrics['status']} {metrics['cause'].split(':')[0]}"


def write_report(out: Path, scenario: str, metrics: dict[str, RunMetrics], robot: RobotDescription,
                 windows: Sequence[Window] = ()) -> list[Path]:
    """``out/table.md`` and the overlay figures ``out/figures/compare_*.png`` (base, yaw, end effector, rotor
    thrusts and joint angles with their limits; the disturbance ``windows`` shaded)."""
    runs = {_label(m): Columns(out / "runs" / kind / "log.h5") for kind, m in metrics.items()
            if m["rmse_base_m"] is not None}
    figures = write_comparison(out / "figures", "compare", scenario, runs, robot, windows) if runs else []
    seeds = sorted({m["seed"] for m in metrics.values()})
    text = [
        f"# aeroarm compare: {scenario}",
        "",
        "Metrics on the true state at the control rate. Violations count steps whose applied command (or measured",
        "joint angle) is beyond its limit; clipped steps count steps on which a controller's own command had to be",
        "clipped to the actuator limits (the QP's command meets them by construction); time at limit is the time",
        "the applied command sat at a bound (a joint within 1 mrad of its limit). QP rows active: the fraction of",
        "control steps on which at least one row of that limit was active in the QP.",
        "",
        table_markdown(metrics),
        f"Seed {', '.join(map(str, seeds))}. Each run's config, log, metrics and figures are in `runs/TYPE/`; the",
        "overlays are in `figures/`.",
        "",
    ]
    (out / "table.md").write_text("\n".join(text))
    return [out / "table.md", *figures, write_table_report(out, f"aeroarm compare {scenario}")]
