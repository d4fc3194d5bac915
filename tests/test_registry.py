"""The algorithm registry: names, lazy classes, policies per observation space, clear errors."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import stable_baselines3
from gymnasium import spaces
from stable_baselines3.dqn.policies import DQNPolicy, MultiInputPolicy

import algos
from algos.ddqn import DDQN
from algos.dueling import DuelingDQNPolicy, MultiInputDuelingDQNPolicy
from algos.minimax_dqn import (
    MinimaxDDQN,
    MinimaxDQN,
    MinimaxDQNPolicy,
    MinimaxDuelingDQNPolicy,
    MultiInputMinimaxDQNPolicy,
    MultiInputMinimaxDuelingDQNPolicy,
)


class DictObsEnv(gym.Env):
    observation_space = spaces.Dict(
        {"observation": spaces.Box(-1, 1, (3,), np.float32), "goal": spaces.Box(-1, 1, (2,))}
    )
    action_space = spaces.Discrete(7)

    def reset(self, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action: int):
        return self.observation_space.sample(), 0.0, False, False, {"opponent_action": 0}


def test_names_are_the_papers_table_3_rows() -> None:
    assert list(algos.ALGOS) == ["dqn", "ddqn", "dueling_dqn", "lstm_dqn", "lstm_dqn_her"]
    assert algos.ALGOS["dqn"].cls is stable_baselines3.DQN  # untouched
    assert algos.ALGOS["ddqn"].cls is DDQN
    assert algos.ALGOS["dueling_dqn"].policy is DuelingDQNPolicy


BOX_CASES = [
    ("dqn", False, stable_baselines3.DQN, DQNPolicy),
    ("ddqn", False, DDQN, DQNPolicy),
    ("dueling_dqn", False, stable_baselines3.DQN, DuelingDQNPolicy),
    ("dqn", True, MinimaxDQN, MinimaxDQNPolicy),
    ("ddqn", True, MinimaxDDQN, MinimaxDQNPolicy),
    ("dueling_dqn", True, MinimaxDQN, MinimaxDuelingDQNPolicy),
]


@pytest.mark.parametrize(("name", "minimax", "algo_cls", "policy_cls"), BOX_CASES)
def test_build_box_observations(name: str, minimax: bool, algo_cls: type, policy_cls: type) -> None:
    model = algos.build(name, gym.make("CartPole-v1"), minimax=minimax, seed=0, device="cpu")
    assert type(model) is algo_cls and type(model.policy) is policy_cls
    assert model.q_net(model.policy.obs_to_tensor(np.zeros(4, np.float32))[0]).shape[1] == (
        4 if minimax else 2
    )


DICT_CASES = [
    ("dqn", False, MultiInputPolicy),
    ("dueling_dqn", False, MultiInputDuelingDQNPolicy),
    ("ddqn", True, MultiInputMinimaxDQNPolicy),
    ("dueling_dqn", True, MultiInputMinimaxDuelingDQNPolicy),
]


@pytest.mark.parametrize(("name", "minimax", "policy_cls"), DICT_CASES)
def test_build_dict_observations_picks_multi_input_policies(
    name: str, minimax: bool, policy_cls: type
) -> None:
    model = algos.build(name, DictObsEnv(), minimax=minimax, buffer_size=100, device="cpu")
    assert type(model.policy) is policy_cls


def test_minimax_opponent_action_count_and_policy_override() -> None:
    model = algos.build("ddqn", DictObsEnv(), minimax=True, n_opponent_actions=3, buffer_size=10)
    assert model.policy.q_matrix(model.policy.obs_to_tensor(DictObsEnv().reset()[0])[0]).shape == (
        1,
        7,
        3,
    )
    dueling_ddqn = algos.build("ddqn", gym.make("CartPole-v1"), policy=DuelingDQNPolicy)
    assert type(dueling_ddqn) is DDQN and type(dueling_ddqn.policy) is DuelingDQNPolicy
    # With the head on, a plain policy class is swapped for its minimax twin.
    minimax = algos.build("ddqn", gym.make("CartPole-v1"), minimax=True, policy=DuelingDQNPolicy)
    assert type(minimax) is MinimaxDDQN and type(minimax.policy) is MinimaxDuelingDQNPolicy


def test_errors_name_the_allowed_values() -> None:
    env = gym.make("CartPole-v1")
    with pytest.raises(ValueError, match="allowed: dqn, ddqn, dueling_dqn, lstm_dqn, lstm_dqn_her"):
        algos.build("rainbow", env)
    with pytest.raises(ValueError, match=r"\['learning_rat'\]; allowed: .*learning_rate"):
        algos.build("ddqn", env, learning_rat=1e-3)
    with pytest.raises(ValueError, match="n_opponent_actions only applies with minimax=True"):
        algos.build("dqn", env, n_opponent_actions=7)


def test_env_id_strings_are_accepted() -> None:
    assert type(algos.build("ddqn", "CartPole-v1", device="cpu")) is DDQN


def test_importing_the_registry_does_not_import_the_algorithms() -> None:
    code = (
        "import sys, algos; print('stable_baselines3' in sys.modules, 'algos.ddqn' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


@pytest.mark.parametrize(
    ("name", "class_name"), [("lstm_dqn", "LSTMDQN"), ("lstm_dqn_her", "LSTMDQNHER")]
)
def test_recurrent_entries_resolve_lazily(name: str, class_name: str) -> None:
    pytest.importorskip(f"algos.{name}")
    spec = algos.ALGOS[name]
    assert spec.cls.__name__ == class_name
    assert spec.algorithm_class(minimax=True) is spec.cls  # the class takes minimax=True itself
