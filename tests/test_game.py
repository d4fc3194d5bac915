"""A run's identity is its game: every rule of its scenario and its aircraft's limits are in
its config, and a rule that differs from the shipped scenario names a run directory of its
own, however it was flipped (``--set``, a copied config directory, a scenario path)."""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path

import pytest

from benchmark.commands.train import resolve_from_args
from benchmark.experiments.configs import (
    ConfigError,
    RunConfig,
    load_experiment,
    load_hyperparams,
    load_profile,
)
from benchmark.experiments.configs import resolve_run as _resolve_run
from benchmark.experiments.game import (
    GameError,
    game_from_config,
    resolve_game,
    shipped_game,
)
from benchmark.experiments.runs import RunPaths, make_env, write_json_atomic
from benchmark.experiments.training import check_stored_config
from envs.scenario import CONFIG_DIR_ENV

REPO = Path(__file__).resolve().parents[1]
LITERAL = {"scenario.weapon_zone.active": "literal"}


def resolve_run(scenario: str = "fig9c", overrides: dict | None = None) -> RunConfig:
    experiment = load_experiment("fig11")
    return _resolve_run(experiment, "dqn", scenario, 0, "smoke", load_profile("smoke"),
                        load_hyperparams(), overrides, reading="paper")


def _copied_configs(tmp_path: Path, edit: tuple[str, str] | None = None) -> Path:
    copy = tmp_path / "configs"
    shutil.copytree(REPO / "paper_configs", copy)
    if edit is not None:
        rules = copy / "scenarios" / "_game_rules.yaml"
        text = rules.read_text()
        assert edit[0] in text
        rules.write_text(text.replace(edit[0], edit[1], 1))
    return copy


def test_the_shipped_rules_keep_the_scenario_name() -> None:
    for name in ("fig9a", "fig9b", "fig9c"):
        assert resolve_game(name).label() == name
    assert resolve_run().scenario == "fig9c"


def test_a_flipped_rule_is_named_by_a_digest_of_what_differs() -> None:
    literal = resolve_game("fig9c", LITERAL).label()
    assert re.fullmatch(r"fig9c-[0-9a-f]{8}", literal)
    assert resolve_game("fig9c", LITERAL).label() == literal  # deterministic
    assert resolve_game("fig9c", {"aircraft.nz_max": 7.0}).label() not in (literal, "fig9c")
    # the same difference from another posture is another run
    assert resolve_game("fig9a", LITERAL).label().startswith("fig9a-")
    # setting a rule to its shipped value changes nothing
    assert resolve_game("fig9c", {"scenario.weapon_zone.active": "calibrated"}).label() == "fig9c"


def test_fields_that_decide_no_number_leave_the_identity_alone() -> None:
    assert resolve_game("fig9c", {"scenario.description": "mine"}).label() == "fig9c"
    game = resolve_game("fig9c")
    variants = game.scenario.weapon_zone.model_dump()["variants"]
    variants["literal"]["cone_deg"] = 30.0  # a variant not in force
    changed = resolve_game("fig9c", {"scenario.weapon_zone.variants": variants})
    assert changed.label() == "fig9c"
    variants["calibrated"]["cone_deg"] = 30.0  # the variant in force
    assert resolve_game("fig9c", {"scenario.weapon_zone.variants": variants}).label() != "fig9c"


def test_a_copied_config_dir_flip_gives_the_same_run_as_set(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    literal = resolve_run(overrides=LITERAL)
    copy = _copied_configs(tmp_path, ("active: calibrated", "active: literal"))
    monkeypatch.setenv(CONFIG_DIR_ENV, str(copy))
    flipped = resolve_run()
    assert flipped.scenario == literal.scenario != "fig9c"
    assert flipped.game is not None
    assert flipped.game["scenario"]["weapon_zone"]["active"] == "literal"
    assert shipped_game("fig9c").scenario.weapon_zone.active == "calibrated"  # type: ignore[union-attr]


def test_a_scenario_path_works_where_a_name_does(tmp_path: Path) -> None:
    source = REPO / "paper_configs" / "scenarios"
    mine = tmp_path / "my" / "dir"
    mine.mkdir(parents=True)
    for name in ("fig9c.yaml", "_game_rules.yaml"):
        shutil.copy(source / name, mine / name)
    args = argparse.Namespace(algo="dqn", scenario=str(mine / "fig9c.yaml"), seed=0,
                              profile="smoke", experiment=None, overrides=[], params=None,
                              runs=tmp_path / "runs", reading="paper")
    config, paths = resolve_from_args(args)
    assert paths.root == tmp_path / "runs" / "fig11" / "dqn" / "fig9c" / "seed_0"
    assert config == resolve_run()  # the same rules: the same run
    rules = mine / "_game_rules.yaml"
    rules.write_text(rules.read_text().replace("active: calibrated", "active: literal", 1))
    config, paths = resolve_from_args(args)
    assert paths.root.parent.name == resolve_run(overrides=LITERAL).scenario


def test_the_env_is_built_from_the_stored_rules_not_the_name() -> None:
    config = resolve_run(overrides={**LITERAL, "aircraft.nz_max": 7.0})
    env = make_env(config)
    try:
        core = env.unwrapped.core
        assert env.unwrapped.scenario.weapon_zone.active == "literal"
        assert core.limits.nz_max == 7.0
    finally:
        env.close()
    assert config.game is not None
    game = game_from_config(config.game)
    assert game.label() == config.scenario


def test_bad_game_rules_are_one_line_errors_naming_key_and_allowed_values() -> None:
    cases = {
        "scenario.weapon_zone.active": ("nope", r"'nope' is not a variant; allowed: "
                                                r"\['calibrated', 'literal'\]"),
        "scenario.weapon_zone.bogus": (1, r"field 'weapon_zone\.bogus': unknown field"),
        "scenario.no_section.x": (1, r"no field 'no_section'; allowed: \[.*'weapon_zone'"),
        "aircraft.nz_max": ("abc", r"aircraft\.nz_max='abc'.*field 'nz_max'"),
        "aircraft.wings": (2, r"--set aircraft\.wings: no such aircraft field; allowed: .*nz_max"),
    }
    for key, (value, pattern) in cases.items():
        with pytest.raises(ConfigError, match=pattern) as caught:
            resolve_run(overrides={key: value})
        assert "\n" not in str(caught.value), key
    with pytest.raises(GameError, match="not a game rule"):
        resolve_game("fig9c", {"timesteps": 5})


def test_a_stored_run_under_other_rules_is_never_counted_as_finished(tmp_path: Path) -> None:
    config = resolve_run()
    paths = RunPaths.of_config(tmp_path, config)
    paths.root.mkdir(parents=True)
    stored = resolve_run(overrides=LITERAL)
    write_json_atomic(paths.config, {**stored.as_json(), "scenario": config.scenario})
    write_json_atomic(paths.train_done, {})
    with pytest.raises(ConfigError, match=r"differs in: game\.scenario\.weapon_zone\.active"):
        check_stored_config(config, paths)
    old = {key: value for key, value in config.as_json().items() if key != "game"}
    write_json_atomic(paths.config, old)  # stored before the rules were recorded
    with pytest.raises(ConfigError, match="stored without its game rules"):
        check_stored_config(config, paths)
    write_json_atomic(paths.config, config.as_json())
    check_stored_config(config, paths)
