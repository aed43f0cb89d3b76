"""Shared fixtures: the bundled robot and its plant/model (built once per session, never mocked)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarm.robot import RobotDescription, load_robot


@pytest.fixture(scope="session")
def robot() -> RobotDescription:
    return load_robot()


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
