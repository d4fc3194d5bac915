"""``bench evaluate``: batched deterministic rounds equal single-env play, and the run files.

Fixture runs are real: tiny networks trained for a few hundred steps from fig9a, saved the
way ``bench train`` saves them, so loading, predicting and the file layout are exercised
end to end.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import algos
import envs  # noqa: F401  (registers the gymnasium ids)
from benchmark.commands import evaluate as evaluate_command
from benchmark.experiments import evaluation as evaluate
from benchmark.experiments.configs import RunConfig
from benchmark.experiments.runs import RunPaths, load_model, read_json, write_json_atomic

ROUNDS = 8
SCENARIO = "fig9a"
TINY_MLP = {"policy_kwargs": {"net_arch": [16]}, "batch_size": 8}
TINY_LSTM = {"lstm_hidden_size": 16, "fc_before": (16,), "fc_after": (16,),
             "sequence_length": 10, "batch_size": 8}


def make_run(root: Path, algo: str, minimax: bool = False, seed: int = 0,
             experiment: str = "fig11", scenario: str = SCENARIO, finished: bool = True,
             rounds: int = ROUNDS) -> RunPaths:
    """A run directory with two checkpoints (100 and 300 steps) of a tiny trained model."""
    env_id = "TZSG3D-Goal-v0" if algo == "lstm_dqn_her" else "TZSG3D-v0"
    hyperparams = {"learning_starts": 50, **(TINY_LSTM if algo.startswith("lstm") else TINY_MLP)}
    run = RunPaths.of(root, experiment, algo, scenario, seed)
    config = {
        "experiment": experiment, "algo": algo, "scenario": scenario, "seed": seed,
        "profile": "test", "env_id": env_id, "opponent": "expert", "timesteps": 300,
        "checkpoint_every": 100, "minimax": minimax, "hyperparams": hyperparams,
        "evaluation": {"opponents": ["expert"], "rounds": rounds, "seed": 0},
    }
    write_json_atomic(run.config, config)
    env = gym.make(env_id, scenario=scenario, opponent="expert")
    model = algos.build(algo, env, minimax=minimax, seed=seed, device="cpu", **hyperparams)
    episodes = 0
    for steps in (100, 300):
        model.learn(steps - model.num_timesteps, reset_num_timesteps=False)
        model.save(str(run.checkpoint(steps)))
        episodes = len(model.ep_info_buffer)
        write_json_atomic(run.checkpoint_meta(steps), {"timesteps": steps, "episodes": episodes})
    if finished:
        write_json_atomic(run.train_done, {"wall_s": 1.0, "timesteps": 300,
                                           "episodes": episodes, "finished_utc": "now"})
    return run


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, RunPaths]:
    root = tmp_path_factory.mktemp("runs")
    return {
        "dqn": make_run(root, "dqn"),
        "lstm_dqn": make_run(root, "lstm_dqn"),
        "dqn_minimax": make_run(root, "dqn", minimax=True, experiment="minimax"),
        "lstm_dqn_her": make_run(root, "lstm_dqn_her"),
    }


def sequential_rounds(model: Any, config: RunConfig, opponent: str, rounds: int,
                      seed: int) -> list[tuple[str, str, int, int, int]]:
    """Each round alone in ``gym.make``, reset(seed=seed + i): (outcome, reason, length, hits)."""
    env = gym.make(config.env_id, scenario=config.scenario, opponent=opponent)
    recurrent = evaluate.is_recurrent(model)
    played = []
    for i in range(rounds):
        obs, _ = env.reset(seed=seed + i)
        state, start, length, hits = None, np.ones(1, dtype=bool), 0, np.zeros(2, np.int64)
        while True:
            if recurrent:
                action, state = model.predict(obs, state=state, episode_start=start,
                                              deterministic=True)
                start = np.zeros(1, dtype=bool)
            else:
                action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            length += 1
            hits += np.asarray(info["hits"])
            if terminated or truncated:
                break
        played.append((info["outcome"], info["end_reason"], length, int(hits[0]), int(hits[1])))
    env.close()
    return played


@pytest.mark.parametrize("name", ["dqn", "lstm_dqn", "dqn_minimax", "lstm_dqn_her"])
def test_batched_rounds_equal_sequential_single_env_play(runs: dict[str, RunPaths],
                                                         name: str) -> None:
    """Round i of the batch is the single env reset(seed=seed + i), decision for decision.

    Against ``random`` the rounds differ from each other (an untrained agent flies much the
    same path every round), so a shifted or shared seed would show.
    """
    run = runs[name]
    config = run.load_config()
    model = load_model(run, run.checkpoints()[-1][1])
    for opponent in ("random", "expert"):
        batched = evaluate.play_rounds(model, config, opponent, ROUNDS, seed=3)
        expected = sequential_rounds(model, config, opponent, ROUNDS, seed=3)
        got = [
            (str(batched.outcome[i]), str(batched.end_reason[i]), int(batched.length[i]),
             int(batched.hits[i, 0]), int(batched.hits[i, 1]))
            for i in range(ROUNDS)
        ]
        assert got == expected, opponent
        if opponent == "random":
            assert len({length for _, _, length, _, _ in expected}) > 1  # distinct rounds


def test_recurrent_state_is_carried(runs: dict[str, RunPaths]) -> None:
    """Each decision gets the state the last one returned; episode_start only at the first."""
    run = runs["lstm_dqn"]
    config = run.load_config()
    model = load_model(run, run.checkpoints()[-1][1])
    calls: list[tuple[Any, np.ndarray, Any]] = []
    real_predict = model.predict

    def spy(obs: Any, state: Any = None, episode_start: Any = None,
            deterministic: bool = False) -> Any:
        assert deterministic
        actions, new_state = real_predict(obs, state, episode_start, deterministic)
        calls.append((state, np.asarray(episode_start).copy(), new_state))
        return actions, new_state

    model.predict = spy  # type: ignore[method-assign]
    results = evaluate.play_rounds(model, config, "random", 3, seed=0)
    assert len(calls) == results.length.max()
    assert calls[0][0] is None and calls[0][1].tolist() == [True] * 3
    for (_, _, returned), (given, start, _) in zip(calls, calls[1:], strict=False):
        assert given is returned
        assert not start.any()
    assert np.abs(calls[-1][2][0]).sum() > 0  # a real, non-zero hidden state was carried


def test_evaluation_is_deterministic_and_consistent(runs: dict[str, RunPaths]) -> None:
    run = runs["dqn"]
    config = run.load_config()
    model = load_model(run, run.checkpoints()[-1][1])
    first = evaluate.evaluate_model(model, config, ["expert", "straight"], rounds=ROUNDS, seed=0)
    second = evaluate.evaluate_model(model, config, ["expert", "straight"], rounds=ROUNDS, seed=0)
    assert first == second
    assert list(first) == ["expert", "straight"]
    for result in first.values():
        assert result["wins"] + result["losses"] + result["draws"] == ROUNDS
        assert len(result["kill_times_s"]) <= result["wins"]
        assert 0 <= result["crashes_red"] <= result["losses"] + result["draws"]
        assert result["mean_length"] >= 1
    other_seed = evaluate.evaluate_model(model, config, "expert", rounds=ROUNDS, seed=100)
    assert other_seed["expert"]["mean_length"] != first["expert"]["mean_length"]


def test_summary_counts_each_round_by_its_end() -> None:
    results = evaluate.RoundResults(
        outcome=np.array(["win", "win", "loss", "draw", "loss", "draw"]),
        end_reason=np.array(["kill", "crash", "crash", "both_crashed", "kill", "timeout"]),
        length=np.array([10, 20, 30, 40, 50, 300]),
        time_s=np.array([9.5, 20.0, 30.0, 40.0, 49.2, 300.0]),
        hits=np.array([[3, 0], [1, 1], [0, 2], [1, 0], [0, 3], [2, 2]]),
    )
    assert results.summary() == {
        "wins": 2, "losses": 2, "draws": 2, "hits_red": 7, "hits_blue": 8,
        "kill_times_s": [9.5], "mean_length": 75.0, "crashes_red": 2,
    }


def test_unknown_opponents_are_named_with_the_allowed_ones() -> None:
    assert evaluate.resolve_opponents(["all"]) == list(evaluate.EXPERT_NAMES)
    assert evaluate.resolve_opponents(["random", "expert", "random"]) == ["random", "expert"]
    with pytest.raises(ValueError, match=r"'ace'.*allowed: all, expert, pursuit"):
        evaluate.resolve_opponents(["expert", "ace"])


def test_evaluate_run_writes_each_checkpoint_once_and_resumes(
    runs: dict[str, RunPaths], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    source = runs["dqn"]
    run = RunPaths(tmp_path / "seed_0")
    for path in [source.config, source.train_done, *source.checkpoints_dir.iterdir()]:
        target = run.root / path.relative_to(source.root)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(path.read_bytes())
    calls: list[tuple[int, int]] = []
    records = evaluate.evaluate_run(run, rounds=2, progress=lambda d, t: calls.append((d, t)))

    assert [r["checkpoint"] for r in records] == ["step_0000100", "step_0000300"]
    assert calls == [(0, 2), (1, 2), (2, 2)]
    stored = read_json(run.evaluation(300))
    assert stored == records[1]
    assert set(stored) == {"checkpoint", "timesteps", "episodes", "rounds", "seed", "opponents"}
    assert stored["timesteps"] == 300 and stored["rounds"] == 2 and stored["seed"] == 0
    assert stored["episodes"] == read_json(run.checkpoint_meta(300))["episodes"]
    assert set(stored["opponents"]) == {"expert"}
    assert set(stored["opponents"]["expert"]) == {"wins", "losses", "draws", "hits_red",
                                                  "hits_blue", "kill_times_s", "mean_length",
                                                  "crashes_red"}
    done = read_json(run.eval_done)
    assert set(done) == {"wall_s", "checkpoints"} and done["checkpoints"] == 2
    assert evaluate.evaluate_run(run, rounds=2) == records  # nothing left: all read back
    assert read_json(run.eval_done) == done

    # Resume: only the checkpoint without a result is evaluated again.
    run.evaluation(300).unlink()
    mtime = os.stat(run.evaluation(100)).st_mtime_ns
    evaluated: list[str] = []
    real = evaluate.evaluate_checkpoint

    def spy(paths: RunPaths, checkpoint: Path, *args: Any) -> dict[str, Any]:
        evaluated.append(Path(checkpoint).stem)
        return real(paths, checkpoint, *args)

    monkeypatch.setattr(evaluate, "evaluate_checkpoint", spy)
    again = evaluate.evaluate_run(run, rounds=2)
    assert evaluated == ["step_0000300"]
    assert os.stat(run.evaluation(100)).st_mtime_ns == mtime
    assert again == records  # deterministic: the re-evaluation gives the same result

    # Other settings: every stored result is replaced, none is mixed in.
    evaluated.clear()
    other = evaluate.evaluate_run(run, opponents=["random"], rounds=3)
    assert evaluated == ["step_0000100", "step_0000300"]
    assert all(set(r["opponents"]) == {"random"} and r["rounds"] == 3 for r in other)
    assert read_json(run.evaluation(100)) == other[0]


def test_eval_done_waits_for_a_finished_run(runs: dict[str, RunPaths], tmp_path: Path) -> None:
    source = runs["dqn"]
    run = RunPaths(tmp_path / "seed_0")
    run.config.parent.mkdir(parents=True)
    run.config.write_bytes(source.config.read_bytes())
    run.checkpoints_dir.mkdir()
    run.checkpoint(100).write_bytes(source.checkpoint(100).read_bytes())
    evaluate.evaluate_run(run, rounds=1)
    assert run.evaluation(100).exists()
    assert not run.eval_done.exists()


def _cli(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="bench evaluate")
    evaluate_command.add_arguments(parser)
    return evaluate_command.run(parser.parse_args(list(argv)))


def test_cli_rejects_bad_paths_and_opponents(runs: dict[str, RunPaths], tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nowhere"
    assert _cli(str(missing)) == 2
    assert str(missing) in capsys.readouterr().err

    assert _cli(str(tmp_path)) == 2
    assert "no config.json" in capsys.readouterr().err

    stray = tmp_path / "step_0000100.zip"
    stray.write_bytes(b"")
    assert _cli(str(stray)) == 2
    assert "not inside a run directory" in capsys.readouterr().err

    assert _cli(str(runs["dqn"].root), "--opponents", "ace") == 2
    err = capsys.readouterr().err
    assert "'ace'" in err and "allowed: all, expert, pursuit, evade, straight, random" in err

    assert _cli(str(runs["dqn"].root), "--rounds", "0") == 2
    assert "--rounds" in capsys.readouterr().err
    assert _cli(str(runs["dqn"].root), "--seed", "-1") == 2
    assert "--seed" in capsys.readouterr().err


def test_cli_evaluates_one_checkpoint_and_writes_json(runs: dict[str, RunPaths],
                                                      tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    run = runs["lstm_dqn"]
    checkpoint = run.checkpoint(100)
    out = tmp_path / "results.json"
    code = _cli(str(checkpoint), "--opponents", "straight", "expert", "--rounds", "2",
                "--json", str(out))
    assert code == 0
    printed = capsys.readouterr().out
    assert "step_0000100" in printed and "straight" in printed
    results = json.loads(out.read_text())
    assert [r["checkpoint"] for r in results] == ["step_0000100"]
    assert list(results[0]["opponents"]) == ["straight", "expert"]
    assert read_json(run.evaluation(100)) == results[0]  # a checkpoint in a run: stored too
