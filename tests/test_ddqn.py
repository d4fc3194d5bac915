"""Double DQN: its target against the formula, and the shared train loop against SB3's DQN."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import DQN
from torch import nn

from algos.ddqn import DDQN, TDTargetDQN

FAST = dict(
    learning_starts=50,
    batch_size=16,
    train_freq=1,
    target_update_interval=50,
    policy_kwargs=dict(net_arch=[16]),
    seed=3,
    device="cpu",
)


class FixedQ(nn.Module):
    """A stand-in Q-network: row ``i`` of ``table`` for the observation ``[i]``."""

    def __init__(self, table: torch.Tensor) -> None:
        super().__init__()
        self.table = table

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.table[obs.long().reshape(-1)]


def patched_values(algo_cls: type[TDTargetDQN], online: torch.Tensor, target: torch.Tensor):
    model = algo_cls("MlpPolicy", gym.make("CartPole-v1"), **FAST)
    model.q_net, model.q_net_target = FixedQ(online), FixedQ(target)
    obs = torch.arange(online.shape[0], dtype=torch.float32).reshape(-1, 1)
    return model.next_state_values(obs)


def test_double_target_is_target_net_at_online_argmax() -> None:
    online = torch.tensor([[1.0, 3.0, 2.0], [0.0, -1.0, 5.0]])
    target = torch.tensor([[5.0, 0.0, 4.0], [7.0, 8.0, -2.0]])
    assert patched_values(DDQN, online, target).tolist() == [[0.0], [-2.0]]
    assert patched_values(TDTargetDQN, online, target).tolist() == [[5.0], [8.0]]


def test_double_target_removes_maximisation_bias() -> None:
    # True values are all zero; the two networks' errors are independent noise. The max of
    # the noisy target overestimates (E max of 10 standard normals = 1.54); DDQN does not.
    generator = torch.Generator().manual_seed(0)
    online = torch.randn(20000, 10, generator=generator)
    target = torch.randn(20000, 10, generator=generator)
    expected = target.gather(1, online.argmax(dim=1, keepdim=True))
    double = patched_values(DDQN, online, target)
    vanilla = patched_values(TDTargetDQN, online, target)
    torch.testing.assert_close(double, expected)
    assert abs(double.mean().item()) < 0.03
    assert vanilla.mean().item() == pytest.approx(1.54, abs=0.03)


def parameters(model: DQN) -> list[np.ndarray]:
    return [p.detach().cpu().numpy().copy() for p in model.policy.parameters()]


@pytest.mark.parametrize("n_steps", [1, 3])
def test_factored_train_loop_equals_sb3_dqn(n_steps: int) -> None:
    runs = []
    for algo_cls in (DQN, TDTargetDQN):
        model = algo_cls("MlpPolicy", gym.make("CartPole-v1"), n_steps=n_steps, **FAST)
        model.learn(300)
        runs.append(parameters(model))
    for ours, theirs in zip(*runs, strict=True):
        np.testing.assert_array_equal(ours, theirs)


def test_ddqn_learns_differently_from_dqn_with_same_seed() -> None:
    runs = []
    for algo_cls in (DQN, DDQN):
        model = algo_cls("MlpPolicy", gym.make("CartPole-v1"), **FAST)
        model.learn(300)
        runs.append(parameters(model))
    assert any(not np.array_equal(a, b) for a, b in zip(*runs, strict=True))


def test_same_seed_same_run_and_save_load_round_trip(tmp_path: Path) -> None:
    runs = []
    for _ in range(2):
        model = DDQN("MlpPolicy", gym.make("CartPole-v1"), **FAST)
        model.learn(300)
        runs.append(parameters(model))
    for first, second in zip(*runs, strict=True):
        np.testing.assert_array_equal(first, second)

    model.save(tmp_path / "ddqn.zip")
    loaded = DDQN.load(tmp_path / "ddqn.zip", device="cpu")
    assert type(loaded) is DDQN
    observations = np.random.default_rng(0).normal(size=(64, 4)).astype(np.float32)
    expected, _ = model.predict(observations, deterministic=True)
    actual, _ = loaded.predict(observations, deterministic=True)
    np.testing.assert_array_equal(actual, expected)
