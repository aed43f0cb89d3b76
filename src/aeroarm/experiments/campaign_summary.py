"""A campaign's summary at a glance: ``DIR/summary.md`` and ``DIR/figures/`` from its results table.

Status counts and rates; percentiles of the error metrics over the runs that produced them; their empirical
CDFs; each drawn parameter against the worst error and the failure rate in bins; Spearman rank correlations of
the parameters with the errors; the worst runs, each with the command that reruns it alone.
"""

from __future__ import annotations

import shlex
from collections import Counter
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402

from aeroarm.experiments.campaign_spec import CampaignRun, CampaignSpec  # noqa: E402
from aeroarm.io.figures import STYLE  # noqa: E402

ERRORS = {
    "base RMSE norm [mm]": ("metric.rmse_base_m", 1e3),
    "EE RMSE norm [mm]": ("metric.rmse_ee_base_m", 1e3),
    "final base error [mm]": ("metric.final_base_error_m", 1e3),
    "final EE error [mm]": ("metric.final_ee_error_m", 1e3),
    "mean abs yaw error [mrad]": ("metric.mean_abs_yaw_error_rad", 1e3),
}
"""The error metrics summarised: label -> (column, or the prefix of its _x/_y/_z columns, and the scale)."""
WORST = "base RMSE norm [mm]"
BINS = 8
WORST_LISTED = 5


def error_values(table: pa.Table, column: str, scale: float) -> np.ndarray:
    """One error per row (NaN where the run produced none): the column, or the norm of its per-axis columns."""
    names = table.column_names
    if column in names:
        values = [np.nan if v is None else v for v in table.column(column).to_pylist()]
        return scale * np.asarray(values, dtype=float)
    axes = [f"{column}_{axis}" for axis in "xyz"]
    if not all(name in names for name in axes):
        return np.full(table.num_rows, np.nan)
    parts = np.array([[np.nan if v is None else v for v in table.column(name).to_pylist()] for name in axes])
    return scale * np.sqrt((parts**2).sum(axis=0))


def _spearman(x: np.ndarray, y: np.ndarray) -> float | None:
    keep = np.isfinite(x) & np.isfinite(y)
    if keep.sum() < 3 or np.ptp(x[keep]) == 0 or np.ptp(y[keep]) == 0:
        return None
    rank_x, rank_y = (np.argsort(np.argsort(v[keep])).astype(float) for v in (x, y))
    return float(np.corrcoef(rank_x, rank_y)[0, 1])


def _numeric(values: list[Any]) -> np.ndarray | None:
    """A parameter's values as floats (booleans as 0/1), or None for text."""
    if any(isinstance(v, str) for v in values if v is not None):
        return None
    return np.array([np.nan if v is None else float(v) for v in values])


def _binned(x: np.ndarray, worst: np.ndarray, failed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin centres, the worst error and the failure rate per bin (equal-width bins; the distinct values when few)."""
    distinct = np.unique(x[np.isfinite(x)])
    if distinct.size <= BINS:
        index, centres = np.searchsorted(distinct, x), distinct
    else:
        edges = np.linspace(distinct[0], distinct[-1], BINS + 1)
        index, centres = np.clip(np.digitize(x, edges) - 1, 0, BINS - 1), 0.5 * (edges[:-1] + edges[1:])
    worst_in = np.array([np.nanmax(worst[index == k]) if np.isfinite(worst[index == k]).any() else np.nan
                         for k in range(centres.size)])
    rate = np.array([failed[index == k].mean() if (index == k).any() else np.nan for k in range(centres.size)])
    return centres, worst_in, rate


def write_summary(out: Path, spec: CampaignSpec, runs: list[CampaignRun], base: str, table: pa.Table,
                  timing: dict[str, Any] | None) -> Path:
    """Write ``out/summary.md`` and ``out/figures/*.png``; return the summary's path."""
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    status = table.column("status").to_pylist()
    failed = np.array([s != "ok" for s in status])
    errors = {label: error_values(table, column, scale) for label, (column, scale) in ERRORS.items()}
    lines = [f"# Campaign `{spec.name}`", "", f"{table.num_rows} of {len(runs)} runs of `{spec.base}`"
             f" (seed {spec.seed}); {int((~failed).sum())} ok ({100 * (~failed).mean():.1f} %).", ""]
    if timing is not None and timing.get("parallel_efficiency") is not None:
        lines += [f"Ran {timing['ran']} runs in {timing['wall_time_s']:.1f} s on {timing['workers']} workers: "
                  f"serial-equivalent {timing['serial_time_s']:.1f} s, parallel efficiency "
                  f"{timing['parallel_efficiency']:.2f}.", ""]
    lines += ["| status | runs | share |", "|---|---|---|"]
    lines += [f"| {s} | {n} | {100 * n / len(status):.1f} % |" for s, n in sorted(Counter(status).items())]
    lines += ["", "## Errors (runs that produced them)", "", "| error | p50 | p90 | p99 | max |", "|---|---|---|---|---|"]
    for label, values in errors.items():
        v = values[np.isfinite(values)]
        if v.size:
            p50, p90, p99 = np.percentile(v, [50, 90, 99])
            lines.append(f"| {label} | {p50:.2f} | {p90:.2f} | {p99:.2f} | {v.max():.2f} |")
    plt.rcParams.update(STYLE)
    fig, axes = plt.subplots(1, len(errors), figsize=(3.2 * len(errors), 3.0))
    for ax, (label, values) in zip(np.atleast_1d(axes), errors.items()):
        v = np.sort(values[np.isfinite(values)])
        ax.step(v, np.arange(1, v.size + 1) / max(v.size, 1), where="post")
        ax.set_xlabel(label)
    np.atleast_1d(axes)[0].set_ylabel("fraction of runs")
    fig.suptitle("empirical CDFs of the errors")
    fig.tight_layout()
    fig.savefig(figures / "ecdf.png")
    plt.close(fig)
    lines += ["", "![empirical CDFs](figures/ecdf.png)", ""]
    parameters = [name for name in table.column_names if name.startswith("param.")]
    lines += ["## Parameters", ""]
    for name in parameters:
        values = table.column(name).to_pylist()
        if _numeric(values) is None:  # text (a grid of profiles, a robot): one row per value
            lines += [f"`{name[6:]}`:", "", f"| value | runs | not ok | worst {WORST} |", "|---|---|---|---|"]
            for value in sorted(set(values), key=str):
                rows = np.array([v == value for v in values])
                worst = errors[WORST][rows]
                worst_text = f"{np.nanmax(worst):.2f}" if np.isfinite(worst).any() else "–"
                lines.append(f"| {value} | {int(rows.sum())} | {100 * failed[rows].mean():.1f} % | {worst_text} |")
            lines.append("")
    lines += ["Spearman rank correlation of each numeric parameter with each error:", "",
              "| parameter | " + " | ".join(errors) + " |", "|---|" + "---|" * len(errors)]
    plots = []
    for name in parameters:
        x = _numeric(table.column(name).to_pylist())
        if x is None:
            continue
        cells = [_spearman(x, values) for values in errors.values()]
        lines.append(f"| `{name[6:]}` | " + " | ".join("–" if c is None else f"{c:+.2f}" for c in cells) + " |")
        centres, worst, rate = _binned(x, errors[WORST], failed)
        fig, ax = plt.subplots(figsize=(5.0, 3.0))
        ax.plot(centres, worst, "o-", color="C0")
        ax.set_xlabel(name[6:])
        ax.set_ylabel(f"worst {WORST}", color="C0")
        twin = ax.twinx()
        twin.plot(centres, 100 * rate, "s--", color="C3")
        twin.set_ylabel("not ok [%]", color="C3")
        twin.set_ylim(-5, 105)
        twin.grid(False)
        fig.tight_layout()
        file = f"param_{name[6:].replace('.', '_')}.png"
        fig.savefig(figures / file)
        plt.close(fig)
        plots.append(f"![{name[6:]}: worst error and failure rate, binned](figures/{file})")
    lines += ["", *plots, "", f"## The worst runs (not ok first, then by {WORST})", ""]
    order = sorted(range(table.num_rows), key=lambda i: (not failed[i], -np.nan_to_num(errors[WORST][i], nan=np.inf)))
    by_index = {run.index: run for run in runs}
    indices = table.column("run").to_pylist()
    causes = table.column("cause").to_pylist()
    for i in order[:WORST_LISTED]:
        run = by_index[indices[i]]
        command = shlex.join(["aeroarm", "run", base, *(a for o in run.overrides for a in ("--set", o))])
        cause = f" {causes[i]}" if causes[i] else ""
        lines += [f"- run {run.index}: {status[i]}{cause} ({WORST} {errors[WORST][i]:.2f})",
                  "", f"  `{command}`", ""]
    path = out / "summary.md"
    path.write_text("\n".join(lines) + "\n")
    return path
