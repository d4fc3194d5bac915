"""Readings of the game (paper_configs/readings.yaml): the default one is the ablated one,
each of its keys is marked as an interpretation, the paper-literal one is the shipped
configs, and a report shows one reading's runs with every reading's win rates beside them."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import pandas as pd
import pytest

from benchmark.commands.tune import resolve_tuning
from benchmark.experiments.configs import (
    ConfigError,
    RunConfig,
    config_dir,
    load_experiment,
    load_hyperparams,
    load_profile,
    load_readings,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run
from benchmark.experiments.planning import plan_runs
from benchmark.experiments.runs import RunPaths, write_json_atomic
from benchmark.experiments.training import train_run
from benchmark.reporting.readings import readings_section, report_reading, stored_readings
from benchmark.reporting.results import load_results
from benchmark.tuning.study import Tuning

REPO = Path(__file__).resolve().parents[1]
BUDGET = {"profile", "timesteps", "checkpoint_every", "evaluation", "experiment", "variant",
          "reading", "opponent"}


def figure_run(algo: str, reading: str | None = None, profile: str = "medium",
               **overrides: object) -> RunConfig:
    return resolve_run(load_experiment("fig11"), algo, "fig9c", 0, profile,
                       load_profile(profile), load_hyperparams(), overrides, reading=reading)


def ablation_run(algo: str, variant: str) -> RunConfig:
    return resolve_run(load_experiment("ablations"), algo, "fig9c", 0, "ablation",
                       load_profile("ablation"), load_hyperparams(), None, variant)


def test_the_figures_default_to_the_ablations_reading_and_ablations_to_the_paper() -> None:
    assert load_experiment("fig10").reading == load_experiment("fig11").reading == "default"
    assert load_experiment("ablations").reading == "paper"
    readings = load_readings()
    assert readings["paper"].set == {} and readings["paper"].algorithms == {}


@pytest.mark.parametrize("profile", ["medium", "large"])
@pytest.mark.parametrize(("algo", "variant"), [
    ("dqn", "combined_postures_easy_first_n8_energy"),
    ("ddqn", "combined_postures_easy_first_n8_energy"),
    ("dueling_dqn", "combined_postures_easy_first_n8_energy"),
    ("lstm_dqn", "combined_postures_easy_first_n8_seq20_energy"),
    ("lstm_dqn_her", "combined_postures_easy_first_n8_seq20_energy"),
])
def test_the_default_reading_is_the_ablated_one(algo: str, variant: str, profile: str) -> None:
    """Everything but the budget equals the ablation row it cites, epsilon's decay over the
    first 15,000 decisions included (Table 3's 0.3 of `medium`'s 50,000; capped at `large`'s
    300,000, where the runs are then the rows' own training: the same config but for the
    evaluation)."""
    ours = figure_run(algo, profile=profile).as_json()
    ablated = ablation_run(algo, variant).as_json()
    assert ours["game"] == ablated["game"] and ours["scenario"] == ablated["scenario"]
    for key in set(ours) | set(ablated):
        if key not in BUDGET and key not in ("hyperparams", "keep_checkpoints"):
            assert ours.get(key) == ablated.get(key), key
    ours_h = {k: v for k, v in ours["hyperparams"].items() if k != "exploration_fraction"}
    ablated_h = {k: v for k, v in ablated["hyperparams"].items() if k != "exploration_fraction"}
    assert ours_h == ablated_h
    decay = ours["hyperparams"]["exploration_fraction"] * ours["timesteps"]
    assert decay == pytest.approx(
        ablated["hyperparams"]["exploration_fraction"] * ablated["timesteps"])
    if profile == "large":
        assert ours["hyperparams"] == ablated["hyperparams"]
        assert ours["timesteps"] == ablated["timesteps"] == 300000


def test_every_key_of_the_default_reading_is_marked_as_an_interpretation() -> None:
    """Each key the default reading changes has an INTERPRETATION comment naming a row of
    reports/ablations.md above it (in its own comment block)."""
    text = (config_dir() / "readings.yaml").read_text(encoding="utf-8")
    body = text[text.index("\ndefault:"):]
    rows = set(re.findall(r"^\| (\w+) \|", (REPO / "reports" / "ablations.md")
                          .read_text(encoding="utf-8"), flags=re.M))
    reading = load_readings()["default"]
    keys = [*reading.set, *reading.algorithms]
    for key in keys:
        match = re.search(rf"^ {{4}}{re.escape(key)}:", body, flags=re.M)
        assert match, key
        comment = body[:match.start()].rsplit("\n\n", 1)[-1]
        block = comment[comment.rfind("INTERPRETATION"):]
        assert "INTERPRETATION" in comment, key
        named = set(re.findall(r"`(\w+)`", block)) | {
            f"combined_postures_easy_first_n8{tail}" for tail in re.findall(r"`(_\w+)`", block)}
        assert named & rows, (key, named)


def test_the_paper_reading_is_the_shipped_game_and_command_lines_win() -> None:
    paper = figure_run("lstm_dqn_her", reading="paper")
    assert paper.scenario == "fig9c" and paper.reading is None and paper.n_envs is None
    assert paper.hyperparams["sequence_length"] == 100
    default = figure_run("lstm_dqn_her")
    assert default.reading == "default" and default.scenario.startswith("fig9c-")
    assert default.hyperparams["sequence_length"] == 20 and default.n_envs == 8
    assert default.game["scenario"]["observation"]["kind"] == "egocentric"
    assert "sequence_length" not in figure_run("dqn").hyperparams
    assert figure_run("lstm_dqn", gamma=0.5, n_envs=4).hyperparams["gamma"] == 0.5
    with pytest.raises(ConfigError, match=r"reading 'nonesuch': unknown; allowed: paper, default"):
        figure_run("dqn", reading="nonesuch")


def test_the_profile_sets_the_checkpoint_spacing() -> None:
    assert figure_run("dqn").checkpoint_every == 5000
    assert figure_run("dqn", profile="quick").checkpoint_every == 1000


def test_a_reading_never_sets_the_budget(tmp_path: Path) -> None:
    path = tmp_path / "readings.yaml"
    path.write_text("paper: {set: {}}\nlong: {set: {timesteps: 5}}\n")
    with pytest.raises(ConfigError, match=r"(?s)readings.yaml: reading 'long'.*field 'set'"
                                          r".*timesteps.*never sets the budget"):
        load_readings(path)
    path.write_text("paper: {set: {gamma: 0.5}}\n")
    with pytest.raises(ConfigError, match=r"reading 'paper' must be present and set nothing"):
        load_readings(path)


def _finish(run: RunPaths, wins: int) -> None:
    """A finished run of one checkpoint that won ``wins`` of 100 rounds against `expert`."""
    run.root.mkdir(parents=True)
    for marker in (run.train_done, run.eval_done):
        write_json_atomic(marker, {})
    write_json_atomic(run.evaluation(1000), {
        "timesteps": 1000, "episodes": 3, "rounds": 100,
        "opponents": {"expert": {"wins": wins, "losses": 100 - wins, "draws": 0}}})


def test_a_report_reads_one_reading_under_its_postures_names(tmp_path: Path) -> None:
    default = plan_runs(["fig11"], "medium", [0], tmp_path, algorithms=["dqn"])
    paper = plan_runs(["fig11"], "medium", [0], tmp_path, algorithms=["dqn"], reading="paper")
    assert default[0].paths.root != paper[0].paths.root
    for planned, wins in ((default, 40), (paper, 0)):
        _finish(planned[0].paths, wins)
        planned[0].paths.config.write_text(json.dumps(planned[0].config.as_json()))
    everything = load_results(tmp_path)
    assert stored_readings(everything) == ["default", "paper"]
    assert report_reading(everything) == "default"
    ours = load_results(tmp_path, reading="default")
    assert list(ours.runs["scenario"]) == ["fig9c"] and list(ours.runs["reading"]) == ["default"]
    assert list(ours.evaluations["wins"]) == [40]
    assert list(load_results(tmp_path, reading="paper").evaluations["wins"]) == [0]
    # a rule flipped on top of the reading stays a row of its own
    flipped = plan_runs(["fig11"], "medium", [0], tmp_path, {"scenario.weapon_zone.active":
                                                              "literal"}, algorithms=["dqn"])
    _finish(flipped[0].paths, 7)
    flipped[0].paths.config.write_text(json.dumps(flipped[0].config.as_json()))
    labels = set(load_results(tmp_path, reading="default").runs["scenario"])
    assert labels == {"fig9c", flipped[0].config.scenario} and len(labels) == 2
    # an ablation run (another experiment) is not a figure's row
    ablation = plan_runs(["ablations"], "ablation", [0], tmp_path, variants=["paper"],
                         algorithms=["dqn"])[0]
    _finish(ablation.paths, 3)
    ablation.paths.config.write_text(json.dumps(ablation.config.as_json()))
    section = "\n".join(readings_section([tmp_path], everything, "default", tmp_path / "t"))
    assert "ablations" not in section
    assert "| experiment | scenario | algo | opponent | win % (default) | seeds (default) | " \
           "win % (paper) | seeds (paper) |" in section
    assert "| fig11 | fig9c | DQN | expert | 40 | 1 | 0 | 1 |" in section
    assert set(pd.read_csv(tmp_path / "t" / "readings.csv")["reading"]) == {"default", "paper"}
    # a root holding the paper reading's runs alone is reported under it
    only = tmp_path / "only"
    run = RunPaths(only.joinpath(*paper[0].paths.root.parts[-4:]))
    _finish(run, 0)
    run.config.write_text(json.dumps(paper[0].config.as_json()))
    assert report_reading(load_results(only)) == "paper"


def test_an_experiment_names_a_known_reading(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text((config_dir() / "experiments" / "fig11.yaml").read_text()
                    .replace("reading: default", "reading: nope"))
    with pytest.raises(ConfigError, match=r"(?s)mine.yaml.*field 'reading': unknown reading"
                                          r".*'nope'; allowed: paper, default"):
        load_experiment(path)


TINY = {"timesteps": 1200, "checkpoint_every": 400, "learning_starts": 300, "batch_size": 16,
        "evaluation.rounds": 4, "evaluation.opponents": ["straight", "random"]}
NETWORKS = {"dqn": {"policy_kwargs.net_arch": [16]},
            "lstm_dqn_her": {"lstm_hidden_size": 16, "fc_before": [16], "fc_after": [16]}}


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["dqn", "lstm_dqn_her"])
def test_a_seed_fixes_a_default_reading_run(algo: str, tmp_path: Path) -> None:
    """8 rounds at once, randomized postures, both curricula and the recurrent update of
    the default reading: the same seed gives the same episodes and evaluations."""
    config = figure_run(algo, profile="smoke", **TINY, **NETWORKS[algo],
                        opponent_curriculum=[[0, "straight"], [400, "random"]],
                        posture_curriculum=[[0, {"red.heading_deg": 90.0}], [600, {}]])
    assert config.n_envs == 8 and config.reading == "default"
    runs = []
    for name in ("a", "b"):
        paths = RunPaths(tmp_path / name)
        train_run(config, paths)
        evaluate_run(paths)
        runs.append(paths)
    first, second = (p.episodes_csv.read_text() for p in runs)
    assert first == second and first.count("\n") > 8
    scores = [[e["opponents"] for e in p.evaluations()] for p in runs]
    assert len(scores[0]) == 3 and scores[0] == scores[1]


def test_a_study_trains_under_its_experiments_reading_unless_told(tmp_path: Path) -> None:
    def tuning(reading: str | None) -> Tuning:
        args = argparse.Namespace(algo="dqn", scenario="fig9c", experiment=None,
                                  profile="smoke", seeds=[0], overrides=[], search_space=None,
                                  objective="win_rate", runs=tmp_path, reading=reading)
        return resolve_tuning(args, "s")

    assert tuning(None).study_attrs()["reading"] == "default"
    assert tuning("paper").study_attrs()["reading"] == "paper"
