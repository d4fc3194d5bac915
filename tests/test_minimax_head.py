"""Minimax head: joint-action buffer, matrix-game targets, maximin acting and learning.

The learning tests play repeated matrix games against an opponent that picks uniformly at
random and reports ``info["opponent_action"]``. Against that opponent every joint action is
seen, so the Q-network can learn the full payoff matrix, and the *maximin* strategy of the
learned game is the equilibrium; a best response to the uniform opponent (what plain DQN
learns) is a pure action instead, which the contrast test checks.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from torch import nn

import algos
from algos.buffers.joint_action_buffer import (
    JointActionDictReplayBuffer,
    JointActionNStepReplayBuffer,
    JointActionReplayBuffer,
)
from algos.minimax import solve_matrix_games
from algos.minimax_dqn import MinimaxDDQN, MinimaxDQN, MinimaxDQNPolicy

MATCHING_PENNIES = np.array([[1.0, -1.0], [-1.0, 1.0]])  # equilibrium (1/2, 1/2), value 0
# Rock-paper-scissors with unequal stakes: equilibrium (1/4, 1/3, 5/12), value -1/12.
WEIGHTED_RPS = np.array([[0.0, -2.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])
# Three own actions against two: the third row is dominated by the (0.4, 0.6) mix of the
# first two, so the equilibrium is (0.4, 0.6, 0) with value 0.2.
THREE_BY_TWO = np.array([[2.0, -1.0], [-1.0, 1.0], [0.0, -0.5]])
EQUILIBRIA = {
    "matching_pennies": (MATCHING_PENNIES, [0.5, 0.5], 0.0),
    "weighted_rps": (WEIGHTED_RPS, [0.25, 1.0 / 3.0, 5.0 / 12.0], -1.0 / 12.0),
    "three_by_two": (THREE_BY_TWO, [0.4, 0.6, 0.0], 0.2),
}
HORIZON = 2
GAMMA = 0.5

LEARN: dict[str, Any] = dict(
    learning_starts=100,
    learning_rate=3e-3,
    batch_size=32,
    train_freq=1,
    target_update_interval=50,
    exploration_fraction=0.3,
    gamma=GAMMA,
    policy_kwargs=dict(net_arch=[32]),
    seed=0,
    device="cpu",
)


class RepeatedMatrixGame(gym.Env):
    """``horizon`` rounds of a matrix game against a uniformly random opponent.

    Observation: ``[t / horizon]`` (or a Dict holding it). Reward: ``payoff[u, v]``.
    ``info["opponent_action"]`` is the opponent's ``v``.
    """

    def __init__(self, payoff: np.ndarray, horizon: int = HORIZON, dict_obs: bool = False):
        self.payoff = np.asarray(payoff, dtype=np.float64)
        self.horizon = horizon
        self.dict_obs = dict_obs
        box = spaces.Box(0.0, 1.0, (1,), np.float32)
        self.observation_space = spaces.Dict({"t": box}) if dict_obs else box
        self.action_space = spaces.Discrete(self.payoff.shape[0])

    def _obs(self) -> Any:
        obs = np.array([self._t / self.horizon], dtype=np.float32)
        return {"t": obs} if self.dict_obs else obs

    def reset(self, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._t = 0
        return self._obs(), {}

    def step(self, action: int):
        opponent = int(self.np_random.integers(self.payoff.shape[1]))
        reward = float(self.payoff[int(action), opponent])
        self._t += 1
        return self._obs(), reward, self._t >= self.horizon, False, {"opponent_action": opponent}


def all_states() -> torch.Tensor:
    return torch.arange(HORIZON, dtype=torch.float32).reshape(-1, 1) / HORIZON


class FixedQ(nn.Module):
    """A stand-in joint-action Q-network returning ``table`` whatever the observation."""

    def __init__(self, table: torch.Tensor) -> None:
        super().__init__()
        self.table = table

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.table

    def set_training_mode(self, mode: bool) -> None:
        self.train(mode)


def buffer_add(buffer: JointActionReplayBuffer, action: int, info: dict) -> None:
    obs = np.zeros((1, 1), dtype=np.float32)
    buffer.add(obs, obs, np.array([action]), np.array([0.0]), np.array([0.0]), [info])


def test_buffer_stores_joint_action_and_checks_the_opponent_action() -> None:
    buffer = JointActionReplayBuffer(
        10, spaces.Box(0, 1, (1,)), spaces.Discrete(7), device="cpu", n_opponent_actions=5
    )
    buffer_add(buffer, 3, {"opponent_action": 4})
    buffer_add(buffer, 6, {"opponent_action": np.int64(0)})
    assert buffer.actions[:2, 0, 0].tolist() == [3 * 5 + 4, 6 * 5 + 0]
    assert buffer.own_actions[:2, 0].tolist() == [3, 6]
    assert buffer.opponent_actions[:2, 0].tolist() == [4, 0]
    with pytest.raises(KeyError, match="opponent_action.*0..4"):
        buffer_add(buffer, 1, {})
    with pytest.raises(ValueError, match=r"\[5\] out of range; allowed 0..4"):
        buffer_add(buffer, 1, {"opponent_action": 5})


def test_q_network_has_joint_outputs_and_env_keeps_own_action_space() -> None:
    model = MinimaxDQN("MlpPolicy", RepeatedMatrixGame(THREE_BY_TWO), n_opponent_actions=2)
    assert model.action_space == spaces.Discrete(3)
    assert model.q_net(all_states()).shape == (HORIZON, 6)
    assert model.policy.q_matrix(all_states()).shape == (HORIZON, 3, 2)
    assert isinstance(model.replay_buffer, JointActionReplayBuffer)
    default = MinimaxDQN("MlpPolicy", RepeatedMatrixGame(WEIGHTED_RPS))
    assert default.n_opponent_actions == 3 and default.q_net(all_states()).shape == (HORIZON, 9)


def test_targets_are_matrix_game_values() -> None:
    online = torch.tensor([[1.0, 0.5, 0.0, 0.0]])  # saddle at (0, 1): strategy (1, 0)
    target = torch.tensor([[-3.0, 5.0, 9.0, 9.0]])  # its own value: 9 (row 1 dominates)
    obs = torch.zeros(1, 1)
    values = {}
    for algo_cls in (MinimaxDQN, MinimaxDDQN):
        model = algo_cls("MlpPolicy", RepeatedMatrixGame(MATCHING_PENNIES), device="cpu")
        model.policy.q_net, model.policy.q_net_target = FixedQ(online), FixedQ(target)
        values[algo_cls] = model.next_state_values(obs).item()
    assert values[MinimaxDQN] == 9.0  # max_x min_v of the target game
    assert values[MinimaxDDQN] == -3.0  # online strategy (1, 0) valued on the target: min(-3, 5)


def test_acting_follows_the_maximin_strategy() -> None:
    model = MinimaxDQN("MlpPolicy", RepeatedMatrixGame(THREE_BY_TWO), n_opponent_actions=2)
    model.policy.q_net = FixedQ(torch.as_tensor(THREE_BY_TWO, dtype=torch.float32).reshape(1, 6))
    model.exploration_rate = 0.0
    obs = np.zeros((1, 1), dtype=np.float32)
    assert model.predict(obs, deterministic=True)[0].tolist() == [1]  # most probable: 0.6
    torch.manual_seed(0)
    draws = [int(model.predict(obs, deterministic=False)[0][0]) for _ in range(2000)]
    frequencies = np.bincount(draws, minlength=3) / len(draws)
    np.testing.assert_allclose(frequencies, [0.4, 0.6, 0.0], atol=0.03)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("algo", "game", "extra"),
    [
        ("dqn", "matching_pennies", {}),
        ("ddqn", "weighted_rps", {}),
        ("dueling_dqn", "weighted_rps", {}),
        ("ddqn", "three_by_two", {"n_opponent_actions": 2}),
    ],
)
def test_learned_maximin_strategy_is_the_equilibrium(algo: str, game: str, extra: dict) -> None:
    payoff, equilibrium, value = EQUILIBRIA[game]
    model = algos.build(algo, RepeatedMatrixGame(payoff), minimax=True, **extra, **LEARN)
    model.learn(700)
    with torch.no_grad():
        learned_values, strategies = model.policy.maximin(all_states())
    expected = torch.tensor(equilibrium, dtype=torch.float32).expand(HORIZON, -1)
    assert (strategies - expected).abs().max().item() <= 0.05
    # Bootstrapped through the game values: V(s_0) = v + gamma v, V(s_1) = v.
    torch.testing.assert_close(
        learned_values, torch.tensor([value * (1 + GAMMA), value]), atol=0.05, rtol=0
    )


@pytest.mark.slow
def test_plain_dqn_learns_a_best_response_not_the_equilibrium() -> None:
    model = algos.build("dqn", RepeatedMatrixGame(WEIGHTED_RPS), **LEARN)
    model.learn(700)
    # Against a uniform opponent the row means are (-1/3, 0, 0); greedy acting is pure.
    with torch.no_grad():
        actions = model.q_net(all_states()).argmax(dim=1)
    pure = torch.nn.functional.one_hot(actions, 3).float()
    equilibrium = torch.tensor(EQUILIBRIA["weighted_rps"][1])
    assert (pure - equilibrium).abs().max().item() > 0.5


def test_same_seed_same_run_and_save_load_round_trip(tmp_path: Path) -> None:
    short = {**LEARN, "learning_starts": 50}
    runs = []
    for _ in range(2):
        model = algos.build("dueling_dqn", RepeatedMatrixGame(WEIGHTED_RPS), minimax=True, **short)
        model.learn(150)
        runs.append([p.detach().clone() for p in model.policy.parameters()])
    for first, second in zip(*runs, strict=True):
        assert torch.equal(first, second)

    model.save(tmp_path / "minimax.zip")
    loaded = MinimaxDQN.load(tmp_path / "minimax.zip", device="cpu")
    assert isinstance(loaded.policy, MinimaxDQNPolicy)
    assert loaded.n_opponent_actions == 3
    assert loaded.replay_buffer_class is JointActionReplayBuffer
    obs = np.linspace(0, 1, 16, dtype=np.float32).reshape(-1, 1)
    np.testing.assert_array_equal(
        loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
    )
    torch.manual_seed(1)
    first = model.policy.predict(obs, deterministic=False)[0]
    torch.manual_seed(1)
    np.testing.assert_array_equal(loaded.policy.predict(obs, deterministic=False)[0], first)


def test_dict_observations_and_n_step_buffers() -> None:
    dict_model = algos.build(
        "dqn", RepeatedMatrixGame(MATCHING_PENNIES, dict_obs=True), minimax=True, **LEARN
    )
    assert isinstance(dict_model.replay_buffer, JointActionDictReplayBuffer)
    dict_model.learn(120)
    action, _ = dict_model.predict({"t": np.zeros((3, 1), np.float32)}, deterministic=True)
    assert action.shape == (3,)

    n_step = MinimaxDDQN("MlpPolicy", RepeatedMatrixGame(WEIGHTED_RPS), n_steps=2, **LEARN)
    assert isinstance(n_step.replay_buffer, JointActionNStepReplayBuffer)
    n_step.learn(120)
    assert n_step.replay_buffer.opponent_actions[:120].max() <= 2


def test_a_non_joint_action_buffer_is_refused() -> None:
    from stable_baselines3.common.buffers import RolloutBuffer

    with pytest.raises(TypeError, match="JointActionMixin"):
        MinimaxDQN("MlpPolicy", RepeatedMatrixGame(WEIGHTED_RPS), replay_buffer_class=RolloutBuffer)


def test_solver_reference_for_the_games_above() -> None:
    for payoff, equilibrium, value in EQUILIBRIA.values():
        solved_value, strategy = solve_matrix_games(torch.as_tensor(payoff)[None])
        assert solved_value.item() == pytest.approx(value, abs=1e-9)
        np.testing.assert_allclose(strategy[0].numpy(), equilibrium, atol=1e-9)
