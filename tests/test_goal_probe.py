"""The goal probe: a network blind to its goal reads 0 spread and full agreement; one that
leans on its goal does not, with and without the minimax head."""

from __future__ import annotations

from typing import Any

import pytest
import torch as th
from gymnasium.vector import AutoresetMode

import algos
from benchmark.matches.goal_probe import probe_goals
from envs.goal_env import DogfightGoalEnv
from envs.vector_env import DogfightGoalVectorEnv

th.set_num_threads(1)


def _model(minimax: bool) -> Any:
    return algos.build("lstm_dqn_her", DogfightGoalEnv(opponent="expert"), minimax=minimax,
                       fc_before=(16,), lstm_hidden_size=16, fc_after=(16,), seed=0,
                       device="cpu")


def _make_env(n: int) -> DogfightGoalVectorEnv:
    return DogfightGoalVectorEnv(num_envs=n, opponent="expert",
                                 autoreset_mode=AutoresetMode.DISABLED)


def _goal_columns(model: Any) -> slice:
    """The first layer's input columns that read the desired goal (the last input key)."""
    policy = model.policy
    assert policy.input_keys[-1] == "desired_goal"
    width = policy.observation_space["desired_goal"].shape[0]
    total = policy.q_net.fc_before[0].in_features
    return slice(total - width, total)


def _probe(model: Any) -> Any:
    return probe_goals(model, _make_env, rounds=3, decisions=(2, 6), n_goals=12, seed=0)


@pytest.mark.parametrize("minimax", [False, True])
def test_a_network_blind_to_its_goal_has_no_goal_spread(minimax: bool) -> None:
    model = _model(minimax)
    with th.no_grad():
        model.policy.q_net.fc_before[0].weight[:, _goal_columns(model)] = 0.0
    probe = _probe(model)
    assert probe.states == 6  # 3 rounds, 2 decisions each (no round ends by decision 6)
    assert probe.goal_spread == pytest.approx(0.0, abs=1e-6)
    assert probe.greedy_agreement == 1.0
    assert probe.state_spread > 0.0  # the states themselves still move the value


@pytest.mark.parametrize("minimax", [False, True])
def test_a_network_leaning_on_its_goal_shows_it(minimax: bool) -> None:
    model = _model(minimax)
    untouched = _probe(model)
    with th.no_grad():
        model.policy.q_net.fc_before[0].weight[:, _goal_columns(model)] *= 200.0
    leaning = _probe(model)
    assert leaning.states == untouched.states
    assert leaning.goal_spread > 5 * untouched.goal_spread > 0.0
    assert leaning.greedy_agreement < 1.0


def test_bad_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="rounds"):
        probe_goals(_model(False), _make_env, rounds=0)


def test_replayed_goals_reached_are_read_from_the_runs_tensorboard_log(tmp_path: Any) -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.envs import BitFlippingEnv
    from stable_baselines3.common.logger import configure

    from benchmark.experiments.runs import RunPaths
    from benchmark.matches.goal_probe import replayed_goals_reached

    run = RunPaths(tmp_path)
    assert replayed_goals_reached(run) == {}  # no log yet
    env = make_vec_env(lambda: BitFlippingEnv(n_bits=4, max_steps=4), n_envs=1, seed=0)
    model = algos.build("lstm_dqn_her", env, sequence_length=4, lstm_hidden_size=8,
                        fc_before=(8,), fc_after=(8,), learning_starts=30, batch_size=32,
                        buffer_goal_fraction=0.5, seed=0, device="cpu")
    model.set_logger(configure(str(run.tb_dir), ["tensorboard"]))
    model.learn(300, log_interval=1)
    reached = replayed_goals_reached(run)
    assert set(reached) == {"same_episode", "buffer", "original"}
    assert all(0.0 <= value <= 1.0 for value in reached.values())
    # a goal from later in the same 4-bit episode is reached more often than the real one
    assert reached["same_episode"] > reached["original"]
