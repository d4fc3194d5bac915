"""The one config loader: YAML 1.2 numbers with quoted strings kept as strings, one error
format, and a config directory that moves aircraft and scenarios together."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from benchmark.experiments.configs import ConfigError, load_profiles, parse_overrides
from envs.aircraft import AircraftConfigError, load_aircraft
from envs.config_files import CONFIG_DIR_ENV, SHIPPED_CONFIG_DIR, ConfigFileError, parse_yaml
from envs.scenario import ScenarioError, load_scenario


@pytest.mark.parametrize(("text", "expected"), [
    ("5e-4", 5e-4), ("1E3", 1000.0), ("-2.5e+3", -2500.0), ("1.0e-4", 1e-4), ("0.5", 0.5),
    ("2024", 2024), ("1_000", 1000), ("true", True),
    ('"2024"', "2024"), ('"5e-4"', "5e-4"), ("'0.5'", "0.5"), ('"nan"', "nan"), ("nan", "nan"),
    ("abc", "abc"),
])  # fmt: skip
def test_numbers_are_read_as_yaml_1_2_and_quoted_scalars_stay_strings(text: str,
                                                                      expected: object) -> None:
    value = parse_yaml(text)
    assert value == expected and type(value) is type(expected)


def test_a_quoted_value_in_a_config_or_on_the_command_line_stays_a_string(tmp_path: Path
                                                                           ) -> None:
    assert parse_overrides(['note="2024"', "lr=5e-4"]) == {"note": "2024", "lr": 5e-4}
    assert math.isnan(parse_yaml(".nan"))
    path = tmp_path / "profiles.yaml"
    path.write_text('mine:\n  description: "2024"\n  seeds: [0]\n  timesteps: 2e4\n')
    profile = load_profiles(path)["mine"]
    assert profile.description == "2024" and profile.timesteps == 20000


def test_every_kind_of_config_error_is_a_config_file_error() -> None:
    for error in (ConfigError, ScenarioError, AircraftConfigError):
        assert issubclass(error, ConfigFileError)


def test_the_config_directory_moves_aircraft_with_the_scenarios(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    copy = tmp_path / "configs"
    shutil.copytree(SHIPPED_CONFIG_DIR, copy)
    aircraft = copy / "aircraft" / "default.yaml"
    aircraft.write_text(aircraft.read_text().replace("nz_max: 9.0", "nz_max: 7.5", 1))
    monkeypatch.setenv(CONFIG_DIR_ENV, str(copy))
    assert load_aircraft("default").nz_max == 7.5
    assert load_scenario("fig9c").name == "fig9c"
    monkeypatch.delenv(CONFIG_DIR_ENV)
    assert load_aircraft("default").nz_max == 9.0


def test_errors_share_one_format_naming_file_field_and_allowed(tmp_path: Path) -> None:
    scenario = tmp_path / "bad.yaml"
    scenario.write_text((SHIPPED_CONFIG_DIR / "scenarios" / "fig9c.yaml").read_text()
                        .replace("base: _game_rules.yaml", "base: " + str(
                            SHIPPED_CONFIG_DIR / "scenarios" / "_game_rules.yaml"))
                        + "\nescape_rnage_m: 5\n")
    with pytest.raises(ScenarioError) as caught:
        load_scenario(scenario)
    message = str(caught.value)
    assert message.startswith(f"{scenario}: invalid Scenario (1 problem(s))")
    assert "field 'escape_rnage_m': unknown field; allowed here: " in message
    assert "escape_range_m" in message.split("allowed here: ")[1]
