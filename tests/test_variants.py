"""Experiments with variants (ablations.yaml): each variant a run group of its own, its
overrides applied under the command line's, and the training opponent's curriculum."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

import envs  # noqa: F401  (registers the ids)
from benchmark.experiments.configs import (
    ConfigError,
    RunConfig,
    load_experiment,
    load_hyperparams,
    load_profile,
    resolve_run,
)
from benchmark.experiments.planning import plan_runs
from benchmark.experiments.runs import game_arguments
from benchmark.experiments.training import OpponentCurriculum


def ablation_run(variant: str | None, algo: str = "dqn", **overrides: object) -> RunConfig:
    experiment = load_experiment("ablations")
    return resolve_run(experiment, algo, "fig9c", 0, "ablation", load_profile("ablation"),
                       load_hyperparams(), overrides, variant)


def test_every_variant_is_a_directory_of_its_own(tmp_path: Path) -> None:
    planned = plan_runs(["ablations"], "ablation", [0], tmp_path)
    roots = [run.paths.root for run in planned]
    assert len(roots) == len(set(roots))
    experiment = load_experiment("ablations")
    groups = {run.paths.root.relative_to(tmp_path).parts[0] for run in planned}
    assert groups == {f"ablations.{name}" for name in experiment.variants}
    her = {run.config.variant for run in planned if run.config.algo == "lstm_dqn_her"}
    assert her == {name for name, v in experiment.variants.items()
                   if v.algorithms is None or "lstm_dqn_her" in v.algorithms}


def test_filters_by_variant_and_algorithm(tmp_path: Path) -> None:
    planned = plan_runs(["ablations"], "ablation", [0, 1], tmp_path,
                        variants=["paper", "egocentric"], algorithms=["dqn"])
    assert sorted((r.config.variant, r.config.seed) for r in planned) == [
        ("egocentric", 0), ("egocentric", 1), ("paper", 0), ("paper", 1)]
    with pytest.raises(ConfigError, match="no experiment named has that variant"):
        plan_runs(["ablations"], "ablation", [0], tmp_path, variants=["nonesuch"])


def test_a_variant_trains_its_own_algorithms_beyond_the_experiments(tmp_path: Path) -> None:
    experiment = load_experiment("ablations")
    extra = {name: [a for a in v.algorithms if a not in experiment.algorithms]
             for name, v in experiment.variants.items() if v.algorithms}
    variant, algos = next((name, a) for name, a in extra.items() if a)
    planned = plan_runs(["ablations"], "ablation", [0], tmp_path, variants=[variant])
    assert {r.config.algo for r in planned} == set(experiment.variants[variant].algorithms)
    assert set(algos) <= set(experiment.trained_algorithms)
    others = plan_runs(["ablations"], "ablation", [0], tmp_path, algorithms=algos)
    assert {r.config.variant for r in others} == {name for name, a in extra.items()
                                                  if set(a) & set(algos)}


def test_the_paper_variant_plays_the_shipped_game() -> None:
    paper = ablation_run("paper")
    assert paper.scenario == "fig9c" and paper.group == "ablations.paper"
    assert paper.game["scenario"]["observation"]["kind"] == "paper"
    ego = ablation_run("egocentric")
    assert ego.scenario.startswith("fig9c-") and ego.scenario != paper.scenario
    assert ego.game["scenario"]["observation"]["kind"] == "egocentric"


def test_command_line_overrides_win_over_the_variant() -> None:
    assert ablation_run("gamma_099").hyperparams["gamma"] == 0.99
    assert ablation_run("gamma_099", gamma=0.5).hyperparams["gamma"] == 0.5
    with pytest.raises(ConfigError, match="unknown variant 'nonesuch'"):
        ablation_run("nonesuch")


def test_a_run_without_variant_stores_the_config_it_always_did() -> None:
    experiment = load_experiment("fig11")
    config = resolve_run(experiment, "dqn", "fig9c", 0, "quick", load_profile("quick"),
                         load_hyperparams(), reading="paper")
    stored = config.as_json()
    assert "variant" not in stored and "opponent_curriculum" not in stored
    assert "reading" not in stored and config.reading is None
    assert config.group == "fig11" and config.scenario == "fig9c"


def test_curriculum_is_checked() -> None:
    assert ablation_run("curriculum").opponent_curriculum[0] == (0, "expert_1")
    with pytest.raises(ConfigError, match="increasing"):
        ablation_run(None, opponent_curriculum=[[100, "random"], [0, "expert"]])
    with pytest.raises(ConfigError, match="unknown opponent"):
        ablation_run(None, opponent_curriculum=[[0, "ace"]])


def test_curriculum_swaps_the_training_opponent_at_its_steps() -> None:
    env = gym.make("TZSG3D-v0", scenario="fig9c", opponent="expert")
    curriculum = OpponentCurriculum([env], [(0, "random"), (10, "expert_2")])

    class Clock:
        num_timesteps = 0

    curriculum.model = Clock()  # type: ignore[assignment]
    seen = []
    for step in (0, 9, 10, 11):
        Clock.num_timesteps = step
        curriculum.on_step()
        seen.append(env.unwrapped.opponent.name)
    assert seen == ["random", "random", "expert_2", "expert_2"]


def test_mixture_weights_reach_every_training_mixture_and_are_checked() -> None:
    from benchmark.experiments.training import _training_env

    config = ablation_run(None, opponent="mixture", mixture_weights={"straight": 3},
                          opponent_curriculum=[[0, "random"], [10, "mixture"]])
    assert config.as_json()["mixture_weights"] == {"straight": 3}
    assert "mixture_weights" not in ablation_run(None).as_json()  # unset: not stored
    env = _training_env(config)
    assert env.unwrapped.opponent.bounds[0] == pytest.approx(0.3)  # straight: 3 of 10
    curriculum = OpponentCurriculum([env], config.opponent_curriculum, config.mixture_weights)

    class Clock:
        num_timesteps = 10

    curriculum.model = Clock()  # type: ignore[assignment]
    curriculum.on_step()
    assert env.unwrapped.opponent.bounds[0] == pytest.approx(0.3)
    with pytest.raises(ConfigError, match="unknown member 'ace'; allowed: straight, random"):
        ablation_run(None, opponent="mixture", mixture_weights={"ace": 2})
    with pytest.raises(ConfigError, match="mixture_weights: no training stage plays the mixture"):
        ablation_run(None, mixture_weights={"straight": 3})  # the expert throughout


def test_randomized_training_is_evaluated_from_the_fixed_posture() -> None:
    config = ablation_run("randomized")
    assert game_arguments(config)["scenario"].randomize.enabled
    fixed = game_arguments(config, fixed_posture=True)["scenario"]
    assert not fixed.randomize.enabled
    assert fixed.model_dump(exclude={"randomize"}) == game_arguments(config)[
        "scenario"].model_dump(exclude={"randomize"})


def test_an_experiment_with_variants_is_never_the_default() -> None:
    from benchmark.experiments.training import default_experiment

    assert default_experiment("fig9c") == "fig11"
    assert default_experiment("fig9a") == "fig10"


def test_bench_train_resolves_a_variant(tmp_path: Path) -> None:
    import argparse

    from benchmark.commands import train as train_command

    parser = argparse.ArgumentParser()
    train_command.add_arguments(parser)
    args = parser.parse_args(["dqn", "--experiment", "ablations", "--variant", "per_hit",
                              "--profile", "ablation", "--runs", str(tmp_path)])
    config, paths = train_command.resolve_from_args(args)
    assert config.variant == "per_hit"
    assert config.game["scenario"]["reward"]["env_reading"] == "per_hit"
    assert paths.root.relative_to(tmp_path).parts[0] == "ablations.per_hit"
    bad = parser.parse_args(["dqn", "--experiment", "ablations", "--variant", "nonesuch"])
    with pytest.raises(ConfigError, match="unknown variant"):
        train_command.resolve_from_args(bad)


def test_posture_curriculum_is_checked_against_the_scenario() -> None:
    stages = [[0, {"red.position_xyz_m": [0.0, 0.0, -6000.0]}], [100, {}]]
    assert ablation_run(None, posture_curriculum=stages).posture_curriculum[0][0] == 0
    with pytest.raises(ConfigError, match="posture_curriculum: .*no field 'rde'"):
        ablation_run(None, posture_curriculum=[[0, {"rde.heading_deg": 0.0}]])
    with pytest.raises(ConfigError, match="increasing"):
        ablation_run(None, posture_curriculum=[[10, {}], [5, {}]])


def test_posture_stages_start_rounds_from_each_stage_in_turn() -> None:
    from benchmark.experiments.training import PostureStages

    env = PostureStages(
        gym.make("TZSG3D-v0", scenario="fig9c", opponent="straight"),
        [(0, {"red.position_xyz_m": [0.0, 0.0, -6000.0],
              "blue.position_xyz_m": [800.0, 0.0, -6000.0], "blue.heading_deg": 0.0}),
         (3, {})])
    starts = []
    for _ in range(3):
        env.reset(seed=0)
        starts.append(env.unwrapped.core.state[0].copy())
        for _ in range(2):
            env.step(0)
    tail, _, base = starts
    assert tail[1, 0] - tail[0, 0] == pytest.approx(800.0)  # blue 800 m ahead of red
    assert env.unwrapped.scenario.name == "fig9c"
    assert base[1, 0] == pytest.approx(-1997.48) and base[0, 2] == pytest.approx(7000.19)


def test_posture_stages_count_the_runs_decisions_with_several_envs() -> None:
    """With n_envs rounds stepped together, a stage starts at the run's decision count:
    each step of one env is n_envs decisions of the run."""
    from benchmark.experiments.training import PostureStages

    env = PostureStages(gym.make("TZSG3D-v0", scenario="fig9c", opponent="straight"),
                        [(0, {"blue.heading_deg": 0.0}), (4, {})], n_envs=2)
    env.reset(seed=0)
    assert env.unwrapped.scenario.blue.heading_deg == 0.0
    env.step(0)
    assert env.scenario_at(env.decisions).blue.heading_deg == 0.0  # 2 decisions: stage 1
    env.step(0)
    assert env.scenario_at(env.decisions).blue.heading_deg == 180.0  # 4: the scenario


def test_compared_with_names_variants() -> None:
    import yaml

    from benchmark.experiments.configs import Experiment
    from envs.config_files import SHIPPED_CONFIG_DIR

    data = yaml.safe_load((SHIPPED_CONFIG_DIR / "experiments" / "ablations.yaml").read_text())
    data["variants"]["egocentric"]["compared_with"] = ["nonesuch"]
    with pytest.raises(ValueError, match=r"egocentric.compared_with: unknown variants"):
        Experiment.model_validate(data)


@pytest.mark.parametrize("field", ["keep_agents", "growth_of"])
def test_the_variants_a_report_names_must_exist(field: str) -> None:
    import yaml

    from benchmark.experiments.configs import Experiment
    from envs.config_files import SHIPPED_CONFIG_DIR

    data = yaml.safe_load((SHIPPED_CONFIG_DIR / "experiments" / "ablations.yaml").read_text())
    data[field] = ["paper", "nonesuch"]
    with pytest.raises(ValueError, match=rf"{field}\n.*unknown variants \['nonesuch'\]"):
        Experiment.model_validate(data)
