"""The `aeroarm` command. Exit codes: 0 success, 1 simulation failed (reported), 2 bad input."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from aeroarm.errors import InputError, SimulationError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="aeroarm", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    model = commands.add_parser("model", help="robot description tools")
    model_commands = model.add_subparsers(dest="model_command", required=True)
    check = model_commands.add_parser("check", help="sanity and plant-vs-model agreement of a robot description")
    check.add_argument("robot", nargs="?", default=None, help="airframe YAML or its directory (default: bundled robot)")
    check.add_argument("--json", action="store_true", help="print the report as JSON")
    check.add_argument("--states", type=int, default=100, help="number of random states (default 100)")
    check.add_argument("--seed", type=int, default=0, help="seed of the random states")
    check.set_defaults(handler=_model_check)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        return handler(args)
    except InputError as exc:
        print(f"aeroarm: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationError as exc:
        print(f"aeroarm: simulation failed: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
