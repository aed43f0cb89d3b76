"""One self-contained HTML page per output, ``DIR/report.html``: what a person opens first.

The page has its style inline and links its figures and video by relative paths, so the folder can be moved,
zipped or served as it is. A run's page: outcome, metrics table, warnings, video, figures and configuration. A
``reproduce`` or ``compare`` page: its table, its figures, the video if rendered, and a link to each run's page. A
campaign's page: its summary with the summary's figures. The markdown aeroarm writes (tables, headings, lists,
images, code) is converted here; nothing else is expected of it.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path
from typing import Any

import yaml

from aeroarm.sim.records import RunMetrics

REPORT = "report.html"
STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f2f4f7; } code, pre { background: #f6f8fa; font-size: 0.85em; }
pre { padding: 0.8em; overflow-x: auto; } img, video { max-width: 100%; margin: 0.5em 0; }
.status-ok { color: #17803d; } .status-bad { color: #b42318; } .warnings li { color: #9a5b00; }
"""


def _inline(text: str) -> str:
    """Escaped text with `code`, **bold**, images and links."""
    escaped = html.escape(text, quote=False)
    escaped = re.sub(r"!\[(.*?)\]\(([^)\s]+)\)", lambda m: f'<img alt="{m[1]}" src="{m[2]}">', escaped)
    escaped = re.sub(r"\[(.*?)\]\(([^)\s]+)\)", lambda m: f'<a href="{m[2]}">{m[1]}</a>', escaped)
    escaped = re.sub(r"`([^`]+)`", r"<code>\1</code>", escaped)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", escaped)


def markdown_html(text: str) -> str:
    """The HTML of aeroarm's own markdown: headings, pipe tables, lists, images, paragraphs, inline code."""
    out: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        if not line.strip():
            i += 1
        elif line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")), 4)
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
            i += 1
        elif line.lstrip().startswith("|"):
            rows = []
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                    rows.append(cells)
                i += 1
            head, *body = rows
            out.append("<table><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr>"
                       + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in body)
                       + "</table>")
        elif line.lstrip().startswith("- "):
            items = []
            while i < len(lines) and (lines[i].lstrip().startswith("- ") or lines[i].startswith("  ")):
                if lines[i].lstrip().startswith("- "):
                    items.append(lines[i].lstrip()[2:].strip())
                elif lines[i].strip():
                    items[-1] += " " + lines[i].strip()
                i += 1
            out.append("<ul>" + "".join(f"<li>{_inline(item)}</li>" for item in items) + "</ul>")
        else:
            paragraph = []
            while i < len(lines) and lines[i].strip() and not lines[i].lstrip().startswith(("#", "|", "- ")):
                paragraph.append(lines[i].strip())
                i += 1
            out.append(f"<p>{_inline(' '.join(paragraph))}</p>")
    return "\n".join(out)


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head>\n<body>\n{body}\n</body></html>\n")


def _video(folder: Path) -> str:
    """The output's videos: video.mp4, and videos/*.mp4 (one per comparison), each with its name."""
    clips = [p.relative_to(folder).as_posix() for p in [folder / "video.mp4", *sorted(folder.glob("videos/*.mp4"))]
             if p.is_file()]
    return ("<h2>Video</h2>" + "".join(f"<p><code>{html.escape(c)}</code></p><video controls src=\"{html.escape(c)}\">"
                                        "</video>" for c in clips)) if clips else ""


def _figures(folder: Path, skip: set[str] = frozenset()) -> str:
    files = [p.relative_to(folder).as_posix() for p in sorted((folder / "figures").glob("*.png"))]
    files = [f for f in files if f not in skip]
    return ("<h2>Figures</h2>" + "".join(f'<img alt="{html.escape(f)}" src="{html.escape(f)}">' for f in files)
            if files else "")


def _number(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return ", ".join(_number(v) for v in value)
    return html.escape(str(value))


RUN_METRICS = (("base RMSE [m] (x, y, z)", "rmse_base_m"), ("EE RMSE [m] (x, y, z, base frame)", "rmse_ee_base_m"),
               ("peak base error [m]", "peak_base_error_m"), ("peak EE error [m]", "peak_ee_error_m"),
               ("final base error [m]", "final_base_error_m"), ("final EE error [m]", "final_ee_error_m"),
               ("mean |yaw error| [rad]", "mean_abs_yaw_error_rad"), ("duration simulated [s]", "duration_s"),
               ("real-time factor", "real_time_factor"))


FILES = (("config.yaml", "the whole scenario; <code>aeroarm run config.yaml</code> reruns this run"),
         ("log.h5", "every control step (HDF5; <code>aeroarm export RUN --csv</code> for CSV)"),
         ("metrics.json", "every metric"), ("video.mp4", "the video"))


def read_metrics(path: Path) -> RunMetrics:
    """A run's ``metrics.json`` as its typed record."""
    return RunMetrics.from_json(json.loads(path.read_text()))


def _surfaces(config: str) -> str:
    """A table of the run's surfaces (its ``config.yaml``), or nothing without any."""
    surfaces = (yaml.safe_load(config) or {}).get("surfaces") or []
    if not surfaces:
        return ""
    fields = ("type", "position", "rpy", "size", "friction", "solref")
    head = "".join(f"<th>{name}</th>" for name in ("", *fields))
    rows = "".join(f"<tr><td>surfaces.{k}</td>" + "".join(f"<td>{html.escape(str(surface.get(name)))}</td>"
                                                          for name in fields) + "</tr>"
                   for k, surface in enumerate(surfaces))
    return f"<h2>Surfaces</h2><table><tr>{head}</tr>{rows}</table>"


def write_run_report(folder: Path) -> Path:
    """``folder/report.html`` of a run folder (its metrics.json, config.yaml, figures/ and video.mp4 if there)."""
    metrics = read_metrics(folder / "metrics.json")
    status = metrics.status.value
    cause = f" — {html.escape(metrics.cause)}" if metrics.cause else ""
    rows = [(label, metrics[key]) for label, key in RUN_METRICS if metrics[key] is not None]
    rows += [(f"violations: {k}", v) for k, v in (metrics.violations or {}).items()]
    qp = metrics.qp
    rows += [] if qp is None else [("QP iterations_mean", qp.iterations_mean), ("QP failures", qp.failures),
                                   ("QP fallbacks", qp.fallbacks)]
    table = "<table>" + "".join(f"<tr><th>{html.escape(label)}</th><td>{_number(value)}</td></tr>"
                                for label, value in rows) + "</table>"
    warnings, scenario, controller = metrics.warnings, metrics.scenario, metrics.controller.name
    config = (folder / "config.yaml").read_text()
    body = [f"<h1>{html.escape(scenario)}: {html.escape(controller)}</h1>",
            f'<p>Status <strong class="status-{"ok" if status == "ok" else "bad"}">{html.escape(status)}</strong>'
            f"{cause}; seed {metrics.seed}.</p>",
            "<h2>Metrics</h2>", table,
            "<h2>Warnings</h2>" + ('<ul class="warnings">' + "".join(f"<li>{html.escape(w)}</li>" for w in warnings)
                                   + "</ul>" if warnings else "<p>None.</p>"),
            _surfaces(config), _video(folder), _figures(folder),
            "<h2>Files</h2><ul>" + "".join(f'<li><a href="{name}">{name}</a>: {what}</li>' for name, what in FILES
                                            if (folder / name).is_file()) + "</ul>",
            f"<details><summary>Configuration</summary><pre>{html.escape(config)}</pre>"
            "</details>"]
    path = folder / REPORT
    path.write_text(_page(f"aeroarm run {scenario}", "\n".join(b for b in body if b)))
    return path


def write_table_report(folder: Path, title: str) -> Path:
    """``folder/report.html`` of a ``reproduce`` or ``compare`` folder: its table.md, figures, video and runs."""
    markdown = (folder / "table.md").read_text()
    runs = sorted(p.parent for p in folder.glob("runs/**/metrics.json"))
    links = []
    for run in runs:
        relative = run.relative_to(folder).as_posix()
        target = f"{relative}/{REPORT}" if (run / REPORT).is_file() else f"{relative}/metrics.json"
        status = read_metrics(run / "metrics.json").status.value
        links.append(f'<li><a href="{html.escape(target)}">{html.escape(relative)}</a>: {html.escape(str(status))}</li>')
    body = [f"<h1>{html.escape(title)}</h1>", markdown_html(markdown), _video(folder), _figures(folder),
            "<h2>Runs</h2><ul>" + "".join(links) + "</ul>" if links else ""]
    path = folder / REPORT
    path.write_text(_page(title, "\n".join(b for b in body if b)))
    return path


def write_markdown_report(folder: Path, markdown: Path, title: str) -> Path:
    """``folder/report.html`` from a markdown file of aeroarm's (a campaign's summary.md) and the figures it shows."""
    path = folder / REPORT
    path.write_text(_page(title, markdown_html(markdown.read_text()) + _video(folder)))
    return path
