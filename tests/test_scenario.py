"""Scenario files: the paper's postures, and clear errors for every kind of bad file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from envs.geometry import range_m
from envs.scenario import (
    CONFIG_DIR_ENV,
    ScenarioError,
    apply_overrides,
    list_scenarios,
    load_scenario,
    scenario_data,
    scenarios_dir,
)


def test_paper_scenarios_are_listed() -> None:
    names = set(list_scenarios())
    assert {"fig9a", "fig9b", "fig9c"} <= names
    assert not any(name.startswith("_") for name in names)  # shared bases are not scenarios


def test_postures_share_one_set_of_rules() -> None:
    a, b, c = (load_scenario(name) for name in ("fig9a", "fig9b", "fig9c"))
    for rules in ("timing", "weapon_zone", "sensors", "reward", "observation", "escape_range_m"):
        assert getattr(a, rules) == getattr(b, rules) == getattr(c, rules), rules


def test_a_file_extends_its_base(tmp_path: Path) -> None:
    rules = scenarios_dir() / "_game_rules.yaml"
    (tmp_path / "mine.yaml").write_text(
        f"base: {rules}\n"
        "name: mine\n"
        "weapon_zone: {active: literal}\n"
        + yaml.safe_dump(
            {"red": scenario_data("fig9a")["red"], "blue": scenario_data("fig9a")["blue"]}
        )
    )
    mine = load_scenario(tmp_path / "mine.yaml")
    assert mine.weapon_zone.active == "literal"
    assert mine.weapon_zone.variants == load_scenario("fig9a").weapon_zone.variants


def test_bad_bases_are_named(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("base: missing.yaml\n")
    with pytest.raises(ScenarioError, match=r"field 'base': file .*missing.yaml not found"):
        load_scenario(tmp_path / "a.yaml")
    (tmp_path / "a.yaml").write_text("base: b.yaml\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(ScenarioError, match="already in the chain"):
        load_scenario(tmp_path / "a.yaml")


@pytest.mark.parametrize(
    ("name", "red_heading", "blue_heading", "red_altitude", "blue_altitude"),
    [
        ("fig9a", 0.0, 270.0, 6000.19, 7000.19),
        ("fig9b", 270.0, 0.0, 7000.19, 6000.19),
        ("fig9c", 0.0, 180.0, 7000.19, 6000.19),
    ],
)
def test_initial_postures_follow_tables_4_and_5(
    name: str, red_heading: float, blue_heading: float, red_altitude: float, blue_altitude: float
) -> None:
    scenario = load_scenario(name)
    red, blue = scenario.initial_states()
    assert red[2] == pytest.approx(red_altitude) and blue[2] == pytest.approx(blue_altitude)
    assert red[5] == pytest.approx(math.radians(red_heading))
    assert blue[5] == pytest.approx(math.radians(blue_heading))
    assert red[3] == blue[3] == 350.0 and red[4] == blue[4] == 0.0
    assert range_m(red, blue) == pytest.approx(2233.8, abs=0.5)
    assert scenario.initial_health().tolist() == [3, 3]
    assert scenario.timing.physics_steps_per_decision == 100
    assert scenario.timing.max_time_s == 300.0


def test_fig9b_swaps_the_positions_of_fig9a() -> None:
    a, b = load_scenario("fig9a").initial_states(), load_scenario("fig9b").initial_states()
    np.testing.assert_array_equal(a[0, :3], b[1, :3])
    np.testing.assert_array_equal(a[1, :3], b[0, :3])


def test_literal_weapon_zone_is_eq_11() -> None:
    zone = load_scenario("fig9a").weapon_zone.variants["literal"]
    assert (zone.range_m, zone.cone_deg) == (1000.0, 2.0)


def test_load_by_path_equals_load_by_name() -> None:
    assert load_scenario(scenarios_dir() / "fig9c.yaml") == load_scenario("fig9c")


def write_variant(tmp_path: Path, edit: dict[str, object]) -> Path:
    """fig9a with the dotted ``edit`` applied to the raw YAML, saved under tmp_path."""
    data = scenario_data("fig9a")
    for dotted, value in edit.items():
        *parents, leaf = dotted.split(".")
        node = data
        for part in parents:
            node = node[part]
        node[leaf] = value
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("edit", "field", "expected"),
    [
        ({"red.colour": "red"}, "red.colour", "unknown field"),
        ({"red.speed_mps": "fast"}, "red.speed_mps", "valid number"),
        ({"weapon_zone.active": "laser"}, "weapon_zone.active", "['calibrated', 'literal']"),
        ({"reward.speed_ratio": "inverse"}, "reward.speed_ratio", "'literal'"),
        ({"reward.near.angle": 0.9}, "reward.near", "must equal 1"),
        ({"timing.physics_dt_s": 0.03}, "timing", "whole multiple"),
        ({"sensors.frames.interval_s": [0.2, 0.1]}, "sensors.frames.interval_s", "low <= high"),
        ({"red.health": 0}, "red.health", "greater than or equal to 1"),
    ],
)  # fmt: skip
def test_bad_fields_name_file_field_and_expectation(
    tmp_path: Path, edit: dict[str, object], field: str, expected: str
) -> None:
    path = write_variant(tmp_path, edit)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    message = str(caught.value)
    assert str(path) in message
    assert f"'{field}'" in message
    assert expected in message


def test_missing_field_is_named(tmp_path: Path) -> None:
    data = scenario_data("fig9a")
    del data["escape_range_m"]
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match=r"field 'escape_range_m': required field is missing"):
        load_scenario(path)


def test_missing_file_and_unknown_name(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="scenario file not found") as caught:
        load_scenario(tmp_path / "nowhere.yaml")
    assert "nowhere.yaml" in str(caught.value)
    with pytest.raises(ScenarioError, match=r"no scenario named 'fig99'.*fig9a"):
        load_scenario("fig99")


def test_broken_yaml_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match="not valid YAML") as caught:
        load_scenario(path)
    assert str(path) in str(caught.value)
    path.write_text("- just\n- a list\n")
    with pytest.raises(ScenarioError, match="must be a mapping"):
        load_scenario(path)


def test_config_dir_override(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "scenarios").mkdir()
    data = {**scenario_data("fig9b"), "name": "mine"}
    (tmp_path / "scenarios" / "mine.yaml").write_text(yaml.safe_dump(data))
    monkeypatch.setenv(CONFIG_DIR_ENV, str(tmp_path))
    assert list_scenarios() == ["mine"]
    assert load_scenario("mine").name == "mine"


def test_overrides_are_validated() -> None:
    scenario = apply_overrides(load_scenario("fig9a"), {"weapon_zone.active": "literal"})
    assert scenario.weapon_zone.zone.cone_deg == 2.0
    with pytest.raises(ScenarioError, match="allowed"):
        apply_overrides(scenario, {"weapon_zone.active": "laser"})
    with pytest.raises(ScenarioError, match="no field 'sensor'"):
        apply_overrides(scenario, {"sensor.noise.enabled": True})
