"""Kept agents: export a checkpoint, load it in one call, play it for either side.

The runs are real and tiny (300 decisions, 8-16 unit networks): a DQN run and an
LSTM-DQN-HER run (recurrent, goal-conditioned, minimax head), trained by ``train_run``
from resolved configs into a temporary runs root.
"""

from __future__ import annotations

import json
import shutil
from copy import deepcopy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch as th

from benchmark.cli import main
from benchmark.experiments.configs import (
    PAPER_READING,
    Experiment,
    load_experiment,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run, play_rounds
from benchmark.experiments.runs import RunPaths, load_model, make_vector_env, read_json
from benchmark.experiments.training import train_run
from benchmark.matches.agents import (
    AGENT_FILES,
    Agent,
    AgentError,
    export_agent,
    load_agent,
)
from benchmark.matches.play import play_match
from benchmark.reporting.kept_agents import keep_agents
from benchmark.reporting.results import load_results
from envs.config_files import SHIPPED_CONFIG_DIR
from envs.experts import ExpertOpponent, Opponent
from envs.layout import BLUE, N_ACTIONS, RED
from envs.outcomes import BLUE_WIN, DRAW, RED_WIN
from envs.parallel_env import DogfightParallelEnv
from envs.scenario import apply_overrides, load_scenario

STEPS = 300
TINY = [f"timesteps={STEPS}", "checkpoint_every=150", "learning_starts=100", "batch_size=8",
        "buffer_size=5000", "evaluation.rounds=2"]
NETWORKS = {
    "dqn": ["policy_kwargs.net_arch=[16]"],
    "lstm_dqn_her": ["lstm_hidden_size=8", "fc_before=[8]", "fc_after=[8]",
                     "sequence_length=10", "train_freq=50"],
}
ALGOS = tuple(NETWORKS)


def _train(root: Path, algo: str) -> RunPaths:
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    config = resolve_run(experiment, algo, "fig9c", 0, "smoke", load_profile("smoke"),
                         load_hyperparams(), parse_overrides([*TINY, *NETWORKS[algo]]),
                         reading="paper")
    paths = RunPaths.of_config(root, config)
    train_run(config, paths)
    return paths


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, RunPaths]:
    root = tmp_path_factory.mktemp("runs")
    made = {algo: _train(root, algo) for algo in ALGOS}
    evaluate_run(made["dqn"], ["straight"], rounds=2)  # so the export carries a summary
    return made


@pytest.fixture(scope="module")
def kept(runs: dict[str, RunPaths], tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("agents")
    return {algo: export_agent(run, STEPS, out / algo) for algo, run in runs.items()}


def test_export_writes_a_self_contained_directory(runs: dict[str, RunPaths],
                                                  kept: dict[str, Path]) -> None:
    for algo, directory in kept.items():
        run = runs[algo]
        assert sorted(p.name for p in directory.iterdir()) == sorted(AGENT_FILES)
        assert (directory / "model.zip").read_bytes() == run.checkpoint(STEPS).read_bytes()
        assert read_json(directory / "config.json") == read_json(run.config)
        info = read_json(directory / "agent.json")
        config = run.load_config()
        assert (info["algo"], info["experiment"], info["scenario"], info["seed"],
                info["timesteps"]) == (algo, "fig11", config.scenario, 0, STEPS)
        assert info["episodes"] == read_json(run.checkpoint_meta(STEPS))["episodes"]
    assert read_json(kept["dqn"] / "agent.json")["evaluation"] == read_json(
        runs["dqn"].evaluation(STEPS))
    assert read_json(kept["lstm_dqn_her"] / "agent.json")["evaluation"] is None
    with pytest.raises(AgentError, match="no checkpoint at 999 steps.*150, 300"):
        export_agent(runs["dqn"], 999, kept["dqn"].parent / "none")


@pytest.mark.parametrize("algo", ALGOS)
def test_loaded_agent_acts_as_the_checkpoint(algo: str, runs: dict[str, RunPaths],
                                             kept: dict[str, Path]) -> None:
    agent = load_agent(kept[algo])
    same = load_agent(kept[algo] / "model.zip")  # the model file names its directory too
    assert isinstance(agent, Agent) and same.path == agent.path
    assert agent.config == runs[algo].load_config() and agent.algo == algo
    original = load_model(runs[algo], runs[algo].checkpoint(STEPS))
    assert type(agent.model) is type(original)
    assert str(agent.model.device) == "cpu"
    assert agent.recurrent == (algo == "lstm_dqn_her")
    assert agent.goal_conditioned == (algo == "lstm_dqn_her")

    # the same greedy actions (and hidden states) on the run's own observations
    env = make_vector_env(agent.config, 6, "pursuit")
    observation, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    mine = theirs = None
    start = np.ones(6, dtype=bool)
    for _ in range(25):
        actions, mine = agent.predict(observation, mine, start)
        if agent.recurrent:
            expected, theirs = original.predict(observation, state=theirs, episode_start=start,
                                                deterministic=True)
            np.testing.assert_array_equal(mine[0], theirs[0])
        else:
            expected, _ = original.predict(observation, deterministic=True)
            assert mine is None
        np.testing.assert_array_equal(actions, expected)
        assert ((actions >= 0) & (actions < N_ACTIONS)).all()
        start = np.zeros(6, dtype=bool)
        observation, *_ = env.step(rng.integers(N_ACTIONS, size=6))  # visit other states
    env.close()


def _record_inputs(agent: Agent, monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    """Every model input ``agent`` predicts from, from now on (the model still answers).

    A barely trained network picks one action almost everywhere, so equal actions alone
    would not show that an opponent feeds its model the right side's view and goal."""
    seen: list[dict[str, Any]] = []
    predict = agent.model.predict

    def recording(observation: Any, **kwargs: Any) -> Any:
        seen.append({"observation": deepcopy(observation), **deepcopy(kwargs)})
        return predict(observation, **kwargs)

    monkeypatch.setattr(agent.model, "predict", recording)
    return seen


def _assert_same_input(given: Any, expected: Any) -> None:
    if isinstance(expected, dict):
        assert given.keys() == expected.keys()
        for key in expected:
            np.testing.assert_array_equal(given[key], expected[key], err_msg=key)
    else:
        np.testing.assert_array_equal(given, expected)


def test_red_opponent_feeds_what_the_goal_vector_env_observes(
        kept: dict[str, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    agent = load_agent(kept["lstm_dqn_her"])
    seen = _record_inputs(agent, monkeypatch)
    player = agent.as_opponent(4)
    env = make_vector_env(agent.config, 4, "pursuit")  # TZSG3D-Goal-v0's rounds, red learns
    observation, _ = env.reset(seed=7)
    player.reset(seeds=7 + np.arange(4))
    for step in range(20):
        actions = player.act(env.core, RED)
        _assert_same_input(seen[-1]["observation"], observation)
        assert seen[-1]["episode_start"].tolist() == [step == 0] * 4
        observation, *_ = env.step(actions)
    env.close()
    player.reset(np.array([False, True, False, False]))
    player.act(env.core, RED)
    assert seen[-1]["episode_start"].tolist() == [False, True, False, False]


@pytest.mark.parametrize("algo", ALGOS)
def test_blue_opponent_feeds_blues_own_view(algo: str, kept: dict[str, Path],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    """As blue the opponent sees what the PettingZoo env gives agent "blue" (its own view;
    for a goal agent the goal of blue's posture on red, from blue's info)."""
    agent = load_agent(kept[algo])
    seen = _record_inputs(agent, monkeypatch)
    player = agent.as_opponent(1)
    env = DogfightParallelEnv(scenario="fig9c")
    observations, infos = env.reset(seed=2)
    rng = np.random.default_rng(1)
    while env.agents:
        blue = player.act(env.core, BLUE)
        given = seen[-1]["observation"]  # one round: row 0 of the batch
        _assert_same_input({k: v[0] for k, v in given.items()} if isinstance(given, dict)
                           else given[0],
                           agent.wrap_observation(observations["blue"], infos["blue"]))
        assert not np.array_equal(observations["blue"], observations["red"])
        observations, _, _, _, infos = env.step({"red": int(rng.integers(N_ACTIONS)),
                                                 "blue": int(blue[0])})


def _outcome_names(outcome: np.ndarray) -> list[str]:
    names = {RED_WIN: "win", BLUE_WIN: "loss", DRAW: "draw"}
    return [names[int(code)] for code in outcome]


@pytest.mark.parametrize(("algo", "opponent"), [("dqn", "pursuit"), ("lstm_dqn_her", "expert")])
def test_as_red_opponent_plays_the_rounds_bench_evaluate_plays(
        algo: str, opponent: str, kept: dict[str, Path]) -> None:
    """The opponent object plays red exactly as the evaluation's vector env plays the model:
    its observation (the goal dict included) and hidden state are built the same way."""
    agent = load_agent(kept[algo])
    player = agent.as_opponent(6)
    assert isinstance(player, Opponent)
    match = play_match("fig9c", player, opponent, rounds=6, seed=0)
    expected = play_rounds(agent.model, agent.config, opponent, 6, 0)
    assert _outcome_names(match.outcome) == expected.outcome.tolist()
    np.testing.assert_allclose(match.length_s, expected.time_s)
    np.testing.assert_array_equal(match.hits, expected.hits)
    assert len(set(match.length_s.tolist())) > 1  # the rounds differ: a real comparison
    assert match.red == agent.name and algo in match.red


def test_opponent_resets_its_hidden_state_per_round(kept: dict[str, Path]) -> None:
    agent = load_agent(kept["lstm_dqn_her"])
    one = play_match("fig9c", agent.as_opponent(3), "pursuit", rounds=3, seed=4)
    player = agent.as_opponent(3)
    play_match("fig9c", player, "pursuit", rounds=3, seed=9)  # leaves a hidden state behind
    again = play_match("fig9c", player, "pursuit", rounds=3, seed=4)  # reset() zeroes it
    np.testing.assert_array_equal(one.outcome, again.outcome)
    np.testing.assert_array_equal(one.length_s, again.length_s)
    named = play_match("fig9c", f"agent:{kept['lstm_dqn_her']}", "pursuit", rounds=3, seed=4)
    np.testing.assert_array_equal(one.length_s, named.length_s)
    assert named.red == one.red == agent.name
    with pytest.raises(ValueError, match="mask has shape"):
        player.reset(np.ones(2, dtype=bool))


def _pettingzoo_round(env: DogfightParallelEnv, seed: int,
                      sides: dict[str, Agent | str]) -> tuple[str, float]:
    """One round through the ParallelEnv: agents act on their own per-agent observation
    (and info, for the goal), experts on the env's core. Red's outcome, the game time."""
    observations, infos = env.reset(seed=seed)
    experts = {name: ExpertOpponent(player) for name, player in sides.items()
               if isinstance(player, str)}
    states: dict[str, object] = dict.fromkeys(sides)
    start = True
    while env.agents:
        actions = {}
        for name, player in sides.items():
            if isinstance(player, str):
                actions[name] = int(experts[name].act(env.core, RED if name == "red" else BLUE)[0])
                continue
            model_input = player.wrap_observation(observations[name], infos[name])
            action, states[name] = player.predict(model_input, states[name],
                                                  np.array([start]))
            actions[name] = int(action)
        start = False
        observations, _, _, _, infos = env.step(actions)
    return infos["red"]["outcome"], infos["red"]["time_s"]


@pytest.mark.parametrize("sides", [("dqn", "straight"), ("straight", "dqn"),
                                   ("straight", "lstm_dqn_her"), ("dqn", "lstm_dqn_her"),
                                   ("lstm_dqn_her", "dqn")], ids="-vs-".join)
def test_agents_play_either_side_of_the_pettingzoo_env(sides: tuple[str, str],
                                                       kept: dict[str, Path]) -> None:
    """Red and blue agents of ``envs.parallel_env`` act on their own views; ``bench
    play``'s opponent objects give the same rounds for that side."""
    red, blue = (load_agent(kept[s]) if s in kept else s for s in sides)
    env = DogfightParallelEnv(scenario="fig9c")
    played = [_pettingzoo_round(env, seed, {"red": red, "blue": blue}) for seed in range(3)]
    match = play_match("fig9c", red.as_opponent(3) if isinstance(red, Agent) else red,
                       blue.as_opponent(3) if isinstance(blue, Agent) else blue, rounds=3, seed=0)
    assert [outcome for outcome, _ in played] == _outcome_names(match.outcome)
    np.testing.assert_allclose([time_s for _, time_s in played], match.length_s)


@pytest.mark.parametrize("side", ["--red", "--blue"])
def test_bench_play_with_an_agent(side: str, kept: dict[str, Path],
                                  capsys: pytest.CaptureFixture[str]) -> None:
    other = "--blue" if side == "--red" else "--red"
    path = kept["lstm_dqn_her"]
    assert main(["play", side, f"agent:{path}", other, "straight", "--rounds", "5"]) == 0
    out = capsys.readouterr().out
    assert "(lstm_dqn_her)" in out and "straight" in out and "wins" in out
    assert main(["play", side, f"agent:{kept['dqn']}", other, "straight", "--rounds", "5",
                 "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary[side.removeprefix("--")] == f"agent:{kept['dqn']} (dqn)"
    assert summary["red_wins"] + summary["blue_wins"] + summary["draws"] == 5


def test_bench_play_names_a_bad_agent(kept: dict[str, Path], runs: dict[str, RunPaths],
                                      tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    damaged = tmp_path / "damaged"
    shutil.copytree(kept["dqn"], damaged)
    (damaged / "model.zip").write_bytes(b"not a zip")
    cases = [
        ("--red", tmp_path / "missing", "no such file or directory"),
        ("--blue", empty, "not an agent directory (missing model.zip, config.json, agent.json"),
        ("--red", runs["dqn"].root, "not an agent directory"),
        ("--blue", damaged / "model.zip", "cannot load the dqn model"),
        ("--red", "", "no agent path given"),
    ]
    for flag, path, reason in cases:
        assert main(["play", flag, f"agent:{path}", "--rounds", "1"]) == 2, path
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert err.startswith(f"bench play: {flag}: ") and str(path) in err and reason in err
    with pytest.raises(SystemExit):
        main(["play", "--red", "ace"])
    assert "invalid choice" in capsys.readouterr().err
    with pytest.raises(AgentError, match="no such file"):
        load_agent(tmp_path / "missing")


def test_another_observation_is_refused(kept: dict[str, Path], tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    egocentric = apply_overrides(load_scenario("fig9c"), {"observation.kind": "egocentric"})
    agent = load_agent(kept["dqn"])
    with pytest.raises(ValueError, match="'paper' observation.*'egocentric'"):
        play_match(egocentric, agent.as_opponent(1), "straight", rounds=1)
    rescaled = apply_overrides(load_scenario("fig9c"), {"observation.position_scale_m": 5000.0})
    with pytest.raises(ValueError, match="position_scale_m 10000.0 -> 5000.0"):
        agent.check_game(rescaled)
    scenario_file = tmp_path / "ego.yaml"
    scenario_file.write_text(f"base: {SHIPPED_CONFIG_DIR / 'scenarios' / 'fig9c.yaml'}\n"
                             "observation: {kind: egocentric}\n", encoding="utf-8")
    assert main(["play", "--scenario", str(scenario_file), "--blue", f"agent:{kept['dqn']}",
                 "--rounds", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bench play: --blue: ") and "egocentric" in err
    assert err.count("\n") == 1


def test_bench_report_keeps_the_best_evaluated_checkpoint(runs: dict[str, RunPaths],
                                                         tmp_path: Path) -> None:
    """The checkpoint with more wins against the expert is kept, whatever its step."""
    root = tmp_path / "runs"
    copy = root / runs["dqn"].root.relative_to(runs["dqn"].root.parents[3])
    shutil.copytree(runs["dqn"].root, copy)
    run = RunPaths(copy)
    for step, wins in ((150, 30), (300, 10)):
        score = {"wins": wins, "losses": 0, "draws": 100 - wins, "hits_red": 0,
                 "hits_blue": 0, "kill_times_s": [], "mean_length": 1.0, "crashes_red": 0}
        (run.eval_dir / f"step_{step:07d}.json").write_text(json.dumps(
            {"timesteps": step, "episodes": 1, "rounds": 100,
             "opponents": {"expert": score, "straight": {**score, "wins": 0}}}))
    kept_table = keep_agents(load_results(root), tmp_path / "agents")
    assert kept_table[["agent", "decisions", "acting network", "win vs expert"]
                      ].values.tolist() == [["fig11/dqn", 150, "online", 0.3]]
    agent = load_agent(tmp_path / "agents" / "fig11" / "dqn")
    assert agent.info["timesteps"] == 150
    assert "fig11/dqn" in (tmp_path / "agents" / "README.md").read_text()
    # the same results committed without their models: the agent kept from the full run
    # stays, and is still listed, rather than being passed over or replaced
    for checkpoint in run.checkpoints_dir.glob("*.zip"):
        checkpoint.unlink()
    kept_again = keep_agents(load_results(root), tmp_path / "agents")
    assert kept_again[["agent", "decisions"]].values.tolist() == [["fig11/dqn", 150]]
    assert load_agent(tmp_path / "agents" / "fig11" / "dqn").info["timesteps"] == 150
    assert "fig11/dqn" in (tmp_path / "agents" / "README.md").read_text()
    # an agent another report kept (another experiment) stays listed in the index
    shutil.copytree(tmp_path / "agents" / "fig11" / "dqn", tmp_path / "agents" / "other" / "dqn")
    kept_third = keep_agents(load_results(root), tmp_path / "agents")
    assert kept_third["agent"].tolist() == ["fig11/dqn"]
    index = (tmp_path / "agents" / "README.md").read_text()
    assert "fig11/dqn" in index and "other/dqn" in index


def test_bench_play_plays_an_agent_in_its_own_game_by_default(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """An agent of another reading (egocentric view, lift and drag, randomized training
    postures) plays, without --scenario, the game it learned, from the fixed posture."""
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    overrides = parse_overrides([*TINY, *NETWORKS["dqn"], "scenario.observation.kind=egocentric",
                                 "aircraft.energy.enabled=true",
                                 "scenario.randomize={enabled: true, position_m: 500.0}"])
    config = resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"),
                         load_hyperparams(), overrides, reading="paper")
    run = RunPaths.of_config(tmp_path / "runs", config)
    train_run(config, run)
    agent = export_agent(run, STEPS, tmp_path / "agent")
    assert main(["play", "--red", f"agent:{agent}", "--blue", "straight", "--rounds", "3",
                 "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scenario"] == "fig9c" and summary["rounds"] == 3
    from benchmark.matches.play import agent_game

    scenario, aircraft = agent_game(f"agent:{agent}")
    assert scenario.observation.kind == "egocentric" and aircraft.energy.enabled
    assert not scenario.randomize.enabled
    assert main(["play", "--red", f"agent:{agent}", "--scenario", "fig9c", "--rounds", "3"]) == 2
    assert "egocentric" in capsys.readouterr().err
    # --posture: the same game from another scenario's initial states (fig9a here)
    assert main(["play", "--red", f"agent:{agent}", "--blue", "straight", "--posture", "fig9a",
                 "--rounds", "3", "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scenario"] == "fig9c@fig9a"
    from benchmark.matches.play import with_posture
    from envs.scenario import load_scenario

    moved = with_posture(scenario, "fig9a")
    fig9a = load_scenario("fig9a")
    assert (moved.red, moved.blue) == (fig9a.red, fig9a.blue)
    assert moved.observation == scenario.observation and moved.reward == scenario.reward
    assert main(["play", "--red", f"agent:{agent}", "--posture", "fig9z", "--rounds", "1"]) == 2
    assert "fig9z" in capsys.readouterr().err


def test_agents_report_plays_every_agent_from_every_posture(
        kept: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`bench play --agents-report`: one row per posture and opponent for each kept agent,
    each the match `bench play --posture` plays (same seeds, same counts)."""
    from benchmark.matches.agent_postures import AGENT_OPPONENTS
    from benchmark.matches.play import POSTURES

    root = tmp_path / "agents"
    for algo, path in kept.items():
        shutil.copytree(path, root / algo)
    report = tmp_path / "postures.md"
    assert main(["play", "--agents-report", str(report), "--agents", str(root),
                 "--rounds", "3"]) == 0
    capsys.readouterr()
    text = report.read_text()
    for algo in kept:
        section = text.split(f"## {algo}\n")[1].split("\n## ")[0]
        rows = [line.split(" | ") for line in section.splitlines() if line.startswith("| fig9")]
        assert [(r[0].strip("| "), r[1]) for r in rows] == [
            (p, o) for p in POSTURES for o in AGENT_OPPONENTS]
        for posture, opponent in (("fig9a", "straight"), ("fig9c", "expert")):
            row = next(r for r in rows if r[0].strip("| ") == posture and r[1] == opponent)
            assert main(["play", "--red", f"agent:{root / algo}", "--blue", opponent,
                         "--posture", posture, "--rounds", "3", "--json", "-"]) == 0
            summary = json.loads(capsys.readouterr().out)
            assert [int(row[2]), int(row[4]), int(row[5])] == [
                summary["red_wins"], summary["blue_wins"], summary["draws"]]
    one = tmp_path / "one"
    shutil.copytree(kept["dqn"], one / "dqn")
    assert main(["play", "--agents-report", str(report), "--agents", str(one),
                 "--rounds", "2", "--perturbed"]) == 0
    capsys.readouterr()
    text = report.read_text()
    assert "--rounds 2 --seed 0 --perturbed`" in text
    labels = [line.split(" | ")[0].strip("| ") for line in text.splitlines()
              if line.startswith("| fig9")]
    assert labels == [p + moved for moved in ("", " perturbed") for p in POSTURES
                      for _ in AGENT_OPPONENTS]
    assert main(["play", "--agents-report", str(report), "--agents", str(tmp_path / "none"),
                 "--rounds", "1"]) == 2
    assert "no kept agent" in capsys.readouterr().err


def _refuse_to_play(*args: object) -> None:
    raise AssertionError("a match kept in the run was played again")


def tables(text: str) -> list[str]:
    """A report's table rows (its header holds the date and the wall time)."""
    return [line for line in text.splitlines() if line.startswith("|")]


def test_runs_report_scores_the_final_checkpoints_from_every_posture(
        runs: dict[str, RunPaths], kept: dict[str, Path], tmp_path: Path,
        capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """`bench play --runs-report`: a finished run's final checkpoint (here its last of two)
    scores what `bench play --posture` (and `--perturbed`) gives the same checkpoint kept
    as an agent, and its scores are kept in the run, so a second report replays nothing."""
    from benchmark.matches import run_postures
    from benchmark.matches.play import POSTURES
    from benchmark.matches.run_postures import RUN_OPPONENTS, final_checkpoints

    run = runs["dqn"]
    assert final_checkpoints(run) == [STEPS]
    root, group = run.root.parents[3], run.root.parts[-4]
    report = tmp_path / "runs.md"
    assert main(["play", "--runs-report", str(report), "--runs", str(root),
                 "--groups", group, "--rounds", "3", "--perturbed"]) == 0
    capsys.readouterr()
    text = report.read_text()
    assert f"## {group} / dqn" in text and "lstm_dqn_her" not in text.split("## ")[-1]
    assert "--rounds 3 --seed 0 --perturbed`" in text
    rows = {line.split(" | ")[0].strip("| "): line.split(" | ")
            for line in text.splitlines() if line.startswith("| fig9")}
    assert sorted(rows) == sorted([*POSTURES, *(f"{p} perturbed" for p in POSTURES)])
    for posture, opponent, moved in (("fig9a", "straight", []), ("fig9c", "expert", []),
                                     ("fig9b", "straight", ["--perturbed"])):
        assert main(["play", "--red", f"agent:{kept['dqn']}", "--blue", opponent,
                     "--posture", posture, *moved, "--rounds", "3", "--json", "-"]) == 0
        summary = json.loads(capsys.readouterr().out)
        cell = rows[posture + " perturbed" * bool(moved)][1 + RUN_OPPONENTS.index(opponent)]
        assert cell == f"{100 * summary['red_wins'] / 3:.0f}"
    # Kept in the run: the same report again plays nothing and says the same.
    assert sorted(p.name for p in (run.root / "postures").iterdir()) == [
        f"step_{STEPS:07d}.json"]
    monkeypatch.setattr(run_postures, "play_agent", _refuse_to_play)
    assert main(["play", "--runs-report", str(report), "--runs", str(root),
                 "--groups", group, "--rounds", "3", "--perturbed"]) == 0
    capsys.readouterr()
    assert tables(report.read_text()) == tables(text)
    # Fig. 10's runs of one algorithm start from two postures: a table for each.
    twin = tmp_path / "twin"
    shutil.copytree(run.root.parents[2], twin / group)
    shutil.copytree(run.root, twin / group / "dqn" / "fig9a" / run.root.name)
    assert main(["play", "--runs-report", str(tmp_path / "twin.md"), "--runs", str(twin),
                 "--groups", group, "--rounds", "3"]) == 0
    capsys.readouterr()
    twin_text = (tmp_path / "twin.md").read_text()
    seeds = f"Seeds {run.load_config().seed}."
    reading = run.load_config().reading or PAPER_READING
    for scenario in ("fig9a", run.root.parts[-2]):
        assert f"## {group} / dqn / trained from {scenario} ({reading} reading)\n\n{seeds}" in (
            twin_text)
    assert twin_text.count("\n## ") == 2
    assert main(["play", "--runs-report", str(report), "--runs", str(root)]) == 2
    assert "needs --groups" in capsys.readouterr().err
    assert main(["play", "--runs-report", str(report), "--runs", str(root),
                 "--groups", "nonesuch"]) == 2
    assert "no finished run of nonesuch" in capsys.readouterr().err


@pytest.mark.parametrize("algo", ALGOS)
def test_a_checkpoint_can_act_with_its_target_network(algo: str,
                                                      runs: dict[str, RunPaths]) -> None:
    """``network="target"``: the online weights replaced by the target's, nothing else."""
    run = runs[algo]
    online = load_model(run, run.checkpoint(STEPS))
    target = load_model(run, run.checkpoint(STEPS), network="target")
    stored = online.policy.q_net_target.state_dict()
    acting = target.policy.q_net.state_dict()
    assert acting.keys() == stored.keys()
    assert all(th.equal(acting[k], stored[k]) for k in stored)
    trained = online.policy.q_net.state_dict()
    assert any(not th.equal(trained[k], stored[k]) for k in stored)  # the two differ
    with pytest.raises(ValueError, match="network 'average'; allowed: online, target"):
        load_model(run, run.checkpoint(STEPS), network="average")


def test_runs_report_acting_with_the_target_network_keeps_its_own_scores(
        runs: dict[str, RunPaths], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from benchmark.matches import run_postures

    run = runs["dqn"]
    copy = tmp_path / "runs" / run.root.relative_to(run.root.parents[3])
    shutil.copytree(run.root, copy, ignore=shutil.ignore_patterns("postures"))
    root, group = tmp_path / "runs", copy.parts[-4]
    reports = {}
    for network in ("online", "target"):
        report = tmp_path / f"{network}.md"
        flags = ["--act-with", network] if network == "target" else []
        assert main(["play", "--runs-report", str(report), "--runs", str(root),
                     "--groups", group, "--rounds", "2", *flags]) == 0
        capsys.readouterr()
        reports[network] = report.read_text()
    assert "--act-with target`" in reports["target"] and "target network" in reports["target"]
    assert "--act-with" not in reports["online"] and "target network" not in reports["online"]
    change = reports["target"].split("## Acting with the target network against the online one")
    assert len(change) == 2 and "### 1 run without the minimax head" in change[1]

    def cells(text: str) -> dict[str, list[str]]:
        return {line.split(" | ")[0].strip("| "): line.strip("| ").split(" | ")[1:]
                for line in text.splitlines() if line.startswith("| fig9")}

    online, target, delta = cells(reports["online"]), cells(change[0]), cells(change[1])
    for posture, row in delta.items():  # one run: each cell its own difference, in points
        assert row == [f"{int(t) - int(o):+d}" for t, o in
                       zip(target[posture][:3], online[posture][:3], strict=True)]
    kept = read_json(copy / "postures" / f"step_{STEPS:07d}.json")
    keys = [run_postures.match_key("fig9c", False, "straight", 2, 0, network)
            for network in ("online", "target")]
    assert keys[0] != keys[1] and set(keys) <= set(kept)
    assert len(kept) == 2 * 3 * len(run_postures.RUN_OPPONENTS)  # each network's own


def _as_target_run(run: RunPaths, where: Path) -> RunPaths:
    """A copy of ``run`` whose config says its evaluation acts with the target network (the
    training is the same either way: the key only decides which network plays)."""
    copy = RunPaths(where / run.root.relative_to(run.root.parents[3]))
    shutil.copytree(run.root, copy.root, ignore=shutil.ignore_patterns("postures"))
    config = read_json(copy.config)
    config["evaluation"]["network"] = "target"
    copy.config.write_text(json.dumps(config))
    return copy


def test_a_run_evaluated_with_its_target_network_acts_with_it_everywhere(
        runs: dict[str, RunPaths], tmp_path: Path) -> None:
    """``evaluation.network: target``: evaluation, kept agents and posture scores all play the
    target network; a stored online evaluation of the run does not count and is replaced."""
    from benchmark.experiments.evaluation import evaluate_model
    from benchmark.matches import run_postures

    original = runs["dqn"]
    run = _as_target_run(original, tmp_path / "runs")
    assert run.load_config().evaluation.acting_network == "target"
    assert "network" not in read_json(original.config)["evaluation"]  # unset: not stored
    stored = load_model(run, run.checkpoint(STEPS)).policy.q_net_target.state_dict()
    acting = load_model(run, run.checkpoint(STEPS)).policy.q_net.state_dict()
    assert all(th.equal(acting[k], stored[k]) for k in stored)

    online_record = read_json(original.evaluation(STEPS))  # evaluated online, 2 rounds
    assert "network" not in online_record and run.evaluation(STEPS).is_file()
    records = evaluate_run(run, ["straight"], rounds=2)
    assert [r["network"] for r in records] == ["target", "target"]
    expected = evaluate_model(load_model(original, original.checkpoint(STEPS), network="target"),
                              original.load_config(), ["straight"], 2, 0)
    assert read_json(run.evaluation(STEPS))["opponents"] == expected
    assert evaluate_run(run, ["straight"], rounds=2) == records  # now kept: nothing replayed

    agent_dir = export_agent(run, STEPS, tmp_path / "agent")
    assert read_json(agent_dir / "agent.json")["network"] == "target"
    kept = load_agent(agent_dir).model.policy.q_net.state_dict()
    assert all(th.equal(kept[k], stored[k]) for k in stored)
    assert read_json(export_agent(original, STEPS, tmp_path / "online") / "agent.json")[
        "network"] == "online"

    run_postures.score_run(run, ("straight",), 2, 0, progress=False)
    kept_path = run.root / "postures" / f"step_{STEPS:07d}.json"
    keys = set(read_json(kept_path))
    assert keys and all(key.endswith(", target network") for key in keys)
    root, group = tmp_path / "runs", run.root.parts[-4]
    own = run_postures.build_runs_postures_report(root, [group], "cmd", 2, 0, ("straight",),
                                                  progress=False)
    assert "acting with its target network" in own and "against the online one" not in own
    assert set(read_json(kept_path)) == keys  # its own network's scores: nothing replayed
    paired = run_postures.build_runs_postures_report(root, [group], "cmd", 2, 0, ("straight",),
                                                     progress=False, network="target")
    assert "## Acting with the target network against the online one" in paired
    online = set(read_json(kept_path)) - keys  # the change is against the online network
    assert online and not any(key.endswith("network") for key in online)


def test_the_default_reading_evaluates_with_the_target_network() -> None:
    """Round 29's choice is the default reading's; the paper-literal reading stays online."""
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    for reading, network in (("default", "target"), (PAPER_READING, None)):
        config = resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"),
                             load_hyperparams(), reading=reading)
        assert config.evaluation.network == network
        assert ("network" in config.as_json()["evaluation"]) == (network is not None)
