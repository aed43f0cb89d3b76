"""One HDF5 file per run: the per-control-step arrays of :class:`RunLog` plus the resolved configuration,
package versions, seed and status as attributes."""

from __future__ import annotations

import csv
from importlib.metadata import version
from pathlib import Path

import h5py
import numpy as np

from aeroarm.sim.runner import RunLog

PACKAGES = ("aeroarm", "mujoco", "pin", "numpy", "daqp", "quadprog")


def write_log(path: Path, log: RunLog, config_yaml: str, seed: int) -> None:
    with h5py.File(path, "w") as f:
        for name, values in log.arrays.items():
            # Text columns (e.g. qp_status) are stored as UTF-8 byte strings, which HDF5 supports natively.
            f.create_dataset(name, data=np.char.encode(values, "utf-8") if values.dtype.kind == "U" else values)
        f.attrs["config_yaml"] = config_yaml
        f.attrs["seed"] = seed
        f.attrs["status"] = log.status
        f.attrs["cause"] = log.cause
        for key, value in log.attrs.items():
            f.attrs[key] = value
        for package in PACKAGES:
            f.attrs[f"version_{package}"] = version(package)


def export_csv(log_path: Path, out_dir: Path) -> list[Path]:
    """One CSV per logged quantity (time in the first column; vectors and matrices flattened per step; text
    columns quoted)."""
    data = read_log(log_path)
    time = data["time"]
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, values in data.items():
        if name in ("attrs", "time"):
            continue
        path = out_dir / f"{name}.csv"
        if values.dtype.kind == "S":
            with path.open("w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(["time", name])
                writer.writerows((repr(float(t)), v.decode()) for t, v in zip(time, values))
        else:
            flat = np.asarray(values, dtype=float).reshape(len(time), -1)
            columns = [name] if flat.shape[1] == 1 else [f"{name}_{i}" for i in range(flat.shape[1])]
            np.savetxt(path, np.column_stack([time, flat]), delimiter=",", header=",".join(["time", *columns]),
                       comments="")
        written.append(path)
    return written


def read_log(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        return {name: f[name][()] for name in f} | {"attrs": dict(f.attrs)}
