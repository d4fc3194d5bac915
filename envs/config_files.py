"""The config files under ``paper_configs/``: one strict loader for all of them.

Aircraft limits, scenarios, hyperparameters, experiments, profiles, search spaces and the
paper's claims are YAML files validated by pydantic models that refuse unknown fields (a
typo must not fall back to a default and change a published number). This module is what
they share: the config directory (``paper_configs/`` at the repository root, or
``$TZSG3D_CONFIG_DIR``), name-or-path resolution, the YAML reader and one error format,
``<file>: invalid <Model> (N problem(s))`` followed by ``field 'a.b': what was wrong``.

The reader reads numbers as YAML 1.2 does (``5e-4`` is a float, where YAML 1.1 makes it a
string) and leaves every quoted scalar a string (``"2024"``, ``"nan"``).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

CONFIG_DIR_ENV = "TZSG3D_CONFIG_DIR"


class ConfigFileError(ValueError):
    """A config that cannot be used; the message names the file, the field and what is
    allowed. Each kind of config raises its own subclass."""


class StrictModel(BaseModel):
    """Base of every config schema: unknown fields are errors, loaded values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


SHIPPED_CONFIG_DIR = Path(__file__).resolve().parent.parent / "paper_configs"
"""The repository's own ``paper_configs`` (what ``$TZSG3D_CONFIG_DIR`` replaces)."""


def config_dir() -> Path:
    """The ``paper_configs`` directory (``$TZSG3D_CONFIG_DIR`` overrides the repository's)."""
    override = os.environ.get(CONFIG_DIR_ENV)
    if override:
        return Path(override).expanduser()
    return SHIPPED_CONFIG_DIR


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2's floats: an exponent needs no dot (``5e-4``, ``1E3``)."""


_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$")
_Loader.yaml_implicit_resolvers = {key: list(value) for key, value
                                   in yaml.SafeLoader.yaml_implicit_resolvers.items()}
for _first in "-+0123456789.":  # after YAML 1.1's own int and float patterns
    _Loader.yaml_implicit_resolvers.setdefault(_first, []).append(
        ("tag:yaml.org,2002:float", _EXPONENT_FLOAT))


def parse_yaml(text: str) -> Any:
    """``text`` as YAML with this module's number rules (also used for ``--set`` values)."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: Path, error: type[ConfigFileError] = ConfigFileError) -> Any:
    """The YAML document at ``path``; a missing file or bad YAML raises ``error`` naming it."""
    if not path.is_file():
        raise error(f"{path}: config file not found")
    try:
        return parse_yaml(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as problem:
        raise error(f"{path}: not valid YAML: {problem}") from None


def looks_like_path(name_or_path: str | os.PathLike[str]) -> bool:
    """A path (a ``PathLike``, a ``/`` or a ``.yaml`` ending) rather than a config name."""
    text = os.fspath(name_or_path)
    return (isinstance(name_or_path, os.PathLike) or "/" in text or os.sep in text
            or text.endswith((".yaml", ".yml")))


def available(folder: str) -> list[str]:
    """Names of the configs in ``<config dir>/<folder>`` (files starting with ``_`` are
    bases that other files extend, not configs of their own)."""
    directory = config_dir() / folder
    return sorted(p.stem for p in directory.glob("*.yaml") if not p.stem.startswith("_"))


def resolve_config(folder: str, name_or_path: str | os.PathLike[str], what: str,
                   error: type[ConfigFileError] = ConfigFileError) -> Path:
    """``<config dir>/<folder>/<name>.yaml`` for a name, the file itself for a path."""
    if looks_like_path(name_or_path):
        path = Path(os.fspath(name_or_path)).expanduser()
        if not path.is_file():
            raise error(f"{path}: {what} file not found")
        return path
    path = config_dir() / folder / f"{os.fspath(name_or_path)}.yaml"
    if not path.is_file():
        raise error(f"{path}: no {what} named {os.fspath(name_or_path)!r}; available: "
                    f"{', '.join(available(folder)) or 'none'} (or a path to a .yaml file)")
    return path


def format_validation_error(source: Path | str, problem: ValidationError,
                            model: type[BaseModel]) -> str:
    """``<source>: invalid <Model> (N problem(s))`` and one ``field 'a.b': ...`` line each."""
    lines = [f"{source}: invalid {model.__name__} ({problem.error_count()} problem(s))"]
    for item in problem.errors(include_url=False):
        loc = item["loc"]
        field = ".".join(str(part) for part in loc) or "<top level>"
        message = str(item["msg"]).removeprefix("Value error, ")
        if item["type"] == "extra_forbidden":
            allowed = fields_at(model, loc[:-1])
            message = f"unknown field; allowed here: {', '.join(allowed) or 'none'}"
        elif item["type"] == "missing":
            message = "required field is missing"
        got = item.get("input")
        quiet = item["type"] in ("missing", "extra_forbidden") or isinstance(got, dict | list)
        lines.append(f"  field '{field}': {message}" + ("" if quiet else f" (got {got!r})"))
    return "\n".join(lines)


def fields_at(model: type, loc: Sequence[Any]) -> list[str]:
    """Field names of the (nested) model at ``loc``, for "allowed here" messages."""
    current: Any = model
    for part in loc:
        fields = getattr(current, "model_fields", None)
        if fields is None or part not in fields:
            args = getattr(current, "__args__", ())  # dict-valued fields: their value type
            current = args[-1] if args else current
            if getattr(current, "model_fields", None) is None:
                return []
            continue
        current = fields[part].annotation
        if getattr(current, "__origin__", None) is dict:
            current = current.__args__[-1]
    fields = getattr(current, "model_fields", None)
    return sorted(fields) if fields else []


def validate(model: type[BaseModel], data: Any, source: Path | str,
             error: type[ConfigFileError] = ConfigFileError) -> Any:
    """``data`` as ``model``; a non-mapping or an invalid field raises ``error``."""
    if not isinstance(data, Mapping):
        raise error(f"{source}: expected a mapping of fields, got {type(data).__name__}")
    try:
        return model.model_validate(dict(data))
    except ValidationError as problem:
        raise error(format_validation_error(source, problem, model)) from None


def set_dotted(data: dict[str, Any], overrides: Mapping[str, Any],
               error: type[ConfigFileError]) -> dict[str, Any]:
    """``data`` (a model's dump) with dotted-key overrides set in place (``{"a.b": 1}``).

    Every section named on the way must exist, so a typo names the fields allowed there;
    the caller validates the result again.
    """
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        node: Any = data
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict) or part not in node:
                known = sorted(node) if isinstance(node, dict) else []
                raise error(f"override '{dotted}': no field '{'.'.join(parts[: depth + 1])}'; "
                            f"allowed: {known}")
            node = node[part]
        if not isinstance(node, dict):
            raise error(f"override '{dotted}': '{'.'.join(parts[:-1])}' is not a section")
        node[parts[-1]] = value
    return data
