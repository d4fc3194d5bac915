"""Params files: one algorithm's tuned values, written by ``bench tune --best`` and read by
``bench train --params FILE`` and ``bench reproduce --params FILE``.

The file is YAML::

    algo: dqn
    params: {learning_rate: 0.0012, policy_kwargs.net_arch: [256, 256]}
    source: {study: ..., storage: ..., trial: 7, value: 0.31, ...}

``params`` are ``--set`` overrides (same keys, same meaning); ``source`` says where they
came from and is not read back. ``--set`` given beside ``--params`` wins over the file.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import Field, field_validator

from benchmark.experiments.configs import ALGORITHM_ORDER, ConfigError, read_yaml, validate_model
from envs.config_files import StrictModel
from envs.files import write_file_atomic


class ParamsFile(StrictModel):
    algo: str
    params: dict[str, Any] = Field(min_length=1)
    source: dict[str, Any] = Field(default_factory=dict)

    @field_validator("algo")
    @classmethod
    def _known_algorithm(cls, value: str) -> str:
        if value not in ALGORITHM_ORDER:
            raise ValueError(f"unknown algorithm {value!r}; allowed: {', '.join(ALGORITHM_ORDER)}")
        return value


def load_params_file(path: Path | str) -> ParamsFile:
    source = Path(path)
    return validate_model(ParamsFile, read_yaml(source), source)


def write_params_file(path: Path | str, algo: str, params: Mapping[str, Any],
                      source: Mapping[str, Any]) -> Path:
    body = ParamsFile(algo=algo, params=dict(params), source=dict(source))
    text = ("# Tuned values of one algorithm: `bench train ALGO --params FILE` or\n"
            "# `bench reproduce ... --params FILE` applies `params` as --set overrides.\n"
            + yaml.safe_dump(body.model_dump(), sort_keys=False))
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    return write_file_atomic(target, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def overrides_by_algorithm(paths: Sequence[Path | str]) -> dict[str, dict[str, Any]]:
    """Each file's ``params`` under its algorithm; two files for one algorithm are an error."""
    out: dict[str, dict[str, Any]] = {}
    origin: dict[str, Path] = {}
    for path in paths:
        loaded = load_params_file(path)
        if loaded.algo in out:
            raise ConfigError(f"--params {path}: a second params file for {loaded.algo!r} "
                              f"(the first is {origin[loaded.algo]}); give one per algorithm")
        out[loaded.algo] = dict(loaded.params)
        origin[loaded.algo] = Path(path)
    return out
