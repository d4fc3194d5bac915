"""Hindsight relabelling separates LSTM-DQN-HER from LSTM-DQN on a sparse-goal task."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv

from algos.lstm_dqn import LSTMDQN
from algos.lstm_dqn_her import LSTMDQNHER

N_BITS = 8
BUDGET = 4000


def _env(seed: int) -> Any:
    return make_vec_env(lambda: BitFlippingEnv(n_bits=N_BITS, max_steps=N_BITS), seed=seed)


PARAMS: dict[str, Any] = {
    "sequence_length": N_BITS,
    "lstm_hidden_size": 64,
    "fc_before": (64,),
    "fc_after": (64,),
    "learning_starts": 200,
    "batch_size": 32,
    "train_freq": 1,
    "target_update_interval": 250,
    "exploration_fraction": 0.2,
    "exploration_final_eps": 0.05,
    "learning_rate": 1e-3,
    "gamma": 0.95,
    "buffer_size": 20_000,
    "seed": 0,
    "device": "cpu",
}


def _success_rate(model: LSTMDQN, episodes: int = 100) -> float:
    env = _env(seed=1)
    obs, state, start = env.reset(), None, np.ones(1, bool)
    successes: list[bool] = []
    while len(successes) < episodes:
        action, state = model.predict(obs, state, start, deterministic=True)
        obs, _, start, infos = env.step(action)
        if start[0]:
            successes.append(bool(infos[0]["is_success"]))
    return float(np.mean(successes))


@pytest.mark.slow
def test_relabelling_solves_bit_flipping_where_plain_replay_does_not() -> None:
    """8 bits, reward only at the goal: 255 of 256 start states need a planned sequence."""
    th.set_num_threads(1)
    her = LSTMDQNHER(
        "MultiInputLstmPolicy",
        _env(seed=0),
        n_sampled_goal=4,
        goal_selection_strategy="future",
        **PARAMS,
    ).learn(BUDGET)
    plain = LSTMDQN("MultiInputLstmPolicy", _env(seed=0), **PARAMS).learn(BUDGET)
    her_rate, plain_rate = _success_rate(her), _success_rate(plain)
    assert her_rate >= 0.8, f"lstm_dqn_her success {her_rate}"
    assert plain_rate <= 0.3, f"lstm_dqn success {plain_rate}"
