"""Aircraft performance limits (SPEC §2), loaded from ``paper_configs/aircraft/*.yaml``.

The limits bound the control channels the manoeuvres saturate (n_x, n_z, roll rate), the
speed the point-mass model may reach (it has no drag term) and the hard deck. Numba kernels
cannot take a pydantic model, so :meth:`AircraftLimits.as_array` packs the values into a
``float64`` vector indexed by the ``LIM_*`` constants below (roll rate in rad/s there).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

AIRCRAFT_CONFIG_DIR = Path(__file__).resolve().parents[1] / "paper_configs" / "aircraft"

# Layout of AircraftLimits.as_array().
LIM_NX_MIN = 0
LIM_NX_MAX = 1
LIM_NZ_MIN = 2
LIM_NZ_MAX = 3
LIM_P_MAX = 4  # maximum roll rate, rad/s
LIM_V_MIN = 5
LIM_V_MAX = 6
LIM_HARD_DECK = 7
LIM_BANK_HOLD = 8  # 1.0: the trimmed roll channel holds the bank angle; 0.0: zero roll rate
N_LIMITS = 9


class AircraftConfigError(ValueError):
    """An aircraft config that cannot be used; the message names the file and the field."""


class AircraftLimits(BaseModel):
    """Limits of one aircraft type; both sides of the game fly the same one."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(description="config name, for reports")
    nx_min: float = Field(ge=-5.0, le=0.0, description="minimum axial load factor")
    nx_max: float = Field(gt=0.0, le=5.0, description="maximum axial load factor")
    nz_min: float = Field(ge=-10.0, le=0.0, description="minimum normal load factor (g)")
    nz_max: float = Field(gt=1.0, le=15.0, description="maximum normal load factor (g)")
    roll_rate_max_deg_s: float = Field(gt=0.0, le=720.0, description="max roll rate, deg/s")
    v_min: float = Field(gt=0.0, description="minimum speed, m/s")
    v_max: float = Field(gt=0.0, description="maximum speed, m/s")
    hard_deck_m: float = Field(ge=0.0, description="altitude below which a side loses, m")
    bank_hold: bool = Field(
        default=True,
        description="trimmed roll channel holds the bank (SPEC mu' = p) instead of p = 0",
    )
    sources: dict[str, str] = Field(
        default_factory=dict, description="field name -> where its value comes from"
    )

    @model_validator(mode="after")
    def _check_consistent(self) -> AircraftLimits:
        """Reject ranges the control law cannot work with."""
        if self.v_min >= self.v_max:
            raise ValueError(f"v_min ({self.v_min}) must be below v_max ({self.v_max})")
        unknown = sorted(set(self.sources) - set(_VALUE_FIELDS))
        if unknown:
            raise ValueError(
                f"sources names unknown fields {unknown}; allowed: {', '.join(_VALUE_FIELDS)}"
            )
        return self

    @property
    def roll_rate_max(self) -> float:
        """Maximum roll rate in rad/s, the unit of the dynamics."""
        return math.radians(self.roll_rate_max_deg_s)

    def as_array(self) -> np.ndarray:
        """The limits as ``float64[N_LIMITS]`` for numba kernels (layout: ``LIM_*``)."""
        limits = np.empty(N_LIMITS, dtype=np.float64)
        limits[LIM_NX_MIN] = self.nx_min
        limits[LIM_NX_MAX] = self.nx_max
        limits[LIM_NZ_MIN] = self.nz_min
        limits[LIM_NZ_MAX] = self.nz_max
        limits[LIM_P_MAX] = self.roll_rate_max
        limits[LIM_V_MIN] = self.v_min
        limits[LIM_V_MAX] = self.v_max
        limits[LIM_HARD_DECK] = self.hard_deck_m
        limits[LIM_BANK_HOLD] = 1.0 if self.bank_hold else 0.0
        return limits


_VALUE_FIELDS = (
    "nx_min",
    "nx_max",
    "nz_min",
    "nz_max",
    "roll_rate_max_deg_s",
    "v_min",
    "v_max",
    "hard_deck_m",
    "bank_hold",
)


def available_aircraft() -> list[str]:
    """Names of the aircraft configs shipped in ``paper_configs/aircraft``."""
    return sorted(p.stem for p in AIRCRAFT_CONFIG_DIR.glob("*.yaml"))


def _resolve(name_or_path: str | Path) -> Path:
    """A config name (``"default"``) or a path to a YAML file -> the file's path."""
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or text.endswith((".yaml", ".yml")) or "/" in text:
        path = Path(name_or_path)
        if not path.is_file():
            raise AircraftConfigError(f"aircraft config file not found: {path}")
        return path
    path = AIRCRAFT_CONFIG_DIR / f"{text}.yaml"
    if not path.is_file():
        raise AircraftConfigError(
            f"no aircraft config named {text!r}; available: {', '.join(available_aircraft())}"
        )
    return path


def _describe(error: dict[str, Any]) -> str:
    """One pydantic error as 'field <name>: <problem>' with the allowed values."""
    field = ".".join(str(part) for part in error["loc"])
    if not field:  # a cross-field check: its message names the fields
        return str(error["msg"]).removeprefix("Value error, ")
    if error["type"] == "extra_forbidden":
        allowed = ", ".join(["name", *_VALUE_FIELDS, "sources"])
        return f"unknown field {field!r}; allowed fields: {allowed}"
    if error["type"] == "missing":
        return f"field {field!r} is missing"
    return f"field {field!r}: {error['msg']} (got {error.get('input')!r})"


def limits_from_dict(data: Any, source: str = "<dict>") -> AircraftLimits:
    """Validate a mapping as :class:`AircraftLimits`; errors name ``source`` and the field."""
    if not isinstance(data, dict):
        raise AircraftConfigError(f"{source}: expected a mapping of fields, got {type(data)}")
    try:
        return AircraftLimits.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(_describe(e) for e in exc.errors())
        raise AircraftConfigError(f"{source}: {problems}") from None


def load_aircraft(name_or_path: str | Path = "default") -> AircraftLimits:
    """Load the limits named ``name_or_path`` (a name in ``paper_configs/aircraft`` or a path)."""
    path = _resolve(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise AircraftConfigError(f"{path}: not valid YAML: {exc}") from None
    return limits_from_dict(data, source=str(path))
