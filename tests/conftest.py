"""Shared fixtures: the bundled robot and its plant/model (built once per session, never mocked)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aeroarm.robot import RobotDescription, load_robot


@pytest.fixture(scope="session")
def robot() -> RobotDescription:
    return load_robot()


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished 0.3 s s1-setpoint run's folder (with an export in ``csv/``), written by the real command once per
    session; tests must not change it."""
    from aeroarm.cli import main

    out = tmp_path_factory.mktemp("short") / "run"
    assert main(["run", "s1-setpoint", "--set", "duration_s=0.3", "--out", str(out), "--quiet"]) == 0
    assert main(["export", str(out), "--csv"]) == 0
    return out
