"""The run log: per-control-step columns, streamed to one HDF5 file in chunks while the run goes (bounded
memory), with the resolved configuration, seed, status, package versions and column descriptions as file
attributes. Frames and units of every column are those of :mod:`aeroarm.conventions`."""

from __future__ import annotations

import csv
import errno
import os
import re
import shutil
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from aeroarm.errors import InputError
from aeroarm.versions import package_versions

CHUNK_STEPS = 1024
"""Control steps buffered in memory before they are appended to the file (one HDF5 chunk per column)."""
TEXT_BYTES = 64
"""What a text value of a row is counted as (a variable-length HDF5 string, a Python string in memory)."""
_TEXT = h5py.string_dtype("utf-8")


def _reason(exc: Exception) -> str:
    """The operating system's words for an HDF5 write error (e.g. "No space left on device")."""
    found = re.search(r"error message = '([^']*)'", str(exc))
    return found.group(1) if found else str(exc).splitlines()[0]


def log_file_bytes(row_bytes: int, steps: int) -> int:
    """The size [bytes] a log file of ``steps`` rows of ``row_bytes`` (:meth:`StepLog.row_bytes`) reaches, with a
    margin: whole chunks of CHUNK_STEPS rows, 5 % for HDF5's indexes and strings, 1 MiB for the attributes
    (measured: 812 B a step for s1's 796, 1.09 kB for s3's 1.07 kB)."""
    return int(1.05 * row_bytes * (steps + CHUNK_STEPS)) + 2**20


def _column_dtype(value: Any) -> np.dtype:
    """float64, int64, bool or UTF-8 text, from a column's first value."""
    if isinstance(value, str):
        return np.dtype(object)
    if isinstance(value, bool | np.bool_):
        return np.dtype(bool)
    if isinstance(value, int | np.integer):
        return np.dtype(np.int64)
    return np.asarray(value).dtype


class StepLog:
    """Columns of one row per control step, appended with :meth:`add` (every call the same columns).

    With a ``path`` the rows go to an HDF5 file, ``chunk_steps`` at a time (resizable chunked datasets,
    text as variable-length UTF-8); without one they stay in memory. :meth:`close` writes the last rows and
    the attributes; :meth:`read` then returns the columns as arrays either way.
    """

    def __init__(self, path: Path | None = None, chunk_steps: int = CHUNK_STEPS, expected_steps: int = 0) -> None:
        self.path = path
        self.chunk_steps = chunk_steps
        self.expected_steps = expected_steps
        """Rows the log will hold: with a path, the first row checks that the disk has room for them all."""
        self.attrs: dict[str, Any] = {f"version_{p}": v for p, v in package_versions().items() if v is not None}
        self.descriptions: dict[str, str] = {}
        """What each column holds, with its units and frame, as its producer declares it (written as the
        column's ``description`` attribute)."""
        self.n_steps = 0
        # No chunk cache: whole chunks are appended once, and a cache only holds on to them (it grew the memory of
        # a 1000 s run by 130 MB).
        self._file = h5py.File(path, "w", rdcc_nbytes=0) if path is not None else None
        self._buffers: dict[str, np.ndarray] = {}
        self._rows = 0
        self._memory: dict[str, list[np.ndarray]] = {}
        self._datasets: dict[str, h5py.Dataset] = {}
        self._closed = False

    def add(self, **values: Any) -> None:
        """Append one control step's values (scalars, arrays of a fixed shape, or text)."""
        if not self._buffers:
            self._buffers = {name: np.empty((self.chunk_steps, *np.shape(v)), dtype=_column_dtype(v))
                             for name, v in values.items()}
            self._check_room()
        elif values.keys() != self._buffers.keys():
            new, missing = sorted(values.keys() - self._buffers.keys()), sorted(self._buffers.keys() - values.keys())
            raise ValueError(f"StepLog.add: step {self.n_steps} has other columns than the first"
                             + (f"; new: {', '.join(new)}" if new else "")
                             + (f"; missing: {', '.join(missing)}" if missing else "")
                             + " (a controller's diagnostics must have the same keys at every step)")
        for name, value in values.items():
            self._buffers[name][self._rows] = value
        self._rows += 1
        self.n_steps += 1
        if self._rows == self.chunk_steps:
            self._flush()

    def _flush(self) -> None:
        rows = self._rows
        if rows == 0:
            return
        try:
            self._append(rows)
        except (OSError, RuntimeError) as exc:  # h5py reports a full disk as either: stop writing, free the file
            self._abandon()
            raise OSError(errno.EIO, f"writing the log failed ({_reason(exc)})", str(self.path)) from exc
        self._rows = 0

    def row_bytes(self) -> int:
        """The bytes one row takes (text counted as TEXT_BYTES); 0 before the first row."""
        return sum(TEXT_BYTES if buffer.dtype == object else buffer[0].nbytes for buffer in self._buffers.values())

    def _check_room(self) -> None:
        """An OSError (no space) when the disk cannot take ``expected_steps`` rows like the first."""
        if self.path is None or not self.expected_steps:
            return
        needed = log_file_bytes(self.row_bytes(), self.expected_steps)
        free = shutil.disk_usage(self.path.parent).free
        if free < needed:
            self._abandon()
            raise OSError(errno.ENOSPC, f"the log needs about {needed / 1e6:.1f} MB, {free / 1e6:.1f} MB are free",
                          str(self.path.parent))

    def _abandon(self) -> None:
        """Close the file after a write failed: its space is freed first (it will be deleted), so that HDF5's own
        final writes succeed instead of failing one by one."""
        self._closed = True
        if self._file is None:
            return
        try:
            os.truncate(self.path, 0)
        except OSError:
            pass
        self._datasets.clear()
        try:
            self._file.close()
        except (OSError, RuntimeError):
            pass

    def _append(self, rows: int) -> None:
        for name, buffer in self._buffers.items():
            block = buffer[:rows]
            if self._file is None:
                self._memory.setdefault(name, []).append(block.copy())
                continue
            if name not in self._datasets:  # kept open: HDF5 writes when a handle closes, where errors are lost
                inner = block.shape[1:]  # a zero-size dimension (e.g. a QP without inequality rows) cannot be chunked
                self._datasets[name] = self._file.create_dataset(
                    name, shape=(0, *inner), maxshape=(None, *(d if d else None for d in inner)),
                    chunks=(self.chunk_steps, *(max(d, 1) for d in inner)),
                    dtype=_TEXT if block.dtype == object else block.dtype)
            dataset = self._datasets[name]
            dataset.resize(dataset.shape[0] + rows, axis=0)
            dataset[-rows:] = block
        if self._file is not None:
            self._file.flush()  # a full disk shows here, as an OSError, not later in HDF5's destructors

    def close(self) -> None:
        """Write the buffered rows and the attributes (idempotent)."""
        if self._closed:
            return
        self._flush()
        if self._file is not None:
            try:
                for key, value in self.attrs.items():
                    self._file.attrs[key] = value
                for name, dataset in self._datasets.items():
                    if name in self.descriptions:
                        dataset.attrs["description"] = self.descriptions[name]
                self._datasets.clear()
                self._file.close()
            except (OSError, RuntimeError) as exc:
                self._abandon()
                raise OSError(errno.EIO, f"writing the log failed ({_reason(exc)})", str(self.path)) from exc
        self._closed = True

    def read(self, names: Iterable[str] | None = None) -> dict[str, np.ndarray]:
        """Columns by name (all when ``names`` is None; a name that was never logged is left out)."""
        self.close()
        if self.path is not None:
            return read_log(self.path, names)
        wanted = list(self._memory) if names is None else [n for n in names if n in self._memory]
        for name in wanted:  # joined once and kept joined: the log is not held twice
            if len(self._memory[name]) > 1:
                self._memory[name] = [np.concatenate(self._memory[name])]
        return {name: self._memory[name][0] for name in wanted}

    def columns(self) -> Mapping[str, np.ndarray]:
        """The logged columns: from the file, each read when it is looked up (:class:`Columns`); in memory, a dict."""
        self.close()
        return Columns(self.path) if self.path is not None else self.read()


class Columns(Mapping[str, np.ndarray]):
    """Read-on-access view of a log file's columns, for long runs: only the columns in use are in memory."""

    def __init__(self, path: Path) -> None:
        self.path = path
        with open_log(path) as f:
            self._names = [name for name, item in f.items() if isinstance(item, h5py.Dataset)]

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._names:
            raise KeyError(name)
        return read_log(self.path, [name])[name]

    def __contains__(self, name: object) -> bool:
        return name in self._names

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


@contextmanager
def open_log(path: Path) -> Iterator[h5py.File]:
    """A log file open for reading; an :class:`InputError` when ``path`` is not a readable aeroarm log."""
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise InputError(f"{path}: not a readable aeroarm log (HDF5: {str(exc).splitlines()[0]})") from exc
    with f:
        if "config_yaml" not in f.attrs:
            raise InputError(f"{path}: not an aeroarm log (no config_yaml attribute)")
        yield f


def run_log(run: str | Path) -> Path:
    """The log of the run folder ``run`` (or ``run`` itself, a log file), checked to be a readable aeroarm log; an
    :class:`InputError` in one line otherwise."""
    path = Path(run)
    log = path / "log.h5" if path.is_dir() else path
    if not path.exists():
        raise InputError(f"{run}: no such run folder")
    if not log.is_file():
        raise InputError(f"{run}: not an aeroarm run folder (no log.h5)")
    with open_log(log):
        return log


def read_log(path: Path, names: Iterable[str] | None = None, attrs: bool = False) -> dict[str, Any]:
    """Columns of a log file (all when ``names`` is None; text as ``str`` objects), and its attributes under
    ``"attrs"`` if asked; an :class:`InputError` when ``path`` is not a readable aeroarm log."""
    with open_log(path) as f:
        datasets = [name for name, item in f.items() if isinstance(item, h5py.Dataset)]
        wanted = datasets if names is None else [n for n in names if n in datasets]
        try:
            data = {n: f[n].asstr()[()] if h5py.check_string_dtype(f[n].dtype) else f[n][()] for n in wanted}
        except (OSError, KeyError, ValueError) as exc:  # a damaged dataset
            raise InputError(f"{path}: not a readable aeroarm log (HDF5: {str(exc).splitlines()[0]})") from exc
        if attrs:
            data["attrs"] = dict(f.attrs)
        return data


def export_csv(log_path: Path, out_dir: Path) -> list[Path]:
    """One CSV per logged quantity into the existing folder ``out_dir`` (time in the first column; vectors and
    matrices flattened per step; text columns quoted)."""
    data = Columns(log_path)  # one column in memory at a time
    if "time" not in data:
        raise InputError(f"{log_path}: the log holds no control step (the run stopped before its first one)")
    time = data["time"]
    written = []
    for name in data:
        if name == "time":
            continue
        values = data[name]
        if values.ndim == 0 or len(values) != len(time):
            raise InputError(f"{log_path}: column '{name}' has {values.shape[0] if values.ndim else 'no'} rows, "
                             f"'time' has {len(time)}: a damaged log")
        path = out_dir / f"{name}.csv"
        if values.dtype == object:
            with path.open("w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(["time", name])
                writer.writerows((repr(float(t)), v) for t, v in zip(time, values))
        else:
            flat = np.asarray(values, dtype=float).reshape(len(time), -1)
            columns = [name] if flat.shape[1] == 1 else [f"{name}_{i}" for i in range(flat.shape[1])]
            np.savetxt(path, np.column_stack([time, flat]), delimiter=",", header=",".join(["time", *columns]),
                       comments="")
        written.append(path)
    return written
