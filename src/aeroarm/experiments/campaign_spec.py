"""A robustness campaign's specification and its runs.

A spec (YAML) names a base scenario (bundled or a file), fixed ``overrides``, a ``grid`` (every combination of
the listed values) and ``parameters``: one distribution per scenario field, in the dotted form of ``--set``
(``uncertainty.mass_scale``, ``disturbances.0.k``). ``runs`` draws are made at every grid point. Every draw
derives from the campaign ``seed``, the grid point, the draw's number there and the parameter's name alone (not
from the other parameters, nor from the number of runs): adding a parameter or more runs leaves the earlier
draws as they were.
With ``seeds: campaign`` (the default) each run's scenario seed is drawn the same way; ``seeds: base`` keeps the
base scenario's. A campaign has at most ``MAX_RUNS`` runs (grid points x ``runs``), each built when asked for
(:class:`CampaignRuns`).

Distributions: ``{uniform: [low, high]}``, ``{normal: {mean: m, std: s}}``, ``{log_uniform: [low, high]}``
(low > 0), each with an optional ``size: K`` for a vector of K independent draws; ``{choice: [a, b, ...]}``,
``{bernoulli: p}`` (true with probability p); ``{horizontal: {speed: DIST, direction_deg: [low, high]}}`` (a
horizontal vector, e.g. a mean wind from a random direction); ``{direction: {norm: DIST}}`` (a vector in a
direction uniform on the sphere, e.g. a push); ``{with_probability: {p: P, then: DIST,
otherwise: VALUE}}`` (e.g. a rotor efficiency loss in a share of the runs).
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Iterable, Sequence
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple, Union, overload

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, field_validator, model_validator

from aeroarm.errors import InputError, describe_validation_error
from aeroarm.schema import Count, Flag, PlainName, Real
from aeroarm.sim.scenario import Scenario, load_scenario

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
SEED_BOUND = 2**31
"""Run seeds are drawn in [0, SEED_BOUND)."""
MAX_RUNS = 100_000
"""The most runs a campaign may have. Every run is checked before any starts (about 10 ms a run: 17 min here),
is one Dask future submitted up front (the scheduler slows to a crawl well before a million) and one row of the
results table the summary reads whole (about 1 kB a row); 100,000 runs of S2 are about 5 core-days."""


def _ordered(bounds: tuple[float, float]) -> tuple[float, float]:
    if not bounds[0] < bounds[1]:
        raise ValueError(f"low ({bounds[0]}) must be below high ({bounds[1]})")
    return bounds


def value_columns(name: str, value: Any) -> dict[str, Any]:
    """A parameter's value as results columns: a number or text as itself, a list of three numbers (a vector) as
    ``NAME_x/_y/_z``, another list by index ``NAME.K``."""
    if isinstance(value, (list, tuple)):
        labels = [f"_{axis}" for axis in "xyz"] if len(value) == 3 else [f".{k}" for k in range(len(value))]
        return {f"{name}{label}": v for label, v in zip(labels, value)}
    return {name: value}


class _Drawn(BaseModel):
    """A distribution: ``draw`` gives a value for the scenario field, ``sample`` the value and its columns."""

    model_config = _STRICT

    def draw(self, rng: np.random.Generator) -> Any:
        raise NotImplementedError

    def sample(self, name: str, rng: np.random.Generator) -> tuple[Any, dict[str, Any]]:
        value = self.draw(rng)
        return value, value_columns(name, value)


class _Sized(_Drawn):
    """A real distribution; ``size: K`` draws a list of K independent values (a vector field)."""

    size: Count | None = Field(None, ge=1)

    def draw(self, rng: np.random.Generator) -> float | list[float]:
        values = self.values(rng, 1 if self.size is None else self.size)
        return float(values[0]) if self.size is None else [float(v) for v in values]

    def values(self, rng: np.random.Generator, size: int) -> np.ndarray:
        raise NotImplementedError


class Uniform(_Sized):
    uniform: tuple[Real, Real]

    _check = field_validator("uniform")(_ordered)

    def values(self, rng: np.random.Generator, size: int) -> np.ndarray:
        return rng.uniform(*self.uniform, size=size)


class NormalParameters(BaseModel):
    model_config = _STRICT
    mean: Real
    std: Real = Field(gt=0.0)


class Normal(_Sized):
    normal: NormalParameters

    def values(self, rng: np.random.Generator, size: int) -> np.ndarray:
        return rng.normal(self.normal.mean, self.normal.std, size=size)


class LogUniform(_Sized):
    log_uniform: tuple[Annotated[Real, Field(gt=0.0)], Annotated[Real, Field(gt=0.0)]]

    _check = field_validator("log_uniform")(_ordered)

    def values(self, rng: np.random.Generator, size: int) -> np.ndarray:
        low, high = self.log_uniform
        return np.exp(rng.uniform(math.log(low), math.log(high), size=size))


class Choice(_Drawn):
    choice: list[Any] = Field(min_length=1)

    def draw(self, rng: np.random.Generator) -> Any:
        return self.choice[int(rng.integers(len(self.choice)))]


class Bernoulli(_Drawn):
    bernoulli: Real = Field(ge=0.0, le=1.0)

    def draw(self, rng: np.random.Generator) -> bool:
        return bool(rng.random() < self.bernoulli)


class HorizontalParameters(BaseModel):
    model_config = _STRICT
    speed: Distribution
    """The vector's length (m/s for a wind)."""
    direction_deg: tuple[Real, Real] = (0.0, 360.0)
    """Uniform range of its direction [deg], counter-clockwise from east (ENU x)."""

    _check = field_validator("direction_deg")(_ordered)


class Horizontal(_Drawn):
    """A horizontal vector [s cos θ, s sin θ, 0] (world ENU): s from ``speed``, θ uniform in ``direction_deg``; its
    columns are ``NAME.speed`` and ``NAME.direction_deg``."""

    horizontal: HorizontalParameters

    def sample(self, name: str, rng: np.random.Generator) -> tuple[list[float], dict[str, Any]]:
        speed = float(self.horizontal.speed.draw(rng))
        direction = float(rng.uniform(*self.horizontal.direction_deg))
        value = [speed * math.cos(math.radians(direction)), speed * math.sin(math.radians(direction)), 0.0]
        return value, {f"{name}.speed": speed, f"{name}.direction_deg": direction}

    def draw(self, rng: np.random.Generator) -> list[float]:
        return self.sample("", rng)[0]


class DirectionParameters(BaseModel):
    model_config = _STRICT
    norm: Distribution
    """The vector's length (N for a push)."""


class Direction(_Drawn):
    """A vector of length ``norm`` in a direction uniform on the sphere (world ENU: a normalised draw of three
    independent standard normals); its columns are ``NAME.norm`` and ``NAME_x/_y/_z``."""

    direction: DirectionParameters

    def sample(self, name: str, rng: np.random.Generator) -> tuple[list[float], dict[str, Any]]:
        norm = float(self.direction.norm.draw(rng))
        axis = rng.standard_normal(3)
        value = [float(v) for v in norm * axis / np.linalg.norm(axis)]
        return value, {f"{name}.norm": norm, **value_columns(name, value)}

    def draw(self, rng: np.random.Generator) -> list[float]:
        return self.sample("", rng)[0]


class MixtureParameters(BaseModel):
    model_config = _STRICT
    p: Real = Field(ge=0.0, le=1.0)
    then: Distribution
    otherwise: Any
    """The value with probability 1 - p (a scenario value, not drawn)."""


class WithProbability(_Drawn):
    """With probability ``p`` a draw of ``then``, else the fixed ``otherwise``; the column ``NAME.applied`` says
    which (the draw of ``then`` is made either way, so ``p`` changes no other draw)."""

    with_probability: MixtureParameters

    def sample(self, name: str, rng: np.random.Generator) -> tuple[Any, dict[str, Any]]:
        mixture = self.with_probability
        applied = bool(rng.random() < mixture.p)
        drawn, columns = mixture.then.sample(name, rng)
        if not applied:
            drawn = mixture.otherwise
            columns = dict.fromkeys(columns) | value_columns(name, drawn)
        return drawn, {**columns, f"{name}.applied": applied}

    def draw(self, rng: np.random.Generator) -> Any:
        return self.sample("", rng)[0]


DISTRIBUTIONS: dict[str, type[_Drawn]] = {"uniform": Uniform, "normal": Normal, "log_uniform": LogUniform,
                                          "choice": Choice, "bernoulli": Bernoulli, "horizontal": Horizontal,
                                          "direction": Direction, "with_probability": WithProbability}


def _kind(value: Any) -> str | None:
    """A distribution's kind (its key other than ``size``) as the branch tag ``type=KIND``, which error messages
    leave out of the field's name."""
    if isinstance(value, dict):
        keys = [key for key in value if key != "size"]
        kind = keys[0] if len(keys) == 1 else None
    else:
        kind = next((kind for kind, model in DISTRIBUTIONS.items() if isinstance(value, model)), None)
    return f"type={kind}" if kind in DISTRIBUTIONS else None


Distribution = Annotated[
    Union[tuple(Annotated[model, Tag(f"type={kind}")] for kind, model in DISTRIBUTIONS.items())],  # type: ignore[misc]
    Discriminator(_kind, custom_error_type="distribution",
                  custom_error_message=f"expected one key of {', '.join(DISTRIBUTIONS)}"),
]
for _model in (HorizontalParameters, DirectionParameters, MixtureParameters, Horizontal, Direction, WithProbability):
    _model.model_rebuild()


class CampaignSpec(BaseModel):
    """A campaign file, validated (a field that does not exist, N <= 0 or a bad bound names itself)."""

    model_config = _STRICT
    name: PlainName = Field(max_length=64)
    """A plain name (letters, digits, '.', '_', '-'): the default results folder is campaigns/NAME."""
    base: str
    """A bundled scenario name or a scenario file (relative to the campaign file)."""
    overrides: list[str] = []
    runs: Count = Field(default=1, ge=1)
    """Draws per grid point."""
    seed: Count = Field(default=0, ge=0)
    seeds: Literal["campaign", "base"] = "campaign"
    paired: Flag = False
    """The same draws and seeds at every grid point: the grid's values meet the same conditions (a paired
    comparison) instead of independent ones."""
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] = {}
    parameters: dict[str, Distribution] = {}

    @model_validator(mode="after")
    def _disjoint(self):
        both = sorted(set(self.grid) & set(self.parameters))
        if both:
            raise ValueError(f"{', '.join(both)}: both in the grid and in the parameters")
        return self


class CampaignRun(NamedTuple):
    """One run of a campaign: its index, the grid point and drawn values by field, the scenario seed (None: the
    base's) and the ``--set`` overrides that make its scenario from the base."""

    index: int
    grid: dict[str, Any]
    parameters: dict[str, Any]
    seed: int | None
    overrides: list[str]
    columns: dict[str, Any]
    """The grid and drawn values as results columns (vectors by component, derived quantities such as a
    horizontal vector's speed and direction)."""


BUNDLED = tuple(sorted(p.name.removesuffix(".yaml") for p in resources.files("aeroarm").joinpath("campaigns").iterdir()
                      if p.name.endswith(".yaml")))
"""The campaigns shipped with aeroarm, by name (``aeroarm campaign robustness``)."""


def load_campaign(name_or_path: str | Path) -> tuple[CampaignSpec, Path]:
    """The spec of a bundled campaign name or a file, and the file's folder (for a base scenario given as a
    relative path)."""
    path = (Path(str(resources.files("aeroarm") / "campaigns" / f"{name_or_path}.yaml")) if name_or_path in BUNDLED
            else Path(name_or_path))
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such campaign file (bundled: {', '.join(BUNDLED)})") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise InputError(f"{path}: not a readable YAML file ({type(exc).__name__})") from None
    if not isinstance(raw, dict):
        raise InputError(f"{path}: expected a mapping of campaign fields (name, base, runs, ...)")
    try:
        spec = CampaignSpec.model_validate(raw)
    except ValidationError as exc:
        raise InputError(describe_validation_error(str(path), exc)) from None
    check_size(spec, str(path))
    return spec, path.parent


def grid_points(spec: CampaignSpec) -> int:
    """The number of grid points: the product of the lengths of the grid's value lists (1 without a grid)."""
    return math.prod(len(values) for values in spec.grid.values())


def check_size(spec: CampaignSpec, source: str) -> None:
    """An InputError naming ``runs`` (or ``grid``) when the campaign has more than MAX_RUNS runs."""
    points = grid_points(spec)
    if points > MAX_RUNS:
        raise InputError(f"{source}: grid: {points:,} grid points (the product of its lists' lengths) are more than "
                         f"the {MAX_RUNS:,} runs a campaign may have")
    if points * spec.runs > MAX_RUNS:
        at = "" if points == 1 else f" at each of {points:,} grid points"
        raise InputError(f"{source}: runs: {spec.runs:,} runs{at} make {points * spec.runs:,}, more than the "
                         f"{MAX_RUNS:,} a campaign may have; split it")


def _draw_rng(seed: int, point: int, draw: int, name: str) -> np.random.Generator:
    """The generator of one draw: campaign seed, grid point, draw at that point and the parameter's name (a CRC
    of it)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(point, draw, zlib.crc32(name.encode()))))


class CampaignRuns(Sequence[CampaignRun]):
    """Every run of a campaign, grid point by grid point (the grid's fields in the order given, the last varying
    fastest), ``runs`` draws at each; each run is built when it is asked for (its draws depend on its index alone),
    so the campaign's size costs nothing."""

    def __init__(self, spec: CampaignSpec) -> None:
        check_size(spec, f"campaign {spec.name}")
        self.spec = spec
        self._points = grid_points(spec)

    def __len__(self) -> int:
        return self._points * self.spec.runs

    @overload
    def __getitem__(self, index: int) -> CampaignRun: ...

    @overload
    def __getitem__(self, index: slice) -> list[CampaignRun]: ...

    def __getitem__(self, index: int | slice) -> CampaignRun | list[CampaignRun]:
        if isinstance(index, slice):
            return [self[k] for k in range(*index.indices(len(self)))]
        if not -len(self) <= index < len(self):
            raise IndexError(f"run {index} of a campaign of {len(self)}")
        return self._run(index % len(self))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sequence) and len(self) == len(other) and all(a == b for a, b in zip(self, other))

    __hash__ = None  # type: ignore[assignment]

    def _point(self, at: int) -> dict[str, Any]:
        """Grid point ``at`` (the order of itertools.product over the grid's lists)."""
        values = {}
        for field, choices in reversed(self.spec.grid.items()):
            at, k = divmod(at, len(choices))
            values[field] = choices[k]
        return {field: values[field] for field in self.spec.grid}

    def _run(self, index: int) -> CampaignRun:
        spec = self.spec
        at, draw = divmod(index, spec.runs)
        point, key = self._point(at), 0 if spec.paired else at
        samples = {name: dist.sample(name, _draw_rng(spec.seed, key, draw, name))
                   for name, dist in spec.parameters.items()}
        drawn = {name: value for name, (value, _) in samples.items()}
        columns = {key: v for name, value in point.items() for key, v in value_columns(name, value).items()}
        columns |= {key: v for _, cols in samples.values() for key, v in cols.items()}
        seed = int(_draw_rng(spec.seed, key, draw, "seed").integers(SEED_BOUND)) if spec.seeds == "campaign" else None
        settings = {**point, **drawn, **({} if seed is None else {"seed": seed})}
        overrides = [*spec.overrides, *(f"{field}={json.dumps(value)}" for field, value in settings.items())]
        return CampaignRun(index, point, drawn, seed, overrides, columns)


def campaign_runs(spec: CampaignSpec) -> CampaignRuns:
    """Every run of the campaign (:class:`CampaignRuns`: built when asked for); InputError beyond MAX_RUNS."""
    return CampaignRuns(spec)


def base_scenario(spec: CampaignSpec, folder: Path) -> str:
    """The base scenario as :func:`load_scenario` takes it: a bundled name, or the file resolved against the
    campaign file's ``folder``."""
    return spec.base if Path(spec.base).suffix not in (".yaml", ".yml") else str((folder / spec.base).resolve())


def run_scenario(spec: CampaignSpec, base: str, run: CampaignRun) -> Scenario:
    """A run's scenario (``base`` as :func:`base_scenario` gives it), validated: InputError naming the run and the
    field otherwise."""
    try:
        return load_scenario(base, run.overrides)
    except InputError as exc:
        raise InputError(f"campaign {spec.name}, run {run.index}: {exc}") from None


def run_scenarios(spec: CampaignSpec, folder: Path, runs: Iterable[CampaignRun]) -> list[Scenario]:
    """Every run's scenario, validated before any runs: the first that is not valid raises InputError naming the
    run and the field."""
    base = base_scenario(spec, folder)
    return [run_scenario(spec, base, run) for run in runs]
