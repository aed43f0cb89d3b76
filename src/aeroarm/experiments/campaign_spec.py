"""A robustness campaign's specification and its runs.

A spec (YAML) names a base scenario (bundled or a file), fixed ``overrides``, a ``grid`` (every combination of
the listed values) and ``parameters``: one distribution per scenario field, in the dotted form of ``--set``
(``uncertainty.mass_scale``, ``disturbances.0.k``). ``runs`` draws are made at every grid point. Every draw
derives from the campaign ``seed``, the grid point, the draw's number there and the parameter's name alone (not
from the other parameters, nor from the number of runs): adding a parameter or more runs leaves the earlier
draws as they were.
With ``seeds: campaign`` (the default) each run's scenario seed is drawn the same way; ``seeds: base`` keeps the
base scenario's.

Distributions: ``{uniform: [low, high]}``, ``{normal: {mean: m, std: s}}``, ``{log_uniform: [low, high]}``
(low > 0), ``{choice: [a, b, ...]}``, ``{bernoulli: p}`` (true with probability p).
"""

from __future__ import annotations

import itertools
import json
import math
import zlib
from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple, Union

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, field_validator, model_validator

from aeroarm.errors import InputError, describe_validation_error
from aeroarm.schema import Count, Real
from aeroarm.sim.scenario import Scenario, load_scenario

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
SEED_BOUND = 2**31
"""Run seeds are drawn in [0, SEED_BOUND)."""


def _ordered(bounds: tuple[float, float]) -> tuple[float, float]:
    if not bounds[0] < bounds[1]:
        raise ValueError(f"low ({bounds[0]}) must be below high ({bounds[1]})")
    return bounds


class Uniform(BaseModel):
    model_config = _STRICT
    uniform: tuple[Real, Real]

    _check = field_validator("uniform")(_ordered)

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(*self.uniform))


class NormalParameters(BaseModel):
    model_config = _STRICT
    mean: Real
    std: Real = Field(gt=0.0)


class Normal(BaseModel):
    model_config = _STRICT
    normal: NormalParameters

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.normal.mean, self.normal.std))


class LogUniform(BaseModel):
    model_config = _STRICT
    log_uniform: tuple[Annotated[Real, Field(gt=0.0)], Annotated[Real, Field(gt=0.0)]]

    _check = field_validator("log_uniform")(_ordered)

    def draw(self, rng: np.random.Generator) -> float:
        low, high = self.log_uniform
        return float(math.exp(rng.uniform(math.log(low), math.log(high))))


class Choice(BaseModel):
    model_config = _STRICT
    choice: list[Any] = Field(min_length=1)

    def draw(self, rng: np.random.Generator) -> Any:
        return self.choice[int(rng.integers(len(self.choice)))]


class Bernoulli(BaseModel):
    model_config = _STRICT
    bernoulli: Real = Field(ge=0.0, le=1.0)

    def draw(self, rng: np.random.Generator) -> bool:
        return bool(rng.random() < self.bernoulli)


DISTRIBUTIONS: dict[str, type[BaseModel]] = {"uniform": Uniform, "normal": Normal, "log_uniform": LogUniform,
                                             "choice": Choice, "bernoulli": Bernoulli}


def _kind(value: Any) -> str | None:
    """A distribution's kind (the one key of its mapping) as the branch tag ``type=KIND``, which error messages
    leave out of the field's name."""
    if isinstance(value, dict):
        kind = next(iter(value)) if len(value) == 1 else None
    else:
        kind = next((kind for kind, model in DISTRIBUTIONS.items() if isinstance(value, model)), None)
    return f"type={kind}" if kind in DISTRIBUTIONS else None


Distribution = Annotated[
    Union[tuple(Annotated[model, Tag(f"type={kind}")] for kind, model in DISTRIBUTIONS.items())],  # type: ignore[misc]
    Discriminator(_kind, custom_error_type="distribution",
                  custom_error_message=f"expected one key of {', '.join(DISTRIBUTIONS)}"),
]


class CampaignSpec(BaseModel):
    """A campaign file, validated (a field that does not exist, N <= 0 or a bad bound names itself)."""

    model_config = _STRICT
    name: str
    base: str
    """A bundled scenario name or a scenario file (relative to the campaign file)."""
    overrides: list[str] = []
    runs: Count = Field(default=1, ge=1)
    """Draws per grid point."""
    seed: Count = Field(default=0, ge=0)
    seeds: Literal["campaign", "base"] = "campaign"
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


def load_campaign(path: str | Path) -> tuple[CampaignSpec, Path]:
    """The spec in ``path`` and the file's folder (for a base scenario given as a relative path)."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such campaign file") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise InputError(f"{path}: not a readable YAML file ({type(exc).__name__})") from None
    try:
        return CampaignSpec.model_validate(raw), path.parent
    except ValidationError as exc:
        raise InputError(describe_validation_error(str(path), exc)) from None


def _draw_rng(seed: int, point: int, draw: int, name: str) -> np.random.Generator:
    """The generator of one draw: campaign seed, grid point, draw at that point and the parameter's name (a CRC
    of it)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(point, draw, zlib.crc32(name.encode()))))


def campaign_runs(spec: CampaignSpec) -> list[CampaignRun]:
    """Every run of the campaign, grid point by grid point (the grid's fields in the order given), ``runs`` draws
    at each."""
    fields = list(spec.grid)
    points = [dict(zip(fields, values)) for values in itertools.product(*spec.grid.values())] if fields else [{}]
    runs = []
    for index in range(len(points) * spec.runs):
        at, draw = divmod(index, spec.runs)
        point = points[at]
        drawn = {name: dist.draw(_draw_rng(spec.seed, at, draw, name)) for name, dist in spec.parameters.items()}
        seed = int(_draw_rng(spec.seed, at, draw, "seed").integers(SEED_BOUND)) if spec.seeds == "campaign" else None
        settings = {**point, **drawn, **({} if seed is None else {"seed": seed})}
        overrides = [*spec.overrides, *(f"{field}={json.dumps(value)}" for field, value in settings.items())]
        runs.append(CampaignRun(index, point, drawn, seed, overrides))
    return runs


def base_scenario(spec: CampaignSpec, folder: Path) -> str:
    """The base scenario as :func:`load_scenario` takes it: a bundled name, or the file resolved against the
    campaign file's ``folder``."""
    return spec.base if Path(spec.base).suffix not in (".yaml", ".yml") else str((folder / spec.base).resolve())


def run_scenarios(spec: CampaignSpec, folder: Path, runs: list[CampaignRun]) -> list[Scenario]:
    """Every run's scenario, validated before any runs: the first that is not valid raises InputError naming the
    run and the field."""
    base = base_scenario(spec, folder)
    scenarios = []
    for run in runs:
        try:
            scenarios.append(load_scenario(base, run.overrides))
        except InputError as exc:
            raise InputError(f"campaign {spec.name}, run {run.index}: {exc}") from None
    return scenarios
