"""Scenario files: the initial posture and every game rule of one experiment, validated.

A scenario lives in ``paper_configs/scenarios/<name>.yaml``. The schema below is strict
(unknown fields are errors) because a typo in a config must not silently fall back to a
default and change a published number. Every problem while loading (missing file, broken
YAML, unknown or ill-typed field, bad value) raises :class:`ScenarioError`, whose message
names the file, the field and what was expected.

Positions are written as the paper prints them in Tables 4/5: ``(x, y, z)`` with x north,
y east and z down; :meth:`SideSetup.initial_state` converts to the project's state layout
``[x, y, h, v, gamma, psi, mu]`` with altitude up (``h = -z``).

A file may extend another through ``base: <file>``: the three postures of the paper share
``_game_rules.yaml``, so an interpretation flipped there applies to all of them. The config
directory is ``paper_configs/`` at the repository root, found from this file's location; the
environment variable ``TZSG3D_CONFIG_DIR`` points elsewhere.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from envs.config_files import (
    CONFIG_DIR_ENV,
    ConfigFileError,
    StrictModel,
    available,
    config_dir,
    read_yaml,
    resolve_config,
    set_dotted,
    validate,
)

BASE_FIELD = "base"

__all__ = ["CONFIG_DIR_ENV", "Scenario", "ScenarioError", "apply_overrides", "config_dir",
           "list_scenarios", "load_scenario", "scenario_data", "scenario_from_dict"]


class ScenarioError(ConfigFileError):
    """A scenario file could not be loaded; the message names file, field and expectation."""


def scenarios_dir() -> Path:
    """Where named scenarios live."""
    return config_dir() / "scenarios"


def aircraft_source(name_or_path: str) -> str | Path:
    """The aircraft file a scenario names, looked up in the same config directory.

    A name found in ``<config dir>/aircraft`` becomes that path (so ``TZSG3D_CONFIG_DIR``
    moves aircraft and scenarios together); anything else is passed on unchanged.
    """
    candidate = config_dir() / "aircraft" / f"{name_or_path}.yaml"
    return candidate if candidate.is_file() else name_or_path


class SideSetup(StrictModel):
    """Initial condition of one aircraft, in the paper's printed convention."""

    position_xyz_m: tuple[float, float, float] = Field(
        description="(x north, y east, z down) in metres, as printed in Tables 4/5"
    )
    heading_deg: float = Field(description="0 = north, clockwise positive")
    gamma_deg: float = Field(0.0, ge=-90.0, le=90.0, description="flight-path angle")
    speed_mps: float = Field(gt=0.0)
    bank_deg: float = 0.0
    health: int = Field(3, ge=1)

    def initial_state(self) -> np.ndarray:
        """State ``[x, y, h, v, gamma, psi, mu]`` (altitude up, radians)."""
        x, y, z = self.position_xyz_m
        return np.array(
            [
                x,
                y,
                -z,
                self.speed_mps,
                math.radians(self.gamma_deg),
                math.radians(self.heading_deg),
                math.radians(self.bank_deg),
            ]
        )


class Timing(StrictModel):
    """Clock of the game: physics step, decision period, round length."""

    decision_period_s: float = Field(1.0, gt=0.0)
    physics_dt_s: float = Field(0.01, gt=0.0)
    max_time_s: float = Field(300.0, gt=0.0)

    @model_validator(mode="after")
    def _whole_number_of_steps(self) -> Timing:
        ratio = self.decision_period_s / self.physics_dt_s
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ValueError(
                f"decision_period_s ({self.decision_period_s}) must be a whole multiple of "
                f"physics_dt_s ({self.physics_dt_s})"
            )
        return self

    @property
    def physics_steps_per_decision(self) -> int:
        return int(round(self.decision_period_s / self.physics_dt_s))

    @property
    def max_decisions(self) -> int:
        return int(math.ceil(self.max_time_s / self.decision_period_s - 1e-9))


class WeaponZone(StrictModel):
    """A hit needs ``min_range_m <= d <= range_m``, ATA <= ``cone_deg`` (and HCA <=
    ``aspect_max_deg`` when set) held ``dwell_s``.

    After a hit the weapon is cold for ``cooldown_s``; only then does a new dwell start.
    """

    range_m: float = Field(gt=0.0)
    min_range_m: float = Field(0.0, ge=0.0)
    cone_deg: float = Field(gt=0.0, le=180.0)
    aspect_max_deg: float | None = Field(
        None, gt=0.0, le=180.0,
        description="Eq. (11)'s beta_r < 30 deg: the angle between the two velocity vectors "
        "(HCA) must stay below this for a hit (a rear-quarter zone); None: no aspect term")
    dwell_s: float = Field(ge=0.0)
    cooldown_s: float = Field(ge=0.0)
    note: str = ""


class KillRate(StrictModel):
    """Measured share of expert-vs-expert rounds ending in a kill under one zone variant."""

    rounds: int = Field(ge=1)
    kill_rate: float = Field(ge=0.0, le=1.0)
    red: str = ""
    blue: str = ""
    command: str = ""
    note: str = ""


class WeaponZoneConfig(StrictModel):
    """Named zone variants, the one in force, and the measurements that justify the choice."""

    variants: dict[str, WeaponZone]
    active: str
    measured_kill_rates: dict[str, KillRate] = Field(default_factory=dict)

    @field_validator("active")
    @classmethod
    def _active_is_a_variant(cls, value: str, info: ValidationInfo) -> str:
        variants = info.data.get("variants")
        if variants is not None and value not in variants:
            raise ValueError(f"{value!r} is not a variant; allowed: {sorted(variants)}")
        return value

    @field_validator("measured_kill_rates")
    @classmethod
    def _rates_name_variants(
        cls, value: dict[str, KillRate], info: ValidationInfo
    ) -> dict[str, KillRate]:
        variants = info.data.get("variants") or {}
        unknown = sorted(set(value) - set(variants))
        if unknown:
            raise ValueError(f"unknown variants {unknown}; allowed: {sorted(variants)}")
        return value

    @property
    def zone(self) -> WeaponZone:
        """The variant in force."""
        return self.variants[self.active]


class SensorFrames(StrictModel):
    """Frames of the opponent arrive at uniform random intervals (the paper's ~5-10 Hz)."""

    enabled: bool = True
    interval_s: tuple[float, float] = (0.1, 0.2)

    @field_validator("interval_s")
    @classmethod
    def _ordered_positive(cls, value: tuple[float, float]) -> tuple[float, float]:
        low, high = value
        if not 0.0 < low <= high:
            raise ValueError(f"interval_s must satisfy 0 < low <= high, got {list(value)}")
        return value


class SensorLatency(StrictModel):
    """A frame reports the opponent as it was ``seconds`` ago."""

    enabled: bool = False
    seconds: float = Field(0.0, ge=0.0, le=5.0)


class SensorNoise(StrictModel):
    """Gaussian noise (standard deviations) added to each reported quantity."""

    enabled: bool = False
    position_m: float = Field(0.0, ge=0.0)
    speed_mps: float = Field(0.0, ge=0.0)
    angle_deg: float = Field(0.0, ge=0.0)


class Sensors(StrictModel):
    frames: SensorFrames = SensorFrames()
    latency: SensorLatency = SensorLatency()
    noise: SensorNoise = SensorNoise()


class RewardWeights(StrictModel):
    """Weights of the angle, distance and speed terms; they must sum to 1 (Eq. 16)."""

    angle: float = Field(ge=0.0)
    distance: float = Field(ge=0.0)
    speed: float = Field(ge=0.0)

    @model_validator(mode="after")
    def _sum_to_one(self) -> RewardWeights:
        total = self.angle + self.distance + self.speed
        if abs(total - 1.0) > 1e-9:
            raise ValueError(f"angle + distance + speed must equal 1, got {total}")
        return self


class Reward(StrictModel):
    """Red's reward, docs/reading.md §6."""

    r0: float = Field(100.0, ge=0.0)
    near: RewardWeights
    far: RewardWeights
    switch_range_m: float = Field(gt=0.0)
    speed_ratio: Literal["own_over_opponent", "literal"] = "own_over_opponent"
    distance_reading: Literal["closure", "printed"] = "closure"
    env_reading: Literal["kill", "per_hit"] = Field(
        "kill", description="kill: r0 at the end of a round won or lost; per_hit: r0 for each "
        "hit scored, -r0 for each taken, and +-r0 for a crash (Eq. 11 as a zone reward)")
    blood_reading: Literal["level", "change"] = Field(
        "level", description="level: health_r - health_b every decision; change: its change "
        "over the decision")
    shaping_scale: float = Field(
        1.0, ge=0.0, description="multiplies w_a r_a + w_d r_d + w_v r_v (not r_blood)")
    episode_return_bounds: tuple[float, float]

    @field_validator("episode_return_bounds")
    @classmethod
    def _ordered(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not value[0] < value[1]:
            raise ValueError(
                f"episode_return_bounds must be [low, high] with low < high, got {list(value)}"
            )
        return value


class ObservationScales(StrictModel):
    """Which view a side gets (``kind``) and the affine maps that put each observed quantity
    at about [-1, 1]."""

    kind: Literal["paper", "egocentric"] = Field(
        "paper", description="paper: the 14-dim list of Section 3.2.1; egocentric: own "
        "attitude and the opponent in own axes (envs.observation)")
    position_scale_m: float = Field(10000.0, gt=0.0)
    altitude_center_m: float = 6000.0
    altitude_scale_m: float = Field(6000.0, gt=0.0)
    speed_center_mps: float = 265.0
    speed_scale_mps: float = Field(185.0, gt=0.0)
    altitude_difference_scale_m: float = Field(3000.0, gt=0.0)


class Randomization(StrictModel):
    """Optional uniform perturbation (+- each value) of both initial states at reset."""

    enabled: bool = False
    position_m: float = Field(0.0, ge=0.0)
    altitude_m: float = Field(0.0, ge=0.0)
    heading_deg: float = Field(0.0, ge=0.0)
    speed_mps: float = Field(0.0, ge=0.0)


class GoalConfig(StrictModel):
    """Desired posture of the goal-conditioned env (HER) and when it counts as reached.

    ``None`` fields follow the active weapon zone: desired range in the middle of the zone's
    range interval, range tolerance its half-width, ATA tolerance its cone.
    """

    range_m: float | None = Field(None, ge=0.0, description="desired range; None: zone middle")
    ata_deg: float = Field(0.0, ge=0.0, le=180.0, description="desired ATA")
    aa_deg: float = Field(0.0, ge=0.0, le=180.0, description="desired AA")
    range_tolerance_m: float | None = Field(None, gt=0.0, description="None: zone half-width")
    ata_tolerance_deg: float | None = Field(None, gt=0.0, le=180.0, description="None: cone")
    aa_tolerance_deg: float = Field(60.0, gt=0.0, le=180.0, description="AA tolerance")
    bonus: float = Field(1.0, description="reward added when the goal is reached")
    range_scale_m: float | None = Field(
        None, gt=0.0, description="range of goal value 1; None: the observation's position scale"
    )


class Scenario(StrictModel):
    """One experiment's initial posture and game rules."""

    name: str
    description: str = ""
    aircraft: str
    red: SideSetup
    blue: SideSetup
    timing: Timing = Timing()
    escape_range_m: float = Field(gt=0.0)
    weapon_zone: WeaponZoneConfig
    sensors: Sensors = Sensors()
    reward: Reward
    observation: ObservationScales = ObservationScales()
    randomize: Randomization = Randomization()
    goal: GoalConfig = GoalConfig()

    def initial_states(self) -> np.ndarray:
        """``(2, 7)`` initial states, red first."""
        return np.stack([self.red.initial_state(), self.blue.initial_state()])

    def initial_health(self) -> np.ndarray:
        return np.array([self.red.health, self.blue.health], dtype=np.int64)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a mapping as a :class:`Scenario`; ``source`` names it in error messages."""
    return validate(Scenario, data, source, ScenarioError)


def list_scenarios() -> list[str]:
    """Names of the scenarios in the config directory (files starting with ``_`` are bases)."""
    return available("scenarios")


def _resolve(name_or_path: str | os.PathLike[str]) -> Path:
    return resolve_config("scenarios", name_or_path, "scenario", ScenarioError)


def _read_mapping(path: Path) -> dict[str, Any]:
    data = read_yaml(path, ScenarioError)
    if not isinstance(data, Mapping):
        raise ScenarioError(
            f"{path}: a scenario must be a mapping of fields, got {type(data).__name__}"
        )
    return dict(data)


def _merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``override`` on top of ``base``; sections (mappings) merge key by key."""
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _merged_mapping(path: Path, chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The file's fields on top of those of its ``base`` file (recursively)."""
    data = _read_mapping(path)
    base = data.pop(BASE_FIELD, None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ScenarioError(
            f"{path}: field '{BASE_FIELD}': expected a file name next to this one, got {base!r}"
        )
    base_path = path.parent / base
    if not base_path.is_file():
        raise ScenarioError(f"{path}: field '{BASE_FIELD}': file {base_path} not found")
    here = (*chain, path.resolve())
    if base_path.resolve() in here:
        raise ScenarioError(f"{path}: field '{BASE_FIELD}': {base!r} is already in the chain")
    return _merge(_merged_mapping(base_path, here), data)


def scenario_data(name_or_path: str | os.PathLike[str]) -> dict[str, Any]:
    """The raw fields of a scenario with its ``base`` merged in, before validation."""
    return _merged_mapping(_resolve(name_or_path))


def load_scenario(name_or_path: str | os.PathLike[str]) -> Scenario:
    """Load a scenario by name (``paper_configs/scenarios/<name>.yaml``) or by file path.

    A file may name a ``base`` file (a path relative to it) whose fields it extends: the
    paper's postures share one file of game rules that way.
    """
    path = _resolve(name_or_path)
    return scenario_from_dict(_merged_mapping(path), source=str(path))


def apply_overrides(scenario: Scenario, overrides: Mapping[str, Any]) -> Scenario:
    """A copy of ``scenario`` with dotted-key overrides (``{"weapon_zone.active": "literal"}``).

    The result is validated again, so an override obeys the same rules as the file.
    """
    data = set_dotted(scenario.model_dump(), overrides, ScenarioError)
    return scenario_from_dict(data, source=f"scenario {scenario.name!r} with overrides")
