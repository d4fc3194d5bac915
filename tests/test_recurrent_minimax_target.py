"""Recurrent minimax target (paper Algorithm 2) against hand-solved 7x7 matrix games.

LSTM-DQN with the minimax head regresses ``Q(o_<=t, u_t, v_t)`` on

    r_t + gamma * (1 - terminated_t) * V(o_<=t+1),  V = max_pi min_v sum_u pi_u Q(., u, v),

and with ``double_q=True`` (``algos/lstm_dqn.py``, ``_next_values``) on the *double minimax*
value: the maximin strategy ``pi`` of the online network's game at ``o_<=t+1``, valued on
the target network's game, ``min_v sum_u pi_u Q_target(o_<=t+1, u, v)``.

The Q-networks are replaced by lookup tables: each observation carries a game id and the
network returns that game's 49 joint-action values (flattened ``u * 7 + v``). Every game is
a 3x3 core with a known solution, embedded in 7x7 with strictly dominated rows and columns,
solved by hand below. A wrong time shift, a transposed game, the online and target roles
swapped, a missing ``(1 - terminated)`` or a wrong joint index each change the numbers.
"""

from __future__ import annotations

from fractions import Fraction as F
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from torch import nn

from algos.buffers.sequence_buffer import SequenceSamples
from algos.lstm_dqn import LSTMDQN

th.set_num_threads(1)

N = 7  # |U| = |V| = 7, the dogfight's action set
GAMMA = 0.9

# 3x3 cores, payoff to the row player (own action u), who maximises.
# Weighted rock-paper-scissors [[0, -a, b], [a, 0, -c], [-b, c, 0]] with a, b, c = 1, 2, 3:
# skew-symmetric, so value 0; x^T W = 0 gives x proportional to (c, b, a) = (1/2, 1/3, 1/6).
W = [[0, -1, 2], [1, 0, -3], [-2, 3, 0]]
X_W = [F(1, 2), F(1, 3), F(1, 6)]
# Rock-paper-scissors: value 0, uniform strategy.
RPS = [[0, -1, 1], [1, 0, -1], [-1, 1, 0]]
X_RPS = [F(1, 3), F(1, 3), F(1, 3)]
# Matching pennies [[2, -1], [-1, 1]] plus a dominated row (below row 0) and a dominated
# column (above column 0). 2x2 closed form: value (2*1 - 1) / (2 + 1 + 1 + 1) = 1/5,
# x = ((1 + 1) / 5, (2 + 1) / 5) = (2/5, 3/5): x^T col0 = 4/5 - 3/5 = 1/5 = x^T col1.
MP = [[2, -1, 3], [-1, 1, 3], [-3, -3, 0]]
X_MP = [F(2, 5), F(3, 5), F(0)]
# Pure saddle point at (0, 0): 1 is the minimum of row 0 and the maximum of column 0.
S = [[1, 3, 4], [0, -1, 5], [-1, 0, 2]]
X_S = [F(1), F(0), F(0)]


def embed(core: list[list[int]], offset: int) -> np.ndarray:
    """7x7 game ``offset + core[u % 3][v % 3] - (1 + u)[u >= 3] + (1 + v)[v >= 3]``.

    Row ``u >= 3`` is row ``u % 3`` lowered by ``1 + u`` and column ``v >= 3`` is column
    ``v % 3`` raised by ``1 + v``: strictly dominated for the maximiser and the minimiser,
    so the 7x7 game has the core's value plus ``offset`` and the core's strategy padded
    with zeros. The padding is asymmetric, so a transposed game has another value.
    """
    game = np.zeros((N, N))
    for u in range(N):
        for v in range(N):
            game[u, v] = offset + core[u % 3][v % 3] - (1 + u) * (u >= 3) + (1 + v) * (v >= 3)
    return game


# Game tables, indexed by the observation's game id.
ONLINE = [embed(W, 0), embed(RPS, 5), embed(MP, -2), embed(S, 3)]
TARGET = [embed(RPS, 5), embed(MP, -2), embed(S, 3), embed(W, 0)]  # ONLINE shifted by one id
# V(TARGET[id]): core value + offset.
TARGET_VALUE = [F(5), F(1, 5) - 2, F(1) + 3, F(0)]
# Double minimax: pi from ONLINE[id], valued on TARGET[id]; pi is zero off the core, where
# the target's dominated columns only add, so min_v runs over the core columns:
# id 0: X_W on RPS + 5: X_W^T RPS = (1/3 - 1/6, -1/2 + 1/6, 1/2 - 1/3) = (1/6, -1/3, 1/6)
#       -> 5 - 1/3 = 14/3
# id 1: X_RPS on MP - 2: column means (-2/3, -1, 2) -> -2 - 1 = -3
# id 2: X_MP on S + 3: (2/5, 6/5 - 3/5, 8/5 + 15/5) = (2/5, 3/5, 23/5) -> 3 + 2/5 = 17/5
# id 3: X_S on W + 0: row 0 of W = (0, -1, 2) -> -1
DOUBLE_VALUE = [F(14, 3), F(-3), F(17, 5), F(-1)]
# The same with the roles swapped (pi from TARGET, valued on ONLINE), for the sanity check:
# id 0: X_RPS on W: (-1/3, 2/3, -1/3) -> -1/3; id 1: X_MP on RPS + 5: (3/5, -2/5, -1/5)
# -> 23/5; id 2: X_S on MP - 2: (2, -1, 3) - 2 -> -3; id 3: X_W on S + 3:
# (1/2 - 1/6, 3/2 - 1/3, 2 + 5/3 + 1/3) = (1/3, 7/6, 4) -> 10/3.
SWAPPED_VALUE = [F(-1, 3), F(23, 5), F(-3), F(10, 3)]
ONLINE_VALUE = [F(0), F(5), F(1, 5) - 2, F(4)]

# Two sequences of L = 4 transitions: game ids of o_0 .. o_4, rewards, terminated flags.
GAME_IDS = [[3, 0, 1, 2, 3], [2, 3, 2, 1, 0]]
REWARDS = [[0.5, -1.0, 0.25, 2.0], [-0.5, 1.5, 0.0, -2.0]]
TERMINATED = [[0, 0, 0, 1], [0, 1, 0, 0]]
MASK = [[1, 1, 1, 1], [1, 1, 1, 0]]  # the last step of sequence 1 is padding
ACTIONS = [[0, 4, 2, 6], [1, 0, 5, 3]]  # own action u_t
OPPONENT = [[1, 2, 6, 0], [3, 1, 0, 4]]  # opponent action v_t


def _exact(game: np.ndarray) -> list[list[F]]:
    return [[F(int(round(value))) for value in row] for row in game]


def _guaranteed(x: list[F], game: np.ndarray) -> F:
    """``min_v sum_u x_u game[u, v]`` in exact arithmetic (``x`` padded with zeros)."""
    rows = _exact(game)
    x = x + [F(0)] * (N - len(x))
    return min(sum(x[u] * rows[u][v] for u in range(N)) for v in range(N))


def _conceded(y: list[F], game: np.ndarray) -> F:
    """``max_u sum_v game[u, v] y_v``: what the column strategy ``y`` gives away at most."""
    rows = _exact(game)
    y = y + [F(0)] * (N - len(y))
    return max(sum(rows[u][v] * y[v] for v in range(N)) for u in range(N))


def test_the_hand_solutions_are_right_and_tell_the_candidate_targets_apart() -> None:
    """The test's own ground truth, checked without the solver: each hand strategy and a
    column strategy bracket the hand value exactly (so it is the 7x7 game's value), and each
    wrong pairing of networks would give another number."""
    strategy = {"W": X_W, "RPS": X_RPS, "MP": X_MP, "S": X_S}
    # the column player's minimax strategies: W and RPS are skew-symmetric (y = x)
    column = {"W": X_W, "RPS": X_RPS, "MP": [F(2, 5), F(3, 5), F(0)], "S": [F(1), F(0), F(0)]}
    online_names, target_names = ["W", "RPS", "MP", "S"], ["RPS", "MP", "S", "W"]
    for i in range(4):
        for names, games, values in ((online_names, ONLINE, ONLINE_VALUE),
                                     (target_names, TARGET, TARGET_VALUE)):
            x, y = strategy[names[i]], column[names[i]]
            assert _guaranteed(x, games[i]) == values[i] == _conceded(y, games[i])
        assert _guaranteed(strategy[online_names[i]], TARGET[i]) == DOUBLE_VALUE[i]
        assert _guaranteed(strategy[target_names[i]], ONLINE[i]) == SWAPPED_VALUE[i]
        candidates = {DOUBLE_VALUE[i], SWAPPED_VALUE[i], TARGET_VALUE[i], ONLINE_VALUE[i]}
        assert len(candidates) == 4, i


class GameTable(nn.Module):
    """Stands in for a recurrent Q-network: each step's Q-values are those of the game whose
    id is the observation's first feature (the LSTM state is passed through)."""

    def __init__(self, games: list[np.ndarray]) -> None:
        super().__init__()
        self.register_buffer("games", th.tensor(np.stack(games).reshape(len(games), N * N),
                                                dtype=th.float32))
        self.calls: list[tuple[int, ...]] = []

    def forward(self, features: th.Tensor, state: Any = None) -> tuple[th.Tensor, Any]:
        self.calls.append(tuple(features.shape))
        ids = features[..., 0].round().long()
        return self.games[ids], state


class SevenActions(gym.Env):
    """Only supplies the spaces (7 own actions, the game id as observation)."""

    observation_space = spaces.Box(0.0, 10.0, (2,), np.float32)
    action_space = spaces.Discrete(N)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        super().reset(seed=seed)
        return np.zeros(2, np.float32), {}

    def step(self, action: int) -> tuple:
        return np.zeros(2, np.float32), 0.0, True, False, {"opponent_action": 0}


def _model(double_q: bool) -> LSTMDQN:
    return LSTMDQN("MlpLstmPolicy", SevenActions(), minimax=True, double_q=double_q,
                   gamma=GAMMA, loss="mse", sequence_length=4, buffer_size=100,
                   lstm_hidden_size=4, fc_before=(4,), fc_after=(4,), seed=0, device="cpu")


def _samples() -> SequenceSamples:
    ids = th.tensor(GAME_IDS, dtype=th.float32)
    observations = th.stack([ids, th.full_like(ids, 0.5)], dim=-1)  # (B, L + 1, 2)
    return SequenceSamples(
        observations=observations,
        actions=th.tensor(ACTIONS),
        rewards=th.tensor(REWARDS),
        terminated=th.tensor(TERMINATED, dtype=th.float32),
        mask=th.tensor(MASK, dtype=th.float32),
        opponent_actions=th.tensor(OPPONENT),
        burn_in_observations=None,
        burn_in_mask=None,
        initial_state=None,
    )


def _hand_targets(values: list[F]) -> th.Tensor:
    """r_t + gamma * (1 - terminated_t) * V[id of o_t+1], from the hand-solved values."""
    out = [
        [
            REWARDS[b][t] + GAMMA * (1 - TERMINATED[b][t]) * float(values[GAME_IDS[b][t + 1]])
            for t in range(4)
        ]
        for b in range(2)
    ]
    return th.tensor(out)


def test_target_bootstraps_from_the_value_of_the_next_target_game(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    model = _model(double_q=False)
    assert model.n_opponent_actions == N and model.q_net.n_outputs == N * N
    target_net = GameTable(TARGET)
    monkeypatch.setattr(model, "q_net_target", target_net)
    targets = model.sequence_targets(_samples())
    th.testing.assert_close(targets, _hand_targets(TARGET_VALUE), atol=1e-4, rtol=0)
    assert target_net.calls == [(2, 5, 2)]  # unrolled once over o_0 .. o_L


def test_double_target_takes_the_strategy_online_and_the_value_from_the_target(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    model = _model(double_q=True)
    monkeypatch.setattr(model, "q_net_target", GameTable(TARGET))
    samples = _samples()
    q_online, _ = GameTable(ONLINE)(samples.observations)
    targets = model.sequence_targets(samples, None, q_online[:, 1:])
    th.testing.assert_close(targets, _hand_targets(DOUBLE_VALUE), atol=1e-4, rtol=0)


@pytest.mark.parametrize("double_q", [False, True], ids=["minimax", "double-minimax"])
def test_training_loss_regresses_the_taken_joint_action_on_the_hand_target(
    monkeypatch: pytest.MonkeyPatch, double_q: bool
) -> None:
    """Through ``sequence_loss``, the path a gradient step takes: the online Q(s') for the
    double target must come from the online network at o_1 .. o_L."""
    model = _model(double_q=double_q)
    monkeypatch.setattr(model, "q_net", GameTable(ONLINE))
    monkeypatch.setattr(model, "q_net_target", GameTable(TARGET))
    seen: list[th.Tensor] = []
    sequence_targets = model.sequence_targets

    def spy(*args: Any, **kwargs: Any) -> th.Tensor:
        seen.append(sequence_targets(*args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(model, "sequence_targets", spy)
    loss = model.sequence_loss(_samples())
    expected = _hand_targets(DOUBLE_VALUE if double_q else TARGET_VALUE)
    assert len(seen) == 1
    th.testing.assert_close(seen[0], expected, atol=1e-4, rtol=0)
    # Q(o_t, u_t, v_t) of the online game at o_t, joint index u * 7 + v
    taken = th.tensor([[ONLINE[GAME_IDS[b][t]][ACTIONS[b][t], OPPONENT[b][t]] for t in range(4)]
                       for b in range(2)], dtype=th.float32)
    mask = th.tensor(MASK, dtype=th.float32)
    hand_loss = (0.5 * (taken - expected) ** 2 * mask).sum() / mask.sum()
    th.testing.assert_close(loss, hand_loss, atol=1e-4, rtol=1e-5)
