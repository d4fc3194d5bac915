"""``paper_configs/search_spaces.yaml``: the optuna distributions ``bench tune`` samples.

Each algorithm maps ``--set`` keys to a float, int or categorical distribution. Keys are
checked against the algorithm's constructor (and the run keys) on load, so a typo fails
before any trial starts. Categorical choices may be lists (network widths): optuna stores
only scalars, so such choices are offered to it as their JSON text and decoded back.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal

import optuna
from pydantic import Field, RootModel, model_validator

import algos
from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    RUN_KEYS,
    ConfigError,
    load_hyperparams,
    read_yaml,
    validate_model,
)
from benchmark.experiments.game import GAME_PREFIXES
from envs.config_files import StrictModel, config_dir


class FloatDimension(StrictModel):
    type: Literal["float"]
    low: float
    high: float
    log: bool = False
    step: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> FloatDimension:
        _check_bounds(self.low, self.high, self.log)
        if self.log and self.step is not None:
            raise ValueError("log and step cannot be combined")
        return self


class IntDimension(StrictModel):
    type: Literal["int"]
    low: int
    high: int
    log: bool = False
    step: int = Field(default=1, gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> IntDimension:
        _check_bounds(self.low, self.high, self.log)
        if self.log and self.step != 1:
            raise ValueError("log and step cannot be combined")
        return self


class CategoricalDimension(StrictModel):
    type: Literal["categorical"]
    choices: list[Any] = Field(min_length=1)


def _check_bounds(low: float, high: float, log: bool) -> None:
    if not (math.isfinite(low) and math.isfinite(high)) or low > high:
        raise ValueError(f"expected finite low <= high, got low={low}, high={high}")
    if log and low <= 0:
        raise ValueError(f"a log scale needs low > 0, got low={low}")


Dimension = Annotated[FloatDimension | IntDimension | CategoricalDimension,
                      Field(discriminator="type")]
SearchSpace = dict[str, Dimension]


class SearchSpacesFile(RootModel[dict[str, dict[str, Dimension]]]):
    @model_validator(mode="after")
    def _known_algorithms(self) -> SearchSpacesFile:
        for name in self.root:
            if name not in ALGORITHM_ORDER:
                raise ValueError(f"unknown algorithm {name!r}; allowed: "
                                 f"{', '.join(ALGORITHM_ORDER)}")
        return self


def default_path() -> Path:
    return config_dir() / "search_spaces.yaml"


def load_search_space(algo: str, path: Path | str | None = None) -> SearchSpace:
    """The distributions of ``algo``, every key checked against its class and the run keys."""

    source = Path(path) if path is not None else default_path()
    parsed: SearchSpacesFile = validate_model(SearchSpacesFile, read_yaml(source), source)
    if algo not in parsed.root:
        raise ConfigError(f"{source}: no search space for {algo!r}; defined for: "
                          f"{', '.join(parsed.root) or 'none'}")
    space = parsed.root[algo]
    if not space:
        raise ConfigError(f"{source}: field '{algo}': the search space is empty")
    entry = load_hyperparams().algorithms[algo]
    cls = algos.ALGOS[algo].algorithm_class(entry.minimax)
    names = {key.removeprefix("hyperparams.").split(".")[0]: key
             for key in space
             if key not in RUN_KEYS and not key.startswith(GAME_PREFIXES)}
    try:
        algos.check_hyperparameters(algo, cls, dict.fromkeys(names))
    except ValueError as error:
        raise ConfigError(f"{source}: field '{algo}': {error}; or one of the run keys "
                          f"{', '.join(RUN_KEYS)}") from None
    return space


def _encoded(choice: Any) -> Any:
    """A choice as optuna may store it: scalars as they are, anything else as JSON text."""
    if choice is None or isinstance(choice, bool | int | float | str):
        return choice
    return json.dumps(choice)


def suggest(trial: optuna.Trial, space: SearchSpace) -> dict[str, Any]:
    """One value per key of ``space``, as ``--set`` overrides (decoded from optuna's form)."""
    values: dict[str, Any] = {}
    for name, dimension in space.items():
        if isinstance(dimension, FloatDimension):
            values[name] = trial.suggest_float(name, dimension.low, dimension.high,
                                               log=dimension.log, step=dimension.step)
        elif isinstance(dimension, IntDimension):
            values[name] = trial.suggest_int(name, dimension.low, dimension.high,
                                             log=dimension.log, step=dimension.step)
        else:
            encoded = [_encoded(choice) for choice in dimension.choices]
            picked = trial.suggest_categorical(name, encoded)
            values[name] = dimension.choices[encoded.index(picked)]
    return values

