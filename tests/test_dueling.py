"""Dueling network: Q = V + A - mean A, identifiable streams, Dict observations, save/load."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import DQN

from algos.ddqn import DDQN
from algos.dueling import DuelingDQNPolicy, DuelingQNetwork, MultiInputDuelingDQNPolicy

FAST: dict[str, Any] = dict(
    learning_starts=50,
    batch_size=16,
    train_freq=1,
    target_update_interval=50,
    seed=5,
    device="cpu",
)


class SignBanditDict(gym.Env):
    """One-step contextual bandit with a Dict observation: the right arm is the sign of ``x[0]``."""

    observation_space = spaces.Dict(
        {"x": spaces.Box(-1.0, 1.0, (2,), np.float32), "flag": spaces.Discrete(3)}
    )
    action_space = spaces.Discrete(2)

    def reset(self, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._obs = self.observation_space.sample()
        self._obs["x"] = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return self._obs, {}

    def step(self, action: int):
        reward = float(int(action) == int(self._obs["x"][0] > 0))
        return self._obs, reward, True, False, {}


def dueling_model(**kwargs: Any) -> DQN:
    policy_kwargs = dict(net_arch=[16, 16], stream_arch=[8])
    return DQN(DuelingDQNPolicy, gym.make("CartPole-v1"), policy_kwargs=policy_kwargs, **kwargs)


def test_q_is_value_plus_mean_zero_advantage() -> None:
    q_net: DuelingQNetwork = dueling_model(**FAST).q_net
    obs = torch.randn(32, 4)
    value, advantage = q_net.value_and_advantage(obs)
    assert value.shape == (32, 1) and advantage.shape == (32, 2)
    torch.testing.assert_close(advantage.mean(dim=1), torch.zeros(32), atol=1e-6, rtol=0)
    q = q_net(obs)
    torch.testing.assert_close(q, value + advantage)
    # V is identified as the mean of Q over actions.
    torch.testing.assert_close(q.mean(dim=1, keepdim=True), value)
    # The formula from the raw streams, by hand.
    head = q_net.q_net
    hidden = head.trunk(obs)
    raw = head.advantage_stream(hidden)
    torch.testing.assert_close(q, head.value_stream(hidden) + raw - raw.mean(dim=1, keepdim=True))


def test_shifting_all_advantages_changes_nothing() -> None:
    q_net: DuelingQNetwork = dueling_model(**FAST).q_net
    obs = torch.randn(16, 4)
    before = q_net(obs).detach().clone()
    with torch.no_grad():
        q_net.q_net.advantage_stream[-1].bias.add_(7.0)
    torch.testing.assert_close(q_net(obs), before)


def test_streams_have_their_own_hidden_layers() -> None:
    head = dueling_model(**FAST).q_net.q_net
    assert [m.out_features for m in head.value_stream if isinstance(m, torch.nn.Linear)] == [8, 1]
    assert [m.out_features for m in head.advantage_stream if isinstance(m, torch.nn.Linear)] == [
        8,
        2,
    ]


def test_dict_observations_learn_the_contextual_bandit() -> None:
    model = DQN(
        MultiInputDuelingDQNPolicy,
        SignBanditDict(),
        learning_rate=3e-3,
        exploration_fraction=0.3,
        policy_kwargs=dict(net_arch=[32]),
        **FAST,
    )
    model.learn(800)
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (400, 2)).astype(np.float32)
    obs = {"x": x, "flag": rng.integers(0, 3, 400)}
    actions, _ = model.predict(obs, deterministic=True)
    assert np.mean(actions == (x[:, 0] > 0)) > 0.9


def test_works_with_ddqn_reproducibly_and_round_trips(tmp_path: Path) -> None:
    runs = []
    for _ in range(2):
        model = DDQN(DuelingDQNPolicy, gym.make("CartPole-v1"), **FAST)
        model.learn(300)
        runs.append([p.detach().clone() for p in model.policy.parameters()])
    for first, second in zip(*runs, strict=True):
        assert torch.equal(first, second)

    model.save(tmp_path / "dueling.zip")
    loaded = DDQN.load(tmp_path / "dueling.zip", device="cpu")
    assert isinstance(loaded.policy, DuelingDQNPolicy)
    obs = np.random.default_rng(1).normal(size=(64, 4)).astype(np.float32)
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    with torch.no_grad():
        torch.testing.assert_close(
            loaded.q_net(torch.as_tensor(obs)), model.q_net(torch.as_tensor(obs))
        )
