"""The paper's experiments (Section 4): S1 and S2 with and without the integral, each with the paper's gains
and with the ``tuned`` profile, and S3 (sensors and estimators in the loop) with the integral, on the paper's
uncertainty; a table beside the paper's numbers and overlay figures. Runs execute in parallel worker
processes; every run keeps its own run directory."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from aeroarm.errors import InputError
from aeroarm.io.figures import write_comparison
from aeroarm.io.report import write_table_report
from aeroarm.io.log import Columns
from aeroarm.experiments.execution import checked_jobs, run_jobs
from aeroarm.sim.records import RunMetrics
from aeroarm.sim.scenario import Scenario, load_scenario


@dataclass(frozen=True)
class Experiment:
    scenario: str
    profile: str
    integral: bool

    @property
    def key(self) -> str:
        return f"{self.scenario}-{self.profile}-{'integral' if self.integral else 'no-integral'}"

    @property
    def overrides(self) -> list[str]:
        return [f"controller.profile={self.profile}", f"controller.integral={str(self.integral).lower()}"]


EXPERIMENTS = tuple(
    Experiment(scenario, profile, integral)
    for scenario in ("s1-setpoint", "s2-tracking")
    for profile in ("paper", "tuned")
    for integral in (True, False)
) + (Experiment("s3-sensing", "paper", True), Experiment("s3-sensing", "tuned", True))

PAPER_REPORTED = {
    # Section 4, multi-set-point tracking; QP: quadprog, "an average of three iterations per control step".
    ("s2-tracking", True): {"rmse_base_m": [0.0038, 0.0017, 0.0118], "rmse_ee_base_m": [0.0038, 0.0017, 0.0022],
                            "mean_abs_yaw_error_rad": 0.0106, "qp_iterations": 3.0},
    ("s2-tracking", False): {"rmse_base_m": [0.3635, 0.2058, 0.1075], "rmse_ee_base_m": [0.0609, 0.0200, 0.0355],
                             "mean_abs_yaw_error_rad": 0.0509, "qp_iterations": 3.0},
}


def experiment_scenario(experiment: Experiment, overrides: list[str]) -> Scenario:
    """The scenario of ``experiment`` with the command's ``overrides``."""
    return load_scenario(experiment.scenario, [*experiment.overrides, *overrides])


def run_all(out: Path, experiments: tuple[Experiment, ...] = EXPERIMENTS, overrides: list[str] = (),
            workers: int = 2, done: Callable[[str, RunMetrics], None] | None = None,
            scheduler: str | None = None) -> dict[str, RunMetrics]:
    """Metrics by experiment key (in the order of ``experiments``); run directories in ``out/runs/KEY``.
    ``overrides`` (``key=value``) apply to every experiment; ``done(key, metrics)`` is called as each finishes;
    the runs go to ``workers`` local processes or the Dask ``scheduler`` (:mod:`aeroarm.experiments.execution`)."""
    overrides = list(overrides)
    for item in overrides:
        if item.split("=", 1)[0].strip() in ("controller.type", "controller.profile", "controller.integral", "controller"):
            raise InputError(f"{item}: reproduce runs the paper's controller (wbc-qp) and sets "
                             "controller.profile and controller.integral itself", option="--set")
    scenarios = [experiment_scenario(e, overrides) for e in experiments]
    return run_jobs(lambda: checked_jobs(out, {e.key: scenario for e, scenario in zip(experiments, scenarios)}),
                    workers, done, scheduler)[1]


def _mm(values: list[float]) -> str:
    return ", ".join(f"{1e3 * v:.2f}" for v in values)


def table_markdown(experiments: tuple[Experiment, ...], metrics: dict[str, RunMetrics]) -> str:
    """Our numbers beside the paper's (its reported S2 numbers; S1 it reports only as plots)."""
    header = ("| Scenario | Gains | Integral | Status | RMSE base x, y, z [mm] | RMSE EE (base) x, y, z [mm] "
              "| mean abs yaw err. [rad] | final base err. [mm] | QP iter. mean (solver) | violations |")
    lines = [header, "|" + "---|" * (header.count("|") - 1)]
    reported_done: set[tuple[str, bool]] = set()
    for e in experiments:
        key = (e.scenario, e.integral)
        if key in PAPER_REPORTED and key not in reported_done:
            p = PAPER_REPORTED[key]
            lines.append(f"| {e.scenario} | paper (reported) | {'on' if e.integral else 'off'} | — | "
                         f"{_mm(p['rmse_base_m'])} | {_mm(p['rmse_ee_base_m'])} | {p['mean_abs_yaw_error_rad']:.4f} "
                         f"| — | {p['qp_iterations']:.1f} (quadprog) | 0 |")
            reported_done.add(key)
        m = metrics[e.key]
        if m["rmse_base_m"] is None:  # stopped before its first control step
            lines.append(f"| {e.scenario} | {e.profile} | {'on' if e.integral else 'off'} | {m['status']}: "
                         f"{m['cause']} |" + " — |" * 6)
            continue
        violations = sum(m["violations"].values())
        lines.append(f"| {e.scenario} | {e.profile} | {'on' if e.integral else 'off'} | {m['status']} | "
                     f"{_mm(m['rmse_base_m'])} | {_mm(m['rmse_ee_base_m'])} | {m['mean_abs_yaw_error_rad']:.4f} | "
                     f"{1e3 * m['final_base_error_m']:.3f} | {m['qp']['iterations_mean']:.2f} ({m['qp']['solver']}) "
                     f"| {violations} |")
    return "\n".join(lines) + "\n"


def estimation_markdown(experiments: tuple[Experiment, ...], metrics: dict[str, RunMetrics]) -> str:
    """Estimate-vs-truth errors of the runs with sensing (empty when there are none)."""
    rows = [e for e in experiments if "estimation" in metrics[e.key]]
    if not rows:
        return ""
    lines = ["State estimation (estimate - truth, RMSE):", "",
             "| Scenario | Gains | position x, y, z [mm] | attitude [mrad] | tilt [mrad] | yaw [mrad] "
             "| joints max [mrad] | real-time factor |", "|---|---|---|---|---|---|---|---|"]
    for e in rows:
        m = metrics[e.key]
        est = m["estimation"]
        lines.append(f"| {e.scenario} | {e.profile} | {_mm(est['rmse_position_m'])} | {1e3 * est['rmse_attitude_rad']:.2f} "
                     f"| {1e3 * est['rmse_tilt_rad']:.2f} | {1e3 * est['rmse_yaw_rad']:.2f} "
                     f"| {1e3 * max(est['rmse_joint_rad']):.2f} | {m['real_time_factor']:.1f} |")
    return "\n".join(lines) + "\n"


def comparisons(experiments: tuple[Experiment, ...]) -> list[tuple[str, str, dict[str, str]]]:
    """The runs shown together (overlay figures, side-by-side videos): (file stem, title, {label: experiment key});
    with and without the integral per scenario and profile, or the profiles side by side when a scenario runs
    one integral setting."""
    shown = []
    for scenario in dict.fromkeys(e.scenario for e in experiments):
        group = [e for e in experiments if e.scenario == scenario]
        if len({e.integral for e in group}) > 1:
            for profile in dict.fromkeys(e.profile for e in group):
                shown.append((f"{scenario}-{profile}", f"{scenario}, {profile} gains",
                              {f"integral {'on' if e.integral else 'off'}": e.key for e in group if e.profile == profile}))
        else:
            shown.append((scenario, scenario, {f"{e.profile} gains": e.key for e in group}))
    return shown


def write_report(out: Path, experiments: tuple[Experiment, ...], metrics: dict[str, RunMetrics]) -> list[Path]:
    """``out/table.md``, the with/without-integral overlay figures ``out/figures/SCENARIO-PROFILE_*.png`` and the
    page ``out/report.html``."""
    figures = []
    for stem, title, runs in comparisons(experiments):
        figures += write_comparison(out / "figures", stem, title,
                                    {label: Columns(out / "runs" / key / "log.h5") for label, key in runs.items()})
    seeds = sorted({m["seed"] for m in metrics.values()})
    text = [
        "# aeroarm reproduce: the paper's Section 4 experiments",
        "",
        "Paper uncertainty (link masses and inertias -10 % in the controller model, products of inertia dropped,",
        "plant joint damping 5e-4 N m s/rad); metrics on the true state at the control rate.",
        "The paper's rows are its reported numbers (MATLAB/Simscape, its own arm and waypoints); our arm and",
        "waypoints are representative (the paper's CAD is not public), so compare trends, not digits.",
        "QP iterations are the solver's own count: quadprog counts the 2 underactuation equalities, DAQP does not.",
        "",
        table_markdown(experiments, metrics),
        estimation_markdown(experiments, metrics),
        f"Seed {', '.join(map(str, seeds))}. Each run's config, log, metrics and figures are in `runs/KEY/`; the",
        "with/without-integral overlays are in `figures/`.",
        "",
    ]
    (out / "table.md").write_text("\n".join(text))
    return [out / "table.md", *figures, write_table_report(out, "aeroarm reproduce")]
