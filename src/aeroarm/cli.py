"""The `aeroarm` command. Exit codes: 0 ok, 1 a run lost tracking, diverged or failed (reported with time and
cause), 2 bad input (one line naming the file or field; nothing written), 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM); a failure to write (a full disk) is exit 1 with one line. Interrupted or not, an earlier output is
never left half-replaced."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from aeroarm import interrupts
from aeroarm.errors import InputError, SimulationError
from aeroarm.versions import version_line

if TYPE_CHECKING:
    from aeroarm.sim.records import RunMetrics
    from aeroarm.viz.video import VideoInfo

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 130, 143
MAX_CHECK_STATES = 10_000
"""`model check --states` at most (about 0.5 ms a state here: seconds)."""


def _model_check(args: argparse.Namespace) -> int:
    from aeroarm.model.check import check_model
    from aeroarm.robot.loader import load_robot

    report = check_model(load_robot(args.robot), n_states=args.states, seed=args.seed)
    if args.json:
        print(json.dumps(report.as_dict()))
    else:
        print(f"robot            {report.robot}")
        print(f"total mass       {report.total_mass_kg:.4f} kg")
        print("hover thrusts    " + ", ".join(f"{f:.3f}" for f in report.hover_thrusts_N) + " N (arm at home)")
        print(f"thrust/weight    {report.thrust_to_weight:.2f}")
        print(f"plant vs model on {report.n_states} random states:")
        for key, value in report.errors.items():
            tol = report.tolerances[key]
            print(f"  {key:<20} {value:10.3e}  (tolerance {tol:.0e})  {'ok' if value <= tol else 'FAIL'}")
        print("agreement: " + ("ok" if report.ok else "FAILED"))
    return EXIT_OK if report.ok else EXIT_FAILED


def _video_backend(args: argparse.Namespace) -> None:
    """With --video, the offscreen GL backend chosen before anything imports MuJoCo (which fixes it then), and
    checked to work before any run starts."""
    if args.video:
        from aeroarm.viz.backend import choose_backend

        choose_backend()


def _run(args: argparse.Namespace) -> int:
    from aeroarm.io.run_dir import check_output_directory, staged_directory
    from aeroarm.sim.scenario import load_scenario

    overrides = list(args.set or [])
    if args.seed is not None:
        overrides.append(f"seed={args.seed}")
    scenario = load_scenario(args.scenario, overrides)
    out = check_output_directory(_out_path(args.out, Path("runs") / scenario.name), "run")
    _check_videos(args, [(scenario.duration_s, 1)], out)
    _video_backend(args)
    from aeroarm.experiments.run_dir import simulate_into
    from aeroarm.sim.preflight import check_disk
    from aeroarm.sim.runner import build

    setup = build(scenario)  # pre-flight: the robot, the reference and hover feasibility, before anything is written
    check_disk([setup.footprint], out)
    with staged_directory(out, "run") as staging, _progress(scenario.duration_s, quiet=args.quiet) as progress:
        metrics = simulate_into(staging, scenario, setup, progress)
        if args.video:
            from aeroarm.io.report import write_run_report

            video = _write_video([staging], staging / "video.mp4", args)
            write_run_report(staging)
    if args.video:
        print(f"{scenario.name}: {video.frames} frames rendered in {video.seconds:.1f} s", file=sys.stderr)
    if args.json:
        print(json.dumps(metrics.to_json()))
    else:
        print(f"{scenario.name}: {metrics.status} {metrics.cause}".rstrip())
        if metrics.rmse_base_m is not None:
            print("  rmse base [mm]      " + ", ".join(f"{1e3 * v:.2f}" for v in metrics.rmse_base_m))
            print("  rmse ee (base) [mm] " + ", ".join(f"{1e3 * v:.2f}" for v in metrics.rmse_ee_base_m))
            print(f"  mean |yaw error|    {metrics.mean_abs_yaw_error_rad:.4f} rad")
            print(f"  violations          {metrics.violations}")
        for warning in metrics.warnings:
            print(f"  warning             {warning}")
        print(f"  written to          {out}")
    if not metrics.ok:
        print(f"aeroarm: simulation {metrics.status}: {metrics.cause}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _reproduce(args: argparse.Namespace) -> int:
    from aeroarm.io.run_dir import check_output_directory, staged_directory
    from aeroarm.experiments.reproduce import EXPERIMENTS, comparisons, experiment_scenario, run_all, write_report

    out = check_output_directory(_out_path(args.out, None), "reproduce")
    if args.video:
        by_key = {experiment.key: experiment for experiment in EXPERIMENTS}
        _check_videos(args, [(max(experiment_scenario(by_key[key], list(args.set or [])).duration_s
                                  for key in runs.values()), len(runs))
                             for _, _, runs in comparisons(EXPERIMENTS)], out / "videos")
    _video_backend(args)

    def done(key: str, metrics: RunMetrics) -> None:
        if not args.quiet:
            print(f"  {key:<32} {metrics.status:<8} {metrics.wall_time_s:6.1f} s", file=sys.stderr)

    with staged_directory(out, "reproduce") as staging:
        metrics = run_all(staging, EXPERIMENTS, list(args.set or []), workers=args.workers, done=done,
                          scheduler=args.scheduler)
        if args.video:  # one clip per comparison, its runs side by side
            for stem, _, runs in comparisons(EXPERIMENTS):
                _write_video([staging / "runs" / key for key in runs.values()], staging / "videos" / f"{stem}.mp4",
                             args)
        write_report(staging, EXPERIMENTS, metrics)
        table = (staging / "table.md").read_text()
    failed = {k: m.cause for k, m in metrics.items() if not m.ok}
    if args.json:
        print(json.dumps({"out": str(out), "table": str(out / "table.md"),
                          "runs": {k: m.to_json() for k, m in metrics.items()}}))
    else:
        print(table)
        print(f"written to {out}")
    for key, cause in failed.items():
        print(f"aeroarm: {key}: simulation failed: {cause}", file=sys.stderr)
    return EXIT_FAILED if failed else EXIT_OK


def _bench(args: argparse.Namespace) -> int:
    from aeroarm.experiments.bench import bench, table
    from aeroarm.io.run_dir import check_output_file, staged_file

    kind = "aeroarm bench"  # the result's "kind": a file holding it is a bench result, which the next may replace

    def is_bench_result(path: Path) -> bool:
        try:
            with path.open("rb") as file:
                result = json.loads(file.read(2**20))  # a bench result is a few kB
        except (OSError, ValueError, RecursionError):
            return False
        return isinstance(result, dict) and result.get("kind") == kind

    out = None
    if args.out is not None:
        if not args.out.strip():
            raise InputError("--out: expected a file path, got an empty string")
        if not Path(args.out).parent.is_dir():
            raise InputError(f"--out {args.out}: the folder {Path(args.out).parent} does not exist")
        out = check_output_file(Path(args.out), "--out", is_bench_result, is_bench_result)
    with _nothing() if out is None else staged_file(out, "--out", commit=True) as staging:
        result = {"kind": kind, **bench(repeat=args.repeat)}
        if staging is not None:
            staging.write_text(json.dumps(result, indent=2))
    print(json.dumps(result) if args.json else table(result))
    return EXIT_OK


def _campaign(args: argparse.Namespace) -> int:
    from collections import Counter

    from aeroarm.experiments.campaign import RESULTS, adopt_earlier_folder, checking_lines, read_results, run_campaign
    from aeroarm.experiments.campaign_spec import base_scenario, campaign_runs, load_campaign
    from aeroarm.io.run_dir import check_output_directory, grown_directory

    spec, folder = load_campaign(args.spec)
    out = _out_path(args.out, Path("campaigns") / spec.name)
    adopt_earlier_folder(out)
    out = check_output_directory(out, "campaign")
    total = len(campaign_runs(spec))
    progress = _nothing() if args.quiet else _campaign_bar(spec.name) if sys.stderr.isatty() else \
        _campaign_lines(spec.name)
    if not args.quiet:
        print(f"{spec.name}: checking the scenarios of its {_count(total, 'run')} before any starts", file=sys.stderr)
    with grown_directory(out, "campaign"):
        try:
            with progress as on_row:
                timing = run_campaign(spec, folder, out, workers=args.workers, scheduler=args.scheduler,
                                      on_row=on_row,
                                      checked=None if args.quiet else checking_lines(spec.name, sys.stderr))
            from aeroarm.experiments.campaign_summary import write_summary  # matplotlib: once the runs are done

            table = read_results(out)
            summary = write_summary(out, spec, campaign_runs(spec), base_scenario(spec, folder), table)
        except (Exception, KeyboardInterrupt, interrupts.Terminated):
            if interrupts.received() is None:
                raise
    signum = interrupts.received()  # also a signal that library code turned into another exception, or swallowed
    if signum is not None:
        interrupts.commit()  # the rows so far are in place: what is left is saying so
        table = read_results(out)
        print(_campaign_interrupted(signum, 0 if table is None else table.num_rows, total, out / RESULTS),
              file=sys.stderr)
        return EXIT_INTERRUPTED if signum == signal.SIGINT else EXIT_TERMINATED
    statuses = Counter(table.column("status").to_pylist())
    if args.json:
        print(json.dumps({**timing, "statuses": dict(statuses), "results": str(out / RESULTS), "summary": str(summary)}))
    else:
        counts = ", ".join(f"{n} {status}" for status, n in sorted(statuses.items()))
        efficiency = timing["parallel_efficiency"]
        print(f"{spec.name}: {_count(timing['runs'], 'run')} ({counts}); {timing['ran']} ran now in "
              f"{timing['wall_time_s']:.1f} s on {_count(timing['workers'], 'worker')}"
              + (f", parallel efficiency {efficiency:.2f}" if efficiency else "") + f"; {out / RESULTS}, {summary}")
    return EXIT_OK


def _campaign_interrupted(signum: int, rows: int, total: int, results: Path) -> str:
    """The line of a campaign stopped by ``signum`` with ``rows`` of its ``total`` runs in ``results``."""
    what = "interrupted" if signum == signal.SIGINT else "terminated"
    if rows == 0:
        return f"aeroarm: {what} before any run had finished: the same command starts the campaign"
    if rows < total:
        return (f"aeroarm: {what}; {results} has the rows of {rows} of the {total} runs: the same command runs the "
                f"{_count(total - rows, 'other run')}")
    return f"aeroarm: {what}; {results} has the row of every run: the same command writes the summary"


def _count(n: int, noun: str) -> str:
    """``n`` and ``noun``, plural unless ``n`` is 1."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


@contextmanager
def _nothing() -> Iterator[None]:
    yield None


@contextmanager
def _campaign_bar(name: str) -> Iterator[Callable[[dict, int, int], None]]:
    """A progress bar (runs done, not ok so far, time left) on a terminal."""
    from rich.progress import Progress

    not_ok = 0
    with Progress(transient=True) as bar:
        task = bar.add_task(name, total=None)

        def update(row: dict, done: int, total: int) -> None:
            nonlocal not_ok
            not_ok += row["status"] != "ok"
            bar.update(task, completed=done, total=total, description=f"{name} ({not_ok} not ok)")

        yield update


@contextmanager
def _campaign_lines(name: str) -> Iterator[Callable[[dict, int, int], None]]:
    """Progress as a line per tenth of the runs, where stderr is not a terminal (a log file)."""
    not_ok, start = 0, time.monotonic()

    def update(row: dict, done: int, total: int) -> None:
        nonlocal not_ok
        not_ok += row["status"] != "ok"
        if done == total or (10 * done) // total != (10 * (done - 1)) // total:
            print(f"{name}: {_count(done, 'run')} of {total} done, {not_ok} not ok, {time.monotonic() - start:.0f} s",
                  file=sys.stderr, flush=True)

    yield update


def _compare(args: argparse.Namespace) -> int:
    from aeroarm.experiments.compare import controller_types, run_comparison, scenarios_per_controller, write_report
    from aeroarm.io.run_dir import check_output_directory, staged_directory
    from aeroarm.sim.scenario import disturbance_windows, load_scenario

    overrides = list(args.set or [])
    if args.seed is not None:
        overrides.append(f"seed={args.seed}")
    contact = load_scenario(args.scenario, overrides).contact is not None
    scenarios = scenarios_per_controller(args.scenario, controller_types(args.controllers, contact), overrides)
    first = next(iter(scenarios.values()))
    name = first.name
    out = check_output_directory(_out_path(args.out, Path("runs") / f"compare-{name}"), "compare")
    _check_videos(args, [(max(s.duration_s for s in scenarios.values()), len(scenarios))], out)
    _video_backend(args)

    def done(kind: str, metrics: RunMetrics) -> None:
        if not args.quiet:
            print(f"  {kind:<20} {metrics.status:<8} {metrics.wall_time_s:6.1f} s", file=sys.stderr)

    with staged_directory(out, "compare") as staging:
        metrics, robot = run_comparison(staging, scenarios, workers=args.workers, done=done,
                                        scheduler=args.scheduler)
        if args.video:  # the controllers side by side
            _write_video([staging / "runs" / kind for kind in metrics], staging / "video.mp4", args)
        write_report(staging, name, metrics, robot, disturbance_windows(first))
        table = (staging / "table.md").read_text()
    if args.json:
        print(json.dumps({"out": str(out), "table": str(out / "table.md"),
                          "runs": {k: m.to_json() for k, m in metrics.items()}}))
    else:
        print(table)
        print(f"written to {out}")
    failed = {kind: m.cause for kind, m in metrics.items() if not m.ok}
    for kind, cause in failed.items():
        print(f"aeroarm: {kind}: simulation {metrics[kind].status}: {cause}", file=sys.stderr)
    return EXIT_FAILED if failed else EXIT_OK


def _render(args: argparse.Namespace) -> int:
    from aeroarm.io.log import run_log
    from aeroarm.io.run_dir import check_output_file, register_file
    from aeroarm.viz.video import has_mark, is_mp4

    log = run_log(args.run)
    if args.out is not None and not args.out.strip():
        raise InputError("--out: expected a .mp4 file, got an empty string")
    out = log.parent / "video.mp4" if args.out is None else Path(args.out)
    if out.suffix.lower() != ".mp4":
        raise InputError(f"--out {args.out}: expected a .mp4 file")
    out = check_output_file(out, "--out", is_mp4, has_mark)  # a new file or a video aeroarm wrote
    video = _write_video([log.parent], out, args, commit=True)
    register_file(video.path)
    if video.path == (log.parent / "video.mp4").resolve() and (log.parent / "metrics.json").is_file():
        from aeroarm.io.report import REPORT, write_run_report

        write_run_report(log.parent)  # the run's page shows its video
        register_file(log.parent / REPORT)
    print(f"wrote {out}: {video.frames} frames at {video.fps:g} fps, {video.size[0]}x{video.size[1]}, "
          f"rendered in {video.seconds:.1f} s")
    return EXIT_OK


def _check_videos(args: argparse.Namespace, clips: Sequence[tuple[float, int]], folder: Path) -> None:
    """With --video, each clip (its longest run [s], its panels) checked against the frame, disk and memory bounds
    before anything is simulated (:func:`aeroarm.viz.video.check_video`; the clips are written in ``folder``)."""
    if args.video:
        from aeroarm.viz.video import check_video

        for duration_s, panels in clips:
            check_video(duration_s, panels, args.fps, args.size, args.speed, folder / "video.mp4")


def _write_video(folders: Sequence[Path], out: Path, args: argparse.Namespace, commit: bool = False) -> VideoInfo:
    """Render the runs in ``folders`` side by side to ``out`` with the command's video options and a progress bar
    (``commit``: the video is the command's output, see :func:`aeroarm.viz.video.render_video`)."""
    from aeroarm.viz.backend import choose_backend

    choose_backend()
    from aeroarm.viz.replay import load_replay
    from aeroarm.viz.video import frame_count, render_video

    replays = [load_replay(folder) for folder in folders]
    frames = frame_count(max(float(r.times[-1] - r.times[0]) for r in replays), args.fps, args.speed)
    with _progress(frames, quiet=args.quiet, what="rendering") as progress:
        return render_video(replays, out, args.fps, args.size, args.camera, args.speed,
                            None if progress is None else lambda done, total: progress(done), commit)


def _view(args: argparse.Namespace) -> int:
    from aeroarm.io.log import run_log

    log = run_log(args.run)
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY") and sys.platform.startswith("linux"):
        raise InputError(f"view needs a display (none here: DISPLAY and WAYLAND_DISPLAY are unset); render a video "
                         f"instead: aeroarm render {args.run}")
    from aeroarm.viz.viewer import view

    view(log.parent)
    return EXIT_OK


def _export(args: argparse.Namespace) -> int:
    from aeroarm.io.log import export_csv, run_log
    from aeroarm.io.run_dir import check_output_directory, staged_directory

    log_path = run_log(args.run)
    out = check_output_directory(_out_path(args.out, log_path.parent / "csv"), "export")
    with staged_directory(out, "export") as staging:
        written = export_csv(log_path, staging)
    print(f"wrote {len(written)} CSV files to {out}")
    return EXIT_OK


@contextmanager
def _progress(total: float, quiet: bool, what: str = "simulating") -> Iterator[Callable[[float], None] | None]:
    """A rich progress bar up to ``total`` (simulated seconds, frames) on a terminal (None when quiet or not a
    terminal), stopped however the command ends."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task(what, total=total)
        yield lambda t: bar.update(task, completed=t)


def _out_path(text: str | None, default: Path | None) -> Path:
    """The --out folder: ``default`` when not given; an empty string is an error, not the current folder."""
    if text is None and default is not None:
        return default
    if not text or not text.strip():
        raise InputError("--out: expected a folder path, got an empty string")
    return Path(text)


def _seed(text: str) -> int:
    if not text.isdigit() or int(text) >= 2**63:
        raise argparse.ArgumentTypeError(f"expected an integer from 0 to 2**63 - 1, got {text!r}")
    return int(text)


def _positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return int(text)


def _count_up_to(bound: int) -> Callable[[str], int]:
    """An argparse type: an integer from 1 to ``bound``."""

    def count(text: str) -> int:
        if not text.isdigit() or not 1 <= int(text) <= bound:
            raise argparse.ArgumentTypeError(f"expected an integer from 1 to {bound}, got {text!r}")
        return int(text)

    return count


def _number_in(low: float, high: float) -> Callable[[str], float]:
    """An argparse type: a number from ``low`` to ``high``."""

    def number(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not low <= value <= high:  # NaN is not
            raise argparse.ArgumentTypeError(f"expected a number from {low:g} to {high:g}, got {text!r}")
        return value

    return number


def _frame_size(text: str) -> tuple[int, int]:
    width, _, height = text.lower().partition("x")
    if not (width.isdigit() and height.isdigit() and 64 <= int(width) <= 3840 and 64 <= int(height) <= 2160
            and int(width) % 2 == 0 and int(height) % 2 == 0):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, even, from 64x64 to 3840x2160, got {text!r}")
    return int(width), int(height)


def _scheduler_argument(parser: argparse.ArgumentParser) -> None:
    """The option of every command that runs many runs (:mod:`aeroarm.experiments.execution`)."""
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on an existing Dask scheduler (e.g. tcp://host:8786) instead of local workers")


def _video_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every command that renders a video takes (bounds: docs/visualisation.md)."""
    from aeroarm.viz.video import FPS_RANGE, SPEED_RANGE  # a light import: no numpy, no MuJoCo

    parser.add_argument("--fps", type=_number_in(*FPS_RANGE), default=30.0,
                        help=f"frames per second of video, {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} (default 30)")
    parser.add_argument("--size", type=_frame_size, default=(640, 480), metavar="WxH",
                        help="size of a run's picture in pixels (default 640x480; runs side by side add up)")
    parser.add_argument("--camera", choices=("follow", "fixed", "end-effector"), default="follow",
                        help="follow the base (default), frame the whole run, or look at the end effector")
    parser.add_argument("--speed", type=_number_in(*SPEED_RANGE), default=1.0,
                        help=f"simulated seconds per video second, {SPEED_RANGE[0]:g} to {SPEED_RANGE[1]:g} "
                        "(default 1)")


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (exit 2), like every other bad input."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"aeroarm: error: {self.prog}: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="aeroarm", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=version_line(),
                        help="print aeroarm's version and those of the libraries behind its numbers")
    commands = parser.add_subparsers(dest="command", required=True)

    model = commands.add_parser("model", help="robot description tools")
    model_commands = model.add_subparsers(dest="model_command", required=True)
    check = model_commands.add_parser("check", help="sanity and plant-vs-model agreement of a robot description")
    check.add_argument("robot", nargs="?", default=None, help="airframe YAML or its directory (default: bundled robot)")
    check.add_argument("--json", action="store_true", help="print the report as JSON")
    check.add_argument("--states", type=_count_up_to(MAX_CHECK_STATES), default=100,
                       help=f"number of random states (default 100, at most {MAX_CHECK_STATES})")
    check.add_argument("--seed", type=_seed, default=0, help="seed of the random states (an integer >= 0)")
    check.set_defaults(handler=_model_check)

    run = commands.add_parser("run", help="run a scenario (bundled name or YAML file)")
    run.add_argument("scenario", help="a bundled scenario (s1-setpoint ... s9-hex-rotor-loss, see the README) or a YAML")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a field, e.g. controller.integral=false")
    run.add_argument("--seed", type=_seed, default=None, help="seed of every random draw (an integer >= 0)")
    run.add_argument("--out", default=None, help="run directory (default runs/NAME)")
    run.add_argument("--json", action="store_true", help="print metrics JSON as the last line of stdout")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--video", action="store_true", help="also render RUN/video.mp4 (see aeroarm render)")
    _video_arguments(run)
    run.set_defaults(handler=_run)

    reproduce = commands.add_parser("reproduce", help="the paper's experiments, a table beside its numbers, figures")
    reproduce.add_argument("--out", default="runs/reproduce", help="output directory (default runs/reproduce)")
    reproduce.add_argument("--set", action="append", metavar="KEY=VALUE",
                           help="override a field in every experiment, e.g. uncertainty.mass_scale=0.8")
    reproduce.add_argument("--json", action="store_true", help="print all metrics as JSON on the last line")
    reproduce.add_argument("--workers", type=_positive_int, default=2, help="parallel simulations (default 2)")
    _scheduler_argument(reproduce)
    reproduce.add_argument("--quiet", action="store_true", help="no per-run progress lines")
    reproduce.add_argument("--video", action="store_true", help="also render one clip per comparison, runs side by "
                           "side, into DIR/videos/")
    _video_arguments(reproduce)
    reproduce.set_defaults(handler=_reproduce)

    compare = commands.add_parser("compare", help="one scenario run by several controllers: a table and overlays")
    compare.add_argument("scenario", help="a bundled scenario name or a scenario YAML")
    compare.add_argument("--controllers", default=None, metavar="A,B,...",
                         help="controller types, comma-separated (default: all: wbc-qp,wbc-unconstrained,wbc-hqp,geometric)")
    compare.add_argument("--set", action="append", metavar="KEY=VALUE",
                         help="override a field in every run (a controller.* field: in the types that have it)")
    compare.add_argument("--seed", type=_seed, default=None, help="seed of every random draw (an integer >= 0)")
    compare.add_argument("--out", default=None, help="output directory (default runs/compare-NAME)")
    compare.add_argument("--json", action="store_true", help="print all metrics as JSON on the last line")
    compare.add_argument("--workers", type=_positive_int, default=2, help="parallel simulations (default 2)")
    _scheduler_argument(compare)
    compare.add_argument("--quiet", action="store_true", help="no per-run progress lines")
    compare.add_argument("--video", action="store_true", help="also render DIR/video.mp4, the controllers side by side")
    _video_arguments(compare)
    compare.set_defaults(handler=_compare)

    bench = commands.add_parser("bench", help="where a control step and a closed-loop run spend their time")
    bench.add_argument("--json", action="store_true", help="print the result as JSON")
    bench.add_argument("--out", default=None, metavar="FILE", help="also write the JSON result to FILE")
    bench.add_argument("--repeat", type=_positive_int, default=3,
                       help="closed-loop and replay runs per real-time factor (median; default 3)")
    bench.set_defaults(handler=_bench)

    campaign = commands.add_parser("campaign", help="many runs over sampled parameters, on Dask, rows to Parquet")
    campaign.add_argument("spec", help="campaign YAML file")
    campaign.add_argument("--workers", type=_positive_int, default=None,
                          help="local Dask worker processes (default: one per core)")
    _scheduler_argument(campaign)
    campaign.add_argument("--out", default=None, metavar="DIR", help="results folder (default campaigns/NAME); "
                          "the same command on the same folder resumes")
    campaign.add_argument("--json", action="store_true", help="print the outcome as JSON")
    campaign.add_argument("--quiet", action="store_true", help="no progress bar")
    campaign.set_defaults(handler=_campaign)

    render = commands.add_parser("render", help="an MP4 of a run, replayed from its log")
    render.add_argument("run", help="run directory (or its log.h5)")
    render.add_argument("--out", default=None, help="the video file (default RUN/video.mp4)")
    render.add_argument("--quiet", action="store_true", help="no progress bar")
    _video_arguments(render)
    render.set_defaults(handler=_render)

    view = commands.add_parser("view", help="replay a run in MuJoCo's interactive viewer (needs a display)")
    view.add_argument("run", help="run directory (or its log.h5)")
    view.set_defaults(handler=_view)

    export = commands.add_parser("export", help="export a run's log for other tools")
    export.add_argument("run", help="run directory (or its log.h5)")
    export.add_argument("--csv", action="store_true", required=True, help="write one CSV per logged quantity")
    export.add_argument("--out", default=None, help="output folder (default RUN/csv)")
    export.set_defaults(handler=_export)
    return parser


def _outcome(exc: BaseException) -> tuple[int, str] | None:
    """The exit code and one-line message for an exception that ended a command; None for a bug (its traceback is
    the report). A signal comes first whatever exception it turned into on its way up (library code may convert
    it)."""
    signum = interrupts.received()
    if signum is not None:
        code, what = (EXIT_INTERRUPTED, "interrupted") if signum == signal.SIGINT else (EXIT_TERMINATED, "terminated")
        return code, f"aeroarm: {what}; nothing was written and earlier outputs are intact"
    if isinstance(exc, InputError):
        return EXIT_BAD_INPUT, f"aeroarm: error: {exc.cli()}"
    if isinstance(exc, SimulationError):
        return EXIT_FAILED, f"aeroarm: simulation failed: {exc}"
    if isinstance(exc, OSError):  # the machine, not the input: a full disk, a vanished folder
        where = f"{exc.filename}: " if exc.filename else ""
        return EXIT_FAILED, (f"aeroarm: cannot write: {where}{exc.strerror or exc}; nothing was written and "
                             "earlier outputs are intact")
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """The command with ``argv`` (default: the program's arguments), its exit code returned. Called with ``argv``
    (in-process: a test, a notebook) the caller's signal handlers are back when it returns; as the program, a
    finished command keeps SIGINT and SIGTERM ignored until the process exits."""
    args = build_parser().parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    with interrupts.installed(restore=argv is not None):
        try:
            return handler(args)
        except (Exception, KeyboardInterrupt, interrupts.Terminated) as exc:
            interrupts.commit()  # nothing more will be written: a second Ctrl-C must not interrupt the report
            outcome = _outcome(exc)
            if outcome is None:
                raise
            print(outcome[1], file=sys.stderr)
            return outcome[0]
        finally:  # the outcome is decided: a late signal must not turn it into a crash or a different exit code
            interrupts.commit()


if __name__ == "__main__":
    sys.exit(main())
