"""A campaign's summary at a glance: ``DIR/summary.md`` and ``DIR/figures/`` from its results table.

Runs are grouped by grid point (a grid of controller profiles is compared side by side). Per group: status
counts and rates, runs that raised or broke a commanded limit, percentiles of the error metrics over the runs that
produced them and their empirical CDFs; the parameters ranked by their Spearman rank correlation with the errors;
each parameter against the worst error and the failure rate in bins; the worst runs, each with the command that
reruns it alone.
"""

from __future__ import annotations

import json
import math
import shlex
from collections import Counter
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pyarrow as pa

from aeroarm.experiments.campaign import TIMINGS
from aeroarm.experiments.campaign_spec import CampaignRun, CampaignSpec
from aeroarm.io.figures import STYLE, new_figure
from aeroarm.io.report import REPORT, write_markdown_report
from aeroarm.io.run_dir import register_file

ERRORS = {
    "base RMSE [mm]": ("metric.rmse_base_m", 1e3),
    "EE RMSE [mm]": ("metric.rmse_ee_base_m", 1e3),
    "peak base error [mm]": ("metric.peak_base_error_m", 1e3),
    "peak EE error [mm]": ("metric.peak_ee_error_m", 1e3),
    "final base error [mm]": ("metric.final_base_error_m", 1e3),
    "final EE error [mm]": ("metric.final_ee_error_m", 1e3),
    "mean abs yaw error [mrad]": ("metric.mean_abs_yaw_error_rad", 1e3),
}
"""The error metrics summarised: label -> (column, or the prefix of its _x/_y/_z columns (the norm), and the
scale). RMSE norms are the norm of the per-axis RMSEs."""
RANKED = ("base RMSE [mm]", "EE RMSE [mm]", "peak base error [mm]", "peak EE error [mm]")
"""The errors of the rank-correlation table and the ECDF figure."""
WORST = "peak base error [mm]"
"""The error by which bins and runs are ranked."""
VIOLATIONS = ("metric.violations.thrust", "metric.violations.joint_torque", "metric.violations.joint_position")
BINS = 8
WORST_LISTED = 5
RERUNS = "reruns"
PANEL_COLUMNS = 5


def error_values(table: pa.Table, column: str, scale: float) -> np.ndarray:
    """One error per row (NaN where the run produced none): the column, or the norm of its per-axis columns."""
    names = table.column_names
    if column in names:
        return scale * _floats(table.column(column).to_pylist())
    axes = [f"{column}_{axis}" for axis in "xyz"]
    if not all(name in names for name in axes):
        return np.full(table.num_rows, np.nan)
    parts = np.array([_floats(table.column(name).to_pylist()) for name in axes])
    return scale * np.sqrt((parts**2).sum(axis=0))


def _floats(values: list[Any]) -> np.ndarray:
    return np.array([np.nan if v is None else float(v) for v in values])


def _spearman(x: np.ndarray, y: np.ndarray) -> float | None:
    keep = np.isfinite(x) & np.isfinite(y)
    if keep.sum() < 3 or np.ptp(x[keep]) == 0 or np.ptp(y[keep]) == 0:
        return None
    rank_x, rank_y = (_ranks(v[keep]) for v in (x, y))
    return float(np.corrcoef(rank_x, rank_y)[0, 1])


def _ranks(values: np.ndarray) -> np.ndarray:
    """Ranks, ties given their mean rank (a Bernoulli parameter has two values)."""
    order = np.argsort(values, kind="stable")
    ranks = np.empty(values.size)
    ranks[order] = np.arange(values.size, dtype=float)
    _, inverse = np.unique(values, return_inverse=True)
    return (np.bincount(inverse, ranks) / np.bincount(inverse))[inverse]


def _numeric(values: list[Any]) -> np.ndarray | None:
    """A parameter's values as floats (booleans as 0/1), or None for text."""
    if any(isinstance(v, str) for v in values if v is not None):
        return None
    return _floats(values)


def _binned(x: np.ndarray, error: np.ndarray, failed: np.ndarray) -> tuple[np.ndarray, ...]:
    """Bin centres and, per bin, the worst and the median error and the failure rate (equal-width bins; the
    distinct values when few)."""
    distinct = np.unique(x[np.isfinite(x)])
    if distinct.size <= BINS:
        index, centres = np.searchsorted(distinct, x), distinct
    else:
        edges = np.linspace(distinct[0], distinct[-1], BINS + 1)
        index, centres = np.clip(np.digitize(x, edges) - 1, 0, BINS - 1), 0.5 * (edges[:-1] + edges[1:])
    inside = [error[(index == k) & np.isfinite(error)] for k in range(centres.size)]
    worst = np.array([v.max() if v.size else np.nan for v in inside])
    median = np.array([np.median(v) if v.size else np.nan for v in inside])
    rate = np.array([failed[index == k].mean() if (index == k).any() else np.nan for k in range(centres.size)])
    return centres, worst, median, rate


def _groups(spec: CampaignSpec, runs: list[CampaignRun], table: pa.Table) -> dict[str, np.ndarray]:
    """Row masks by grid point, labelled by its values (``field=value`` when the grid has several fields)."""
    by_index = {run.index: run for run in runs}
    points = [by_index[i].grid for i in table.column("run").to_pylist()]
    label = (lambda p: str(next(iter(p.values())))) if len(spec.grid) == 1 else \
        (lambda p: ", ".join(f"{k}={v}" for k, v in p.items()) or "all runs")
    labels = [label(p) for p in points]
    return {name: np.array([lab == name for lab in labels]) for name in dict.fromkeys(labels)}


def _count(n: int, one: str, many: str | None = None) -> str:
    """``n`` and the noun, ``one`` or ``many`` (default: ``one`` + s)."""
    return f"{n} {one if n == 1 else many or one + 's'}"


def _percent(count: int, total: int) -> str:
    return f"{count} ({100 * count / total:.1f} %)" if total else "0"


def write_summary(out: Path, spec: CampaignSpec, runs: list[CampaignRun], base: str, table: pa.Table,
                  ) -> Path:
    """Write ``out/summary.md``, ``out/figures/*.png`` and the page ``out/report.html``; return the summary's
    path."""
    figures = out / "figures"
    for stale in [*figures.glob("*.png"), *(out / RERUNS).glob("run-*.yaml")]:  # an earlier summary's
        stale.unlink()
    figures.mkdir(parents=True, exist_ok=True)
    for name in ("summary.md", REPORT, "figures/ecdf.png", "figures/parameters.png"):  # listed before written
        register_file(out / name)
    status = table.column("status").to_pylist()
    failed = np.array([s != "ok" for s in status])
    groups = _groups(spec, runs, table)
    errors = {label: error_values(table, column, scale) for label, (column, scale) in ERRORS.items()}
    names = list(groups)
    lines = [f"# Campaign `{spec.name}`", "", f"{table.num_rows} of {len(runs)} runs of `{spec.base}` (campaign seed "
             f"{spec.seed}{', the same draws at every grid point' if spec.paired and spec.grid else ''}); "
             f"{int((~failed).sum())} ok ({100 * (~failed).mean():.1f} %).", ""]
    timings = [json.loads(line) for line in (out / TIMINGS).read_text().splitlines()] if (out / TIMINGS).is_file() else []
    for timing in timings:  # every invocation that ran runs (a resumed campaign has several)
        lines += [f"An invocation ran {_count(timing['ran'], 'run')} in {timing['wall_time_s']:.1f} s on "
                  f"{_count(timing['workers'], 'worker process', 'worker processes')}: serial-equivalent {timing['serial_time_s']:.1f} s (the sum of the runs' wall "
                  f"times), parallel efficiency {timing['parallel_efficiency']:.2f} (serial-equivalent / (workers × "
                  "wall time)).", ""]
    lines += _status_table(table, status, groups)
    lines += ["## Errors (runs that produced them)", "", "| error | runs | p50 | p90 | p99 | max |",
              "|---|---|---|---|---|---|"]
    for label, values in errors.items():
        for name in names:
            v = values[groups[name] & np.isfinite(values)]
            if v.size:
                p50, p90, p99 = np.percentile(v, [50, 90, 99])
                lines.append(f"| {label} | {name} | {p50:.2f} | {p90:.2f} | {p99:.2f} | {v.max():.2f} |")
    _ecdf_figure(figures / "ecdf.png", errors, groups)
    lines += ["", "![empirical CDFs of the errors](figures/ecdf.png)", ""]
    parameters = [n for n in table.column_names if n.startswith("param.") and n[6:] not in spec.grid]
    numeric = {n[6:]: x for n in parameters if (x := _numeric(table.column(n).to_pylist())) is not None
               and np.unique(x[np.isfinite(x)]).size > 1}
    ranked, order = _ranked_table(numeric, errors, groups)
    lines += ranked
    if numeric:
        _parameter_figure(figures / "parameters.png", {name: numeric[name] for name in order}, errors[WORST], failed,
                          groups)
        lines += [f"![each parameter against the worst and median {WORST} and the share not ok, binned](figures/parameters.png)",
                  ""]
    for name in parameters:
        values = table.column(name).to_pylist()
        if _numeric(values) is None:  # text (a robot, a controller type): one row per value and group
            lines += [f"`{name[6:]}`:", "", f"| value | group | runs | not ok | worst {WORST} |", "|---|---|---|---|---|"]
            for value in sorted(set(values), key=str):
                for group in names:
                    rows = np.array([v == value for v in values]) & groups[group]
                    if rows.any():
                        worst = errors[WORST][rows]
                        text = f"{np.nanmax(worst):.2f}" if np.isfinite(worst).any() else "–"
                        lines.append(f"| {value} | {group} | {int(rows.sum())} | {100 * failed[rows].mean():.1f} % "
                                     f"| {text} |")
            lines.append("")
    lines += _worst_runs(out, spec.name, table, runs, base, status, failed, errors[WORST], groups)
    path = out / "summary.md"
    path.write_text("\n".join(lines) + "\n")
    write_markdown_report(out, path, f"aeroarm campaign {spec.name}")
    return path


def _status_table(table: pa.Table, status: list[str], groups: dict[str, np.ndarray]) -> list[str]:
    """Runs per status and group, then the ok runs with warnings (an error or saturation above its warning level),
    the runs that raised and those that broke a commanded limit."""
    names = list(groups)
    lines = ["| status | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    counts = {name: Counter(s for s, inside in zip(status, groups[name]) if inside) for name in names}
    for s in sorted(set(status)):
        lines.append(f"| {s} | " + " | ".join(_percent(counts[n][s], int(groups[n].sum())) for n in names) + " |")
    warned = np.array([s == "ok" and (w or 0) > 0 for s, w in zip(status, table.column("warnings").to_pylist())])
    raised = np.array([bool(e) for e in table.column("error").to_pylist()])
    present = [c for c in VIOLATIONS if c in table.column_names]
    violating = np.nansum([_floats(table.column(c).to_pylist()) for c in present], axis=0) > 0 if present else \
        np.zeros(table.num_rows, dtype=bool)
    for label, mask in (("of which ok with warnings", warned), ("raised an error", raised),
                        ("broke a commanded limit", violating)):
        lines.append(f"| {label} | " + " | ".join(str(int((mask & groups[n]).sum())) for n in names) + " |")
    return lines + [""]


def _ranked_table(numeric: dict[str, np.ndarray], errors: dict[str, np.ndarray],
                  groups: dict[str, np.ndarray]) -> tuple[list[str], list[str]]:
    """The table of the parameters ranked by their largest |Spearman ρ| with the errors of RANKED within each
    group, and their names in that order."""
    n = min(int(g.sum()) for g in groups.values())
    noise = 1.96 / math.sqrt(n - 1) if n > 1 else math.inf
    columns = [(group, label) for group in groups for label in RANKED]
    lines = ["## The parameters that matter most", "",
             "Spearman rank correlation ρ of each parameter with each error, within each group; sorted by the "
             f"largest |ρ|. With {n} runs a group, |ρ| below {noise:.2f} (1.96/√(n − 1)) is within the noise of "
             "uncorrelated draws.", "",
             "| parameter | " + " | ".join(f"{label} ({group})" for group, label in columns) + " |",
             "|---|" + "---|" * len(columns)]
    rows = []
    for name, x in numeric.items():
        cells = [_spearman(x[groups[group]], errors[label][groups[group]]) for group, label in columns]
        rows.append((max((abs(c) for c in cells if c is not None), default=0.0), name, cells))
    rows.sort(key=lambda row: -row[0])
    lines += [f"| `{name}` | " + " | ".join("–" if c is None else f"{c:+.2f}" for c in cells) + " |"
              for _, name, cells in rows]
    return lines + [""], [name for _, name, _ in rows]


def _ecdf_figure(path: Path, errors: dict[str, np.ndarray], groups: dict[str, np.ndarray]) -> None:
    with matplotlib.rc_context(STYLE):
        fig, axes = new_figure(1, len(RANKED), figsize=(3.2 * len(RANKED), 3.0))
        axes = axes[0]
        for ax, label in zip(axes, RANKED):
            for name, rows in groups.items():
                v = np.sort(errors[label][rows & np.isfinite(errors[label])])
                ax.step(v, np.arange(1, v.size + 1) / max(v.size, 1), where="post", label=name)
            finite = errors[label][np.isfinite(errors[label])]
            if finite.size and finite.min() > 0 and finite.max() > 10 * finite.min():
                ax.set_xscale("log")
            ax.set_xlabel(label)
        axes[0].set_ylabel("fraction of runs")
        if len(groups) > 1:
            axes[0].legend()
        fig.suptitle("empirical CDFs of the errors")
        fig.tight_layout()
        fig.savefig(path)


def _parameter_figure(path: Path, numeric: dict[str, np.ndarray], worst: np.ndarray, failed: np.ndarray,
                      groups: dict[str, np.ndarray]) -> None:
    """One panel per parameter: the worst (solid) and median (dotted) error in each bin per group and, where any
    run was not ok, the share not ok (dashed, right axis)."""
    rows = math.ceil(len(numeric) / PANEL_COLUMNS)
    columns = min(len(numeric), PANEL_COLUMNS)
    with matplotlib.rc_context(STYLE):
        fig, axes = new_figure(rows, columns, figsize=(3.2 * columns, 2.4 * rows))
        for ax, (name, x) in zip(axes.flat, numeric.items()):
            twin = ax.twinx() if failed.any() else None
            for k, (group, inside) in enumerate(groups.items()):
                centres, worst_in, median, rate = _binned(x[inside], worst[inside], failed[inside])
                ax.plot(centres, worst_in, "o-", color=f"C{k}", markersize=3, label=f"{group}: worst")
                ax.plot(centres, median, ":", color=f"C{k}", label=f"{group}: median")
                if twin is not None:
                    twin.plot(centres, 100 * rate, "s--", color=f"C{k}", markersize=3, alpha=0.6)
            if twin is not None:
                twin.set_ylim(-5, 105)
                twin.grid(False)
                twin.set_ylabel("not ok [%] (dashed)")
            ax.set_xlabel(name, fontsize=7)
            ax.set_ylabel(WORST, fontsize=7)
        for ax in list(axes.flat)[len(numeric):]:
            ax.set_visible(False)
        axes.flat[0].legend(fontsize=6)
        fig.suptitle(f"worst and median {WORST} per bin of each parameter" + (" and share not ok" if failed.any() else ""))
        fig.tight_layout()
        fig.savefig(path)


def _worst_runs(out: Path, campaign: str, table: pa.Table, runs: list[CampaignRun], base: str, status: list[str],
                failed: np.ndarray, worst: np.ndarray, groups: dict[str, np.ndarray]) -> list[str]:
    """The worst runs of each group (not ok first, then by the WORST error), each with its scenario written to
    ``out/reruns/run-K.yaml`` (the base with the run's overrides, validated, named ``CAMPAIGN-run-K`` so that each
    rerun has its own folder runs/CAMPAIGN-run-K) and the command that reruns it."""
    from aeroarm.sim.scenario import load_scenario, scenario_yaml

    by_index = {run.index: run for run in runs}
    indices = table.column("run").to_pylist()
    causes = table.column("cause").to_pylist()
    (out / RERUNS).mkdir(exist_ok=True)
    lines = [f"## The worst runs (not ok first, then by {WORST})", "",
             f"Each run's scenario is in `{RERUNS}/run-K.yaml`; `aeroarm run` on it reruns that run alone, with its "
             "log and figures.", ""]
    for group, inside in groups.items():
        order = sorted(np.flatnonzero(inside), key=lambda i: (not failed[i], -np.nan_to_num(worst[i], nan=-np.inf)))
        if len(groups) > 1:
            lines += [f"### {group}", ""]
        for i in order[:WORST_LISTED]:
            run = by_index[indices[i]]
            scenario = out / RERUNS / f"run-{run.index}.yaml"
            register_file(scenario)
            scenario.write_text(scenario_yaml(load_scenario(base, [*run.overrides, f"name={campaign}-run-{run.index}"])))
            cause = f" ({causes[i]})" if causes[i] else ""
            value = f"{worst[i]:.2f}" if np.isfinite(worst[i]) else "–"
            lines += [f"- run {run.index}: {status[i]}{cause}, {WORST} {value}: "
                      f"`{shlex.join(['aeroarm', 'run', str(scenario)])}`"]
        lines.append("")
    return lines
