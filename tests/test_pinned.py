"""The paper's controller (wbc-qp, paper gains, integral on) on S1, S2 and S3 gives the numbers it gave before the
controllers became pluggable (tests/data/pinned_wbc_qp.json, written by the earlier code), to 1e-9; short S2 and
S3 runs with both profiles log the commands they logged before the loop was optimised.

S3 feeds quantised encoder readings back: a last-bit difference anywhere grows e-fold every ~0.15 s until an
encoder reading flips (between 2 and 3 s), and from then on the trajectory is another sample of the same
closed loop. A last-bit difference also comes from the machine: numpy and OpenBLAS pick their kernels by CPU
(AVX2 or AVX-512), and the pins were recorded on an AVX-512 machine. So S3 is pinned to 1e-9 over its first
S3_EXACT_S seconds (where the growth keeps a platform's last bit below 1e-10 N: a code change shows, a CPU does
not), and its averaged metrics over the whole run to S3_RELATIVE (the spread a last-bit change gives, measured at 1.3 %
on an AVX2 machine against the AVX-512 pins; a real change of the controller moves them by far more)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

from aeroarm.sim.metrics import compute_metrics
from aeroarm.sim.runner import build, run
from aeroarm.sim.scenario import load_scenario

pytestmark = pytest.mark.slow  # closed-loop runs, subprocesses or renders: not in `-m "not slow"`

PINNED = json.loads((Path(__file__).parent / "data" / "pinned_wbc_qp.json").read_text())
S3_EXACT_S = 1.5
S3_RELATIVE = 0.03
S3_AVERAGES = (".rmse", ".mean_abs", ".estimation.rmse")
"""S3's metrics that average over the run (pinned to S3_RELATIVE); its counts (violations, fallbacks, status) stay
exact."""


def _leaves(value: object, path: str = ""):
    if isinstance(value, Mapping):  # the metrics record reads as its JSON form
        for key, item in value.items():
            yield from _leaves(item, f"{path}.{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{path}[{i}]")
    else:
        yield path, value


@pytest.mark.parametrize("key", sorted(PINNED))
def test_wbc_qp_metrics_are_unchanged(key: str) -> None:
    scenario_name = key.removesuffix("-paper-integral")
    scenario = load_scenario(scenario_name, ["controller.profile=paper", "controller.integral=true"])
    setup = build(scenario)
    metrics = compute_metrics(scenario, setup.truth, run(scenario, setup=setup))
    assert metrics["controller"]["type"] == "wbc-qp"
    got = dict(_leaves(metrics))
    for path, expected in _leaves(PINNED[key]):
        value = got[path]
        if scenario.sensing.enabled and path.startswith(S3_AVERAGES):
            assert abs(value - expected) <= S3_RELATIVE * abs(expected), (path, value, expected)
        elif scenario.sensing.enabled and isinstance(expected, float):
            continue  # extremes and final values of another sample of the same closed loop
        elif isinstance(expected, float):
            assert abs(value - expected) <= 1e-9 * max(1.0, abs(expected)), (path, value, expected)
        else:
            assert value == expected, (path, value, expected)


COMMANDS = np.load(Path(__file__).parent / "data" / "pinned_commands.npz")


@pytest.mark.parametrize(("name", "duration"), [("s2-tracking", 8.0), ("s3-sensing", 4.0)])
@pytest.mark.parametrize("profile", ["paper", "tuned"])
def test_logged_commands_are_unchanged(name: str, duration: float, profile: str) -> None:
    """Every logged command of short S2 and S3 runs (S3: its first S3_EXACT_S), both profiles, against the arrays
    recorded before the loop was optimised (tests/data/pinned_commands.npz), to 1e-9 N / N m."""
    log = run(load_scenario(name, [f"duration_s={duration}", f"controller.profile={profile}"]))
    a = log.columns()
    compared = a["time"] <= (S3_EXACT_S if name == "s3-sensing" else duration) + 1e-9
    for key in ("thrusts", "joint_torques"):
        expected = COMMANDS[f"{name}/{profile}/{key}"]
        assert a[key].shape == expected.shape, key
        assert np.max(np.abs(a[key][compared] - expected[compared])) <= 1e-9, key
