"""Memory separates LSTM-DQN from DQN: a cue seen once must be recalled steps later."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from algos.lstm_dqn import LSTMDQN

DELAY = 6
BUDGET = 4000


class CueRecall(gym.Env):
    """A +-1 cue is shown at the first step only; after ``delay`` blank steps a query flag
    asks for the action matching the cue (+1 reward, else -1). Any memoryless policy scores
    0 in expectation; a policy that remembers scores 1.

    Observation ``[cue or 0, query flag]``; actions {0, 1}; episodes last ``delay + 1`` steps.
    """

    def __init__(self, delay: int = DELAY) -> None:
        self.delay = delay
        self.observation_space = spaces.Box(-1, 1, (2,), np.float32)
        self.action_space = spaces.Discrete(2)

    def _obs(self) -> np.ndarray:
        return np.array([self.cue if self.t == 0 else 0.0, self.t == self.delay], np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        super().reset(seed=seed)
        self.t, self.cue = 0, float(self.np_random.choice([-1.0, 1.0]))
        return self._obs(), {}

    def step(self, action: int) -> tuple:
        if self.t < self.delay:
            self.t += 1
            return self._obs(), 0.0, False, False, {}
        reward = 1.0 if (int(action) == 1) == (self.cue > 0) else -1.0
        return self._obs(), reward, True, False, {}


COMMON: dict[str, Any] = {
    "learning_starts": 200,
    "batch_size": 32,
    "train_freq": 4,
    "target_update_interval": 200,
    "exploration_fraction": 0.3,
    "learning_rate": 3e-3,
    "gamma": 0.9,
    "buffer_size": 10_000,
    "seed": 0,
    "device": "cpu",
}


def _score(model: Any) -> float:
    env = make_vec_env(CueRecall, n_envs=1, seed=100)
    mean_reward, _ = evaluate_policy(model, env, n_eval_episodes=200, deterministic=True)
    return float(mean_reward)


@pytest.mark.slow
def test_lstm_dqn_recalls_the_cue_where_dqn_cannot() -> None:
    th.set_num_threads(1)
    lstm = LSTMDQN(
        "MlpLstmPolicy",
        make_vec_env(CueRecall, n_envs=1, seed=0),
        sequence_length=DELAY + 2,
        lstm_hidden_size=32,
        fc_before=(32,),
        fc_after=(32,),
        **COMMON,
    ).learn(BUDGET)
    dqn = DQN(
        "MlpPolicy",
        make_vec_env(CueRecall, n_envs=1, seed=0),
        policy_kwargs={"net_arch": [32, 32]},
        **COMMON,
    ).learn(BUDGET)
    lstm_score, dqn_score = _score(lstm), _score(dqn)
    # mean reward 0.8 = 90 % right; a memoryless policy is right half the time (std 0.07 here)
    assert lstm_score >= 0.8, f"lstm_dqn {lstm_score}"
    assert dqn_score <= 0.4, f"dqn {dqn_score}"
