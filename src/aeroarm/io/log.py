"""One HDF5 file per run: the per-control-step arrays of :class:`RunLog` plus the resolved configuration,
package versions, seed and status as attributes."""

from __future__ import annotations

from importlib.metadata import version
from pathlib import Path

import h5py

from aeroarm.sim.runner import RunLog

PACKAGES = ("aeroarm", "mujoco", "pin", "numpy", "daqp", "quadprog")


def write_log(path: Path, log: RunLog, config_yaml: str, seed: int) -> None:
    with h5py.File(path, "w") as f:
        for name, values in log.arrays.items():
            f.create_dataset(name, data=values)
        f.attrs["config_yaml"] = config_yaml
        f.attrs["seed"] = seed
        f.attrs["status"] = log.status
        f.attrs["cause"] = log.cause
        for package in PACKAGES:
            f.attrs[f"version_{package}"] = version(package)


def read_log(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        return {name: f[name][()] for name in f} | {"attrs": dict(f.attrs)}
