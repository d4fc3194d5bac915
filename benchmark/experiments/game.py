"""The game a run is trained in: every rule of its scenario and its aircraft's limits.

A run's numbers depend on every game rule, not only on the scenario's name, so the run
config stores the resolved rules (``game``) and the run directory is named by the
scenario's name plus, where a rule differs from the scenario of that name shipped in the
repository's ``paper_configs/``, a short digest of the rules that differ (``fig9c`` for
the shipped rules, ``fig9c-3f2a9c1e`` with ``weapon_zone.active: literal``). A rule flipped
in a copied config directory (``TZSG3D_CONFIG_DIR``), in a scenario file given as a path,
or with ``--set scenario.KEY=VALUE`` / ``--set aircraft.KEY=VALUE`` therefore trains runs
beside the shipped ones, and no report mixes the two.

Fields that decide no number (names, descriptions, notes, the measurements quoted beside
the weapon-zone variants, the zone variants not in force) are left out of the comparison.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from envs.aircraft import AircraftConfigError, AircraftLimits, limits_from_dict, load_aircraft
from envs.config_files import SHIPPED_CONFIG_DIR, set_dotted
from envs.scenario import (
    CONFIG_DIR_ENV,
    Scenario,
    ScenarioError,
    aircraft_source,
    apply_overrides,
    load_scenario,
    scenario_from_dict,
)

SCENARIO_PREFIX = "scenario."
AIRCRAFT_PREFIX = "aircraft."
GAME_PREFIXES = (SCENARIO_PREFIX, AIRCRAFT_PREFIX)
"""The ``--set`` keys that name a game rule rather than a hyperparameter or a run key."""
DIGEST_CHARS = 8


class GameError(ValueError):
    """A scenario or aircraft that cannot be resolved; one line naming the key or file."""


@dataclass(frozen=True)
class Game:
    """One run's scenario (with its overrides applied) and aircraft limits."""

    scenario: Scenario
    aircraft: AircraftLimits

    def as_config(self) -> dict[str, Any]:
        """What a run config stores (``config["game"]``): enough to rebuild the env."""
        return {"scenario": self.scenario.model_dump(mode="json"),
                "aircraft": self.aircraft.model_dump(mode="json")}

    def rules(self) -> dict[str, Any]:
        """Every value that decides a number, flattened to dotted keys."""
        return game_rules(self.as_config())

    def label(self) -> str:
        """The run directory's scenario component: the name, plus the digest of the rules
        that differ from the shipped scenario of that name (if there is one)."""
        shipped = shipped_game(self.scenario.name)
        if shipped is None:
            return self.scenario.name
        mine = self.rules()
        differ = rule_differences(shipped.rules(), mine)
        if not differ:
            return self.scenario.name
        changed = {key: mine.get(key) for key in differ}
        text = json.dumps(changed, sort_keys=True, separators=(",", ":"))
        return f"{self.scenario.name}-{hashlib.sha256(text.encode()).hexdigest()[:DIGEST_CHARS]}"


def split_overrides(overrides: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any],
                                                           dict[str, Any]]:
    """``(scenario, aircraft, rest)``: the ``scenario.`` and ``aircraft.`` keys without their
    prefix, and every other key as given."""
    scenario: dict[str, Any] = {}
    aircraft: dict[str, Any] = {}
    rest: dict[str, Any] = {}
    for key, value in overrides.items():
        if key.startswith(SCENARIO_PREFIX):
            scenario[key.removeprefix(SCENARIO_PREFIX)] = value
        elif key.startswith(AIRCRAFT_PREFIX):
            aircraft[key.removeprefix(AIRCRAFT_PREFIX)] = value
        else:
            rest[key] = value
    return scenario, aircraft, rest


def _one_line(error: Exception) -> str:
    return "; ".join(line.strip() for line in str(error).splitlines() if line.strip())


def resolve_game(scenario: str | os.PathLike[str] | Scenario,
                 overrides: Mapping[str, Any] | None = None) -> Game:
    """The scenario (a name, a path or a loaded one) and its aircraft, with ``scenario.*``
    and ``aircraft.*`` overrides applied (see :func:`with_overrides`)."""
    try:
        loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        limits = load_aircraft(aircraft_source(loaded.aircraft))
    except (ScenarioError, AircraftConfigError) as error:
        raise GameError(_one_line(error)) from None
    return with_overrides(Game(loaded, limits), overrides or {})


def with_overrides(game: Game, overrides: Mapping[str, Any]) -> Game:
    """``game`` with ``scenario.*`` and ``aircraft.*`` overrides, validated as strictly as
    the YAML (unknown keys name the allowed ones; a bad value names its field)."""
    scenario_keys, aircraft_keys, rest = split_overrides(overrides)
    if rest:
        raise GameError(f"--set {sorted(rest)[0]}: not a game rule (game rules start with "
                        f"'{SCENARIO_PREFIX}' or '{AIRCRAFT_PREFIX}')")
    scenario, limits = game.scenario, game.aircraft
    if scenario_keys:
        try:
            scenario = apply_overrides(scenario, scenario_keys)
        except ScenarioError as error:
            message = _one_line(error).replace("override '", "--set 'scenario.")
            raise GameError(f"--set {_assignments(SCENARIO_PREFIX, scenario_keys)}: "
                            f"{message}") from None
    if aircraft_keys:
        unknown = sorted({key.split(".")[0] for key in aircraft_keys}
                         - set(AircraftLimits.model_fields))
        if unknown:
            raise GameError(f"--set aircraft.{unknown[0]}: no such aircraft field; allowed: "
                            f"{', '.join(sorted(AircraftLimits.model_fields))}")
        try:
            data = set_dotted(limits.model_dump(), aircraft_keys, AircraftConfigError)
            limits = limits_from_dict(data, source=f"aircraft {limits.name!r} with --set")
        except AircraftConfigError as error:
            raise GameError(f"--set {_assignments(AIRCRAFT_PREFIX, aircraft_keys)}: "
                            f"{_one_line(error)}") from None
    return Game(scenario, limits)


def _assignments(prefix: str, keys: Mapping[str, Any]) -> str:
    return " ".join(f"{prefix}{key}={value!r}" for key, value in keys.items())


def game_from_config(game: Mapping[str, Any]) -> Game:
    """The :class:`Game` a run config stores (``config["game"]``)."""
    return Game(scenario_from_dict(game["scenario"], source="the run's game.scenario"),
                limits_from_dict(dict(game["aircraft"]), source="the run's game.aircraft"))


def shipped_game(name: str) -> Game | None:
    """The repository's own scenario ``name`` (whatever ``TZSG3D_CONFIG_DIR`` says), or None."""
    path = SHIPPED_CONFIG_DIR / "scenarios" / f"{name}.yaml"
    if not path.is_file():
        return None
    saved = os.environ.pop(CONFIG_DIR_ENV, None)
    try:
        return resolve_game(path)
    finally:
        if saved is not None:
            os.environ[CONFIG_DIR_ENV] = saved


_NOT_RULES: tuple[str, ...] = ("scenario.name", "scenario.description", "scenario.aircraft",
                               "scenario.weapon_zone.measured_kill_rates", "aircraft.name",
                               "aircraft.sources")


def game_rules(game: Mapping[str, Any]) -> dict[str, Any]:
    """The dotted-key values of a stored game that decide numbers (see the module doc).

    The game is read through its models first, so a rule added since a config was stored
    counts at its default (a run stored before lift and drag existed flew without them).
    """
    data = game_from_config(game).as_config()
    zone = data["scenario"]["weapon_zone"]
    active = dict(zone["variants"][zone["active"]])
    active.pop("note", None)
    data["scenario"]["weapon_zone"] = {"active": zone["active"], "zone": active}
    flat: dict[str, Any] = {}

    def walk(prefix: str, node: Any) -> None:
        if prefix in _NOT_RULES:
            return
        if isinstance(node, dict):
            for key, value in node.items():
                walk(f"{prefix}.{key}" if prefix else str(key), value)
        else:
            flat[prefix] = node

    walk("", data)
    return flat


def rule_differences(first: Mapping[str, Any], second: Mapping[str, Any]) -> list[str]:
    """The dotted rule keys whose values differ (or exist on one side only)."""
    return sorted(key for key in set(first) | set(second) if first.get(key) != second.get(key))
