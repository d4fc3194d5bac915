"""The recurrent head's opponent model: joint-action values, acting as the best response to a
learned ``p(v | o)`` instead of the maximin (``LSTMDQN(minimax=True, opponent_model=True)``).

Against an opponent that plays matching pennies' first column 80 % of the time, the best
response is the first row (worth 0.8 - 0.2 = 0.6 a round) while the maximin hedges 50/50
(worth 0): the model must learn the opponent's frequencies and the policy follow them,
where the plain head stays mixed.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from algos.lstm_dqn import LSTMDQN
from algos.minimax import solve_matrix_games
from algos.policies.recurrent_q import RecurrentQPolicy

PENNIES = np.array([[1.0, -1.0], [-1.0, 1.0]])
BIAS = 0.8  # probability of the opponent's first column
GAMMA = 0.5


class BiasedPennies(gym.Env):
    """Two rounds of matching pennies against an opponent that plays column 0 with
    probability ``BIAS``; observation ``[t / 2]``, ``info["opponent_action"]`` its column."""

    observation_space = spaces.Box(0.0, 1.0, (1,), np.float32)
    action_space = spaces.Discrete(2)

    def reset(self, seed: int | None = None, options: dict | None = None) -> Any:
        super().reset(seed=seed)
        self._t = 0
        return np.array([0.0], np.float32), {}

    def step(self, action: int) -> Any:
        opponent = int(self.np_random.random() >= BIAS)
        self._t += 1
        return (np.array([self._t / 2], np.float32), float(PENNIES[int(action), opponent]),
                self._t >= 2, False, {"opponent_action": opponent})


def _policy(opponent_model: bool = True) -> RecurrentQPolicy:
    return RecurrentQPolicy(BiasedPennies.observation_space, spaces.Discrete(2),
                            lambda _: 1e-3, fc_before=(8,), lstm_hidden_size=8, fc_after=(8,),
                            n_opponent_actions=2, opponent_model=opponent_model)


def _pennies_rounds(n: int) -> Any:
    return gym.vector.SyncVectorEnv([BiasedPennies for _ in range(n)],
                                    autoreset_mode=gym.vector.AutoresetMode.DISABLED)


def _lower_column_0(model: LSTMDQN, shift: float) -> None:
    """Make the joint game blind to the opponent, ``Q(s, u, v) = Q(s, u, 0)``, then lower
    column 0 by ``shift``."""
    head, n_joint = model.q_net.head, model.policy.n_joint
    with th.no_grad():
        rows = th.arange(2) * 2
        head.weight[:n_joint] = head.weight[rows].repeat_interleave(2, dim=0)
        head.bias[:n_joint] = head.bias[rows].repeat_interleave(2)
        head.bias[0:n_joint:2] -= shift


def _probe_pennies(model: LSTMDQN, rounds: int = 40) -> tuple[Any, np.ndarray]:
    """The head probe of ``rounds`` greedy rounds and the opponent's actions flown in them."""
    from benchmark.matches.head_probe import play_rounds, probe_head

    env = _pennies_rounds(rounds)
    flown = np.concatenate([r.opponent_actions for r in play_rounds(model, env, rounds, 0)])
    env.close()
    return probe_head(model, _pennies_rounds, rounds=rounds), flown


def test_outputs_hold_the_game_then_the_model_and_acting_best_responds_to_it() -> None:
    policy = _policy()
    assert policy.n_outputs == 2 * 2 + 2 and policy.q_net.head.out_features == 6
    logits = [math.log(BIAS), math.log(1 - BIAS)]
    q = th.tensor([[*PENNIES.reshape(-1), *logits]], dtype=th.float32)
    th.testing.assert_close(policy.joint_q(q)[0], th.as_tensor(PENNIES, dtype=th.float32))
    # sum_v p(v) Q(u, v) = (0.8 - 0.2, -0.8 + 0.2)
    th.testing.assert_close(policy.expected_q(q), th.tensor([[0.6, -0.6]]))
    assert policy.select_actions(q, deterministic=True).tolist() == [0]
    # the opponent model dominating the other way flips the action; the game alone does not
    flipped = th.tensor([[*PENNIES.reshape(-1), *logits[::-1]]], dtype=th.float32)
    assert policy.select_actions(flipped, deterministic=True).tolist() == [1]
    plain = _policy(opponent_model=False)
    assert plain.n_outputs == 4
    with pytest.raises(ValueError, match="opponent_model needs n_opponent_actions"):
        RecurrentQPolicy(BiasedPennies.observation_space, spaces.Discrete(2), lambda _: 1e-3,
                         opponent_model=True)


def test_the_target_bootstraps_on_the_best_response_to_the_model() -> None:
    """``_next_values`` on a hand-made output: the model's expected values, maximised."""
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), minimax=True, opponent_model=True,
                    n_opponent_actions=2, lstm_hidden_size=8, fc_before=(8,), fc_after=(8,),
                    device="cpu")
    logits = [math.log(BIAS), math.log(1 - BIAS)]
    game = [[3.0, -1.0], [0.0, 2.0]]  # expected: (3 * 0.8 - 0.2, 0.4) = (2.2, 0.4)
    q_next = th.tensor([[[*np.ravel(game), *logits], [*np.ravel(game), *logits[::-1]]]],
                       dtype=th.float32)
    # second step, model (0.2, 0.8): (0.6 - 0.8, 1.6) = (-0.2, 1.6)
    th.testing.assert_close(model._next_values(q_next, None), th.tensor([[2.2, 1.6]]))
    model.double_q = True  # the online outputs pick u, the target's value it
    online = th.tensor([[[0.0, 0.0, 1.0, 1.0, *logits], [1.0, 1.0, 0.0, 0.0, *logits]]],
                       dtype=th.float32)
    th.testing.assert_close(model._next_values(q_next, online), th.tensor([[0.4, -0.2]]))


@pytest.mark.slow
def test_the_model_learns_the_opponent_and_the_policy_its_best_response() -> None:
    learn: dict[str, Any] = dict(
        minimax=True, n_opponent_actions=2, learning_starts=200, learning_rate=3e-3,
        batch_size=32, train_freq=4, sequence_length=2, gamma=GAMMA, exploration_fraction=0.3,
        lstm_hidden_size=16, fc_before=(16,), fc_after=(16,), seed=0, device="cpu")
    modelled = LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True, **learn)
    modelled.learn(3000)
    plain = LSTMDQN("MlpLstmPolicy", BiasedPennies(), **learn)
    plain.learn(3000)
    states = th.tensor([[[0.0], [0.5]]])  # the round's two observations, one sequence
    with th.no_grad():
        q, _ = modelled.q_net(states)
        probabilities = th.softmax(modelled.policy.opponent_logits(q[0]), dim=-1)
        actions = modelled.policy.select_actions(q[0], deterministic=True)
        plain_q, _ = plain.q_net(states)
    np.testing.assert_allclose(probabilities[:, 0].numpy(), [BIAS, BIAS], atol=0.1)
    assert actions.tolist() == [0, 0]
    # its last round's values against the model: 0.6 for row 0, -0.6 for row 1
    np.testing.assert_allclose(modelled.policy.expected_q(q[0])[1].numpy(), [0.6, -0.6],
                               atol=0.25)
    # the plain head hedges: its maximin strategy stays near 50/50 in both rounds
    _, strategies = solve_matrix_games(plain.policy.joint_q(plain_q[0]).double())
    assert (strategies[:, 0] - 0.5).abs().max().item() < 0.2


def test_the_head_probe_reads_the_best_response_to_the_model() -> None:
    """A model certain of column 0 and a game blind to the opponent but for column 0 pushed
    down by a constant: the probe's V is row values against column 0 (the model's
    expectation), p(v*) the share of decisions the opponent flew column 0, and the margin
    of the reply flown over V that constant wherever it flew column 1."""
    from benchmark.matches.head_probe import best_response_games

    shift = 5.0
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), minimax=True, opponent_model=True,
                    lstm_hidden_size=8, fc_before=(8,), fc_after=(8,), seed=0, device="cpu")
    _lower_column_0(model, shift)
    head, n_joint = model.q_net.head, model.policy.n_joint
    with th.no_grad():
        head.weight[n_joint:] = 0.0
        head.bias[n_joint:] = th.tensor([20.0, 0.0])  # p(column 0) = 1 - 2e-9
    probe, flown = _probe_pennies(model)
    column_0 = float(np.mean(flown == 0))
    assert 0.0 < column_0 < 1.0
    assert probe.decisions == len(flown)
    assert probe.reply_probability == pytest.approx(column_0, abs=1e-6)
    assert probe.top_probability == 1.0 and probe.acts_best_response == 1.0
    # V assumes column 0, the lowest: a reply of column 1 sits `shift` above it
    assert probe.actual_margin == pytest.approx(shift * (1.0 - column_0), rel=1e-4)
    assert probe.actual_is_best_reply == pytest.approx(column_0)
    games = th.tensor([[[1.0, 3.0], [2.0, 0.0]]], dtype=th.float64)
    values, strategies = best_response_games(games, th.tensor([[0.25, 0.75]], dtype=th.float64))
    assert values.tolist() == [2.5] and strategies.tolist() == [[1.0, 0.0]]


def _uniform_model(**kwargs: Any) -> LSTMDQN:
    return LSTMDQN("MlpLstmPolicy", BiasedPennies(), minimax=True, uniform_reply=True,
                   n_opponent_actions=2, lstm_hidden_size=8, fc_before=(8,), fc_after=(8,),
                   device="cpu", **kwargs)


def test_a_uniform_reply_acts_and_bootstraps_on_the_mean_over_replies() -> None:
    """``max_u mean_v Q(o, u, v)``: the row with the best average, not the maximin's row."""
    model = _uniform_model()
    assert model.policy.n_outputs == 4 and model.policy.best_responds
    # rows (3, -1) and (0.5, 0.5): the maximin takes row 1 (worth 0.5), the mean row 0 (1.0)
    game = th.tensor([[3.0, -1.0, 0.5, 0.5]])
    th.testing.assert_close(model.policy.expected_q(game), th.tensor([[1.0, 0.5]]))
    assert model.policy.select_actions(game, deterministic=True).tolist() == [0]
    values, _ = solve_matrix_games(model.policy.joint_q(game).double())
    assert values.tolist() == [0.5]
    q_next = th.stack([game, th.tensor([[0.0, 0.0, 2.0, -1.0]])], dim=1)  # (1, 2, 4)
    th.testing.assert_close(model._next_values(q_next, None), th.tensor([[1.0, 0.5]]))
    model.double_q = True  # the online values pick u (row 1 both times), the target's value it
    online = th.tensor([[[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 1.0, 1.0]]])
    th.testing.assert_close(model._next_values(q_next, online), th.tensor([[0.5, 0.5]]))


def test_a_uniform_reply_and_an_auxiliary_model_refuse_what_they_cannot_mean() -> None:
    with pytest.raises(ValueError, match="uniform_reply is only used with minimax=True"):
        LSTMDQN("MlpLstmPolicy", BiasedPennies(), uniform_reply=True)
    with pytest.raises(ValueError, match="and no opponent_model"):
        _uniform_model(opponent_model=True)
    with pytest.raises(ValueError, match="uniform_reply needs the minimax head"):
        RecurrentQPolicy(BiasedPennies.observation_space, spaces.Discrete(2), lambda _: 1e-3,
                         n_opponent_actions=2, minimax=False, opponent_model=True,
                         uniform_reply=True)
    with pytest.raises(ValueError, match="only used with minimax or opponent_model"):
        RecurrentQPolicy(BiasedPennies.observation_space, spaces.Discrete(2), lambda _: 1e-3,
                         n_opponent_actions=2, minimax=False)


def test_an_auxiliary_model_leaves_acting_and_targets_to_the_own_action_values() -> None:
    """Without the head the outputs are ``|U|`` Q-values then ``|V|`` logits; the logits,
    however large, are never an action or a bootstrapped value."""
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True, lstm_hidden_size=8,
                    fc_before=(8,), fc_after=(8,), device="cpu")
    policy = model.policy
    assert not policy.minimax and not policy.best_responds
    assert policy.n_outputs == 2 + 2 and model.replay_buffer.n_opponent_actions == 2
    q = th.tensor([[[0.3, 0.7, 50.0, -50.0], [0.9, 0.1, -50.0, 50.0]]])
    assert policy.select_actions(q[0], deterministic=True).tolist() == [1, 0]
    th.testing.assert_close(model._next_values(q, None), th.tensor([[0.7, 0.9]]))
    model.double_q = True
    online = th.tensor([[[1.0, 0.0, 0.0, 9.0], [0.0, 1.0, 9.0, 0.0]]])
    th.testing.assert_close(model._next_values(q, online), th.tensor([[0.3, 0.1]]))


def test_an_auxiliary_model_learns_the_opponent_beside_the_plain_values(tmp_path: Any) -> None:
    """The cross-entropy trains the logits to the opponent's 80/20 while the Q-values learn
    the rounds' payoffs (row 0 worth 0.6, row 1 -0.6 in the last round); a saved model
    loads back with the same head."""
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True, learning_starts=200,
                    learning_rate=3e-3, batch_size=32, train_freq=4, sequence_length=2,
                    gamma=GAMMA, exploration_fraction=0.3, lstm_hidden_size=16,
                    fc_before=(16,), fc_after=(16,), seed=0, device="cpu")
    model.learn(2000)
    states = th.tensor([[[0.0], [0.5]]])
    with th.no_grad():
        q, _ = model.q_net(states)
    probabilities = th.softmax(model.policy.opponent_logits(q[0]), dim=-1)
    np.testing.assert_allclose(probabilities[:, 0].numpy(), [BIAS, BIAS], atol=0.1)
    np.testing.assert_allclose(model.policy.own_q(q[0])[1].numpy(), [0.6, -0.6], atol=0.25)
    model.save(tmp_path / "aux")
    loaded = LSTMDQN.load(tmp_path / "aux", device="cpu")
    assert not loaded.policy.minimax and loaded.policy.opponent_model
    with th.no_grad():
        th.testing.assert_close(loaded.q_net(states)[0], q.unsqueeze(0)[0])


def test_the_head_probe_reads_a_uniform_reply_and_an_auxiliary_model() -> None:
    """A uniform-reply head whose game is blind to the opponent but for column 0 pushed down
    by a constant values a state at the rows' best mean, ``shift / 2`` below column 1 and
    above column 0; an auxiliary model without the head is probed as a plain learner."""
    from benchmark.matches.head_probe import probe_head

    shift = 4.0
    model = _uniform_model(seed=0)
    _lower_column_0(model, shift)
    probe, flown = _probe_pennies(model)
    column_0 = float(np.mean(flown == 0))
    assert 0.0 < column_0 < 1.0
    assert probe.top_probability == 1.0 and math.isnan(probe.reply_probability)
    assert not probe.maximin  # V is a best response's value: a reply can fall below it
    assert probe.actual_margin == pytest.approx(shift / 2 * (1.0 - 2.0 * column_0), rel=1e-4)
    auxiliary = LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True,
                        lstm_hidden_size=8, fc_before=(8,), fc_after=(8,), seed=0, device="cpu")
    plain = probe_head(auxiliary, _pennies_rounds, rounds=10)
    assert math.isnan(plain.top_probability) and math.isnan(plain.reply_probability)
    assert plain.decisions == 20


def test_the_model_weight_scales_its_cross_entropy_in_the_loss() -> None:
    """The loss is the TD error plus ``opponent_model_weight`` times the model's
    cross-entropy: affine in the weight, with a slope near ``ln 2`` for an untrained model
    of two replies (its logits start near equal)."""
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True, learning_starts=1000,
                    sequence_length=2, lstm_hidden_size=8, fc_before=(8,), fc_after=(8,),
                    seed=0, device="cpu")
    model.learn(60)
    samples = model.replay_buffer.sample(16)

    def loss(weight: float) -> float:
        model.opponent_model_weight = weight
        with th.no_grad():
            return float(model.sequence_loss(samples))

    slope = (loss(1.0) - loss(0.5)) / 0.5
    assert (loss(2.0) - loss(1.0)) == pytest.approx(slope, rel=1e-5)
    assert slope == pytest.approx(math.log(2.0), abs=0.1)


def test_the_model_weight_refuses_what_it_cannot_mean() -> None:
    for weight in (0.0, -1.0, math.inf, math.nan, True, "1"):
        with pytest.raises(ValueError, match="opponent_model_weight=.*allowed values: finite"):
            LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model=True,
                    opponent_model_weight=weight)
    with pytest.raises(ValueError, match="opponent_model_weight is only used with opponent_model"):
        LSTMDQN("MlpLstmPolicy", BiasedPennies(), opponent_model_weight=0.5)
    model = LSTMDQN("MlpLstmPolicy", BiasedPennies(), minimax=True, opponent_model=True,
                    opponent_model_weight=0.25, lstm_hidden_size=8, fc_before=(8,),
                    fc_after=(8,), device="cpu")
    assert model.opponent_model_weight == 0.25 and model.policy.best_responds
