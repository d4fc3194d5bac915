"""The factored joint-action head (``joint_head="factored"``): the same 7 x 7 game layout,
built from state, own-action, reply and low-rank interaction terms, so that one decision's
TD error moves every entry of the game (the full head moves one output).

Checked against closed forms (the composition, the additive game's pure saddle point, the
gradient's reach), through both algorithm families (build, save/load, seeded
reproducibility, config validation) and, marked slow, on a 3 x 2 game (exactly additive plus
rank 1) whose maximin equilibrium it must learn.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import torch as th
from gymnasium import spaces

import algos
from algos.lstm_dqn import LSTMDQN
from algos.minimax import as_matrix, solve_matrix_games
from algos.minimax_dqn import FactoredJointQNetwork, MinimaxDQN
from algos.policies.factored_joint import JOINT_HEADS, FactoredJointHead
from algos.policies.recurrent_q import RecurrentQPolicy
from tests.test_minimax_head import (
    EQUILIBRIA,
    GAMMA,
    HORIZON,
    LEARN,
    THREE_BY_TWO,
    RepeatedMatrixGame,
    all_states,
)

SMALL_LSTM: dict[str, Any] = dict(lstm_hidden_size=8, fc_before=(8,), fc_after=(8,),
                                  device="cpu")


def _composed(head: FactoredJointHead, features: th.Tensor) -> th.Tensor:
    """``V + A_u + B_v + sum_k P_ku R_kv`` from the head's terms, ``(batch, m, n)``."""
    value, own, opp, p, q, _ = head.terms(features)
    interaction = (p.unsqueeze(-1) * q.unsqueeze(-2)).sum(dim=-3)
    return value.unsqueeze(-1) + own.unsqueeze(-1) + opp.unsqueeze(-2) + interaction


def test_outputs_are_the_composed_game_in_the_joint_layout_then_the_extra_outputs() -> None:
    th.manual_seed(0)
    head = FactoredJointHead(5, 3, 4, rank=2, n_extra=2)
    features = th.randn(6, 5)
    out = head(features)
    assert out.shape == (6, 3 * 4 + 2)
    th.testing.assert_close(as_matrix(out[:, :12], 3, 4), _composed(head, features))
    value, own, opp, *_ , extra = head.terms(features)
    th.testing.assert_close(out[:, 12:], extra)
    # own-action and reply terms are mean-zero, so V is the game's mean payoff (the
    # interaction adds its own mean)
    th.testing.assert_close(own.mean(dim=-1), th.zeros(6), atol=1e-6, rtol=0)
    th.testing.assert_close(opp.mean(dim=-1), th.zeros(6), atol=1e-6, rtol=0)
    rank_0 = FactoredJointHead(5, 3, 4, rank=0)
    th.testing.assert_close(as_matrix(rank_0(features), 3, 4).mean(dim=(-2, -1)),
                            rank_0.terms(features)[0].squeeze(-1))


def test_an_additive_game_has_a_pure_saddle_point_at_the_best_own_term() -> None:
    """Rank 0: ``max_x min_v`` is ``V + max_u A_u + min_v B_v``, played purely."""
    th.manual_seed(1)
    head = FactoredJointHead(4, 7, 7, rank=0)
    features = th.randn(32, 4)
    with th.no_grad():
        games = as_matrix(head(features), 7, 7).double()
        value, own, opp, *_ = head.terms(features)
    values, strategies = solve_matrix_games(games)
    expected = (value.squeeze(-1) + own.max(dim=-1).values + opp.min(dim=-1).values).double()
    th.testing.assert_close(values, expected, atol=1e-5, rtol=0)
    th.testing.assert_close(strategies.argmax(dim=-1), own.argmax(dim=-1))
    assert th.allclose(strategies.max(dim=-1).values, th.ones(32, dtype=th.float64))


def test_rank_one_holds_matching_pennies_whose_maximin_is_mixed() -> None:
    head = FactoredJointHead(1, 2, 2, rank=1)
    with th.no_grad():
        head.linear.weight.zero_()
        # outputs: V, A(2), B(2), P(1 x 2), R(1 x 2); P = R = (1, -1) from the bias
        head.linear.bias.copy_(th.tensor([0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 1.0, -1.0]))
        game = as_matrix(head(th.zeros(1, 1)), 2, 2)
    th.testing.assert_close(game[0], th.tensor([[1.0, -1.0], [-1.0, 1.0]]))
    value, strategy = solve_matrix_games(game.double())
    assert value.item() == pytest.approx(0.0, abs=1e-9)
    th.testing.assert_close(strategy[0], th.tensor([0.5, 0.5], dtype=th.float64))


@pytest.mark.parametrize("factored", [False, True])
def test_one_decisions_error_moves_every_entry_only_when_factored(factored: bool) -> None:
    """One gradient step on the TD error of joint action (u, v) = (2, 5): the full linear
    head changes that output alone; the factored head changes all 49."""
    th.manual_seed(2)
    head: th.nn.Module = (FactoredJointHead(16, 7, 7, rank=1) if factored
                          else th.nn.Linear(16, 49))
    features = th.randn(1, 16)
    before = head(features).detach()
    loss = (head(features)[0, 2 * 7 + 5] - 10.0) ** 2
    loss.backward()
    with th.no_grad():
        for parameter in head.parameters():
            parameter -= 0.01 * parameter.grad
    moved = (head(features).detach() - before).abs()[0] > 1e-6
    assert bool(moved[2 * 7 + 5])
    assert int(moved.sum()) == (49 if factored else 1)


def test_bad_head_choices_name_the_allowed_values() -> None:
    env = RepeatedMatrixGame(THREE_BY_TWO)
    assert JOINT_HEADS == ("full", "factored")
    with pytest.raises(ValueError, match=r"joint_head='low_rank'; allowed values: \('full', "):
        MinimaxDQN("MlpPolicy", env, joint_head="low_rank")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="joint_rank=-1; allowed values: integers >= 0"):
        LSTMDQN("MlpLstmPolicy", env, minimax=True, joint_head="factored", joint_rank=-1,
                **SMALL_LSTM)
    with pytest.raises(ValueError, match="joint_head='factored' is only used with minimax"):
        LSTMDQN("MlpLstmPolicy", env, joint_head="factored", **SMALL_LSTM)
    with pytest.raises(ValueError, match="needs n_opponent_actions"):
        RecurrentQPolicy(env.observation_space, spaces.Discrete(3), lambda _: 1e-3,
                         joint_head="factored")
    with pytest.raises(ValueError, match="allowed with this policy: 'full'"):
        algos.build("dueling_dqn", env, minimax=True, joint_head="factored")


def test_feed_forward_head_trains_reproducibly_and_round_trips(tmp_path: Path) -> None:
    short = {**LEARN, "learning_starts": 50}
    runs = []
    for _ in range(2):
        model = algos.build("ddqn", RepeatedMatrixGame(THREE_BY_TWO), minimax=True,
                            n_opponent_actions=2, joint_head="factored", joint_rank=1, **short)
        model.learn(150)
        runs.append([p.detach().clone() for p in model.policy.parameters()])
    for first, second in zip(*runs, strict=True):
        assert th.equal(first, second)
    assert isinstance(model.q_net, FactoredJointQNetwork)
    assert isinstance(model.q_net_target, FactoredJointQNetwork)
    assert model.policy.q_matrix(all_states()).shape == (HORIZON, 3, 2)
    model.save(tmp_path / "factored.zip")
    loaded = type(model).load(tmp_path / "factored.zip", device="cpu")
    assert isinstance(loaded.q_net, FactoredJointQNetwork)
    assert (loaded.joint_head, loaded.joint_rank) == ("factored", 1)
    th.testing.assert_close(loaded.policy.q_matrix(all_states()),
                            model.policy.q_matrix(all_states()))


def test_recurrent_head_trains_reproducibly_and_round_trips(tmp_path: Path) -> None:
    learn: dict[str, Any] = dict(minimax=True, n_opponent_actions=2, joint_head="factored",
                                 joint_rank=1, learning_starts=20, batch_size=8, train_freq=4,
                                 sequence_length=2, seed=0, **SMALL_LSTM)
    runs = []
    for _ in range(2):
        model = LSTMDQN("MlpLstmPolicy", RepeatedMatrixGame(THREE_BY_TWO), **learn)
        model.learn(80)
        runs.append([p.detach().clone() for p in model.policy.parameters()])
    for first, second in zip(*runs, strict=True):
        assert th.equal(first, second)
    assert isinstance(model.q_net.head, FactoredJointHead)
    assert model.q_net.head.rank == 1 and model.policy.n_outputs == 6
    model.save(tmp_path / "factored_lstm.zip")
    loaded = LSTMDQN.load(tmp_path / "factored_lstm.zip", device="cpu")
    assert isinstance(loaded.q_net.head, FactoredJointHead)
    states = all_states().unsqueeze(0)
    with th.no_grad():
        th.testing.assert_close(loaded.q_net(states)[0], model.q_net(states)[0])
    # with an opponent model its logits follow the game, as with the full head
    modelled = LSTMDQN("MlpLstmPolicy", RepeatedMatrixGame(THREE_BY_TWO), opponent_model=True,
                       **learn)
    assert modelled.q_net(states)[0].shape == (1, HORIZON, 3 * 2 + 2)


def test_a_run_config_takes_the_head_and_refuses_an_unknown_one() -> None:
    from benchmark.experiments.configs import (
        ConfigError,
        load_experiment,
        load_hyperparams,
        load_profile,
        resolve_run,
    )

    experiment = load_experiment("ablations")
    args = (experiment, "lstm_dqn_her", "fig9c", 0, "smoke", load_profile("smoke"),
            load_hyperparams())
    config = resolve_run(*args, variant="combined_postures_easy_first_n8_seq20_energy_factored")
    assert config.hyperparams["joint_head"] == "factored"
    assert config.hyperparams["joint_rank"] == 1 and config.minimax
    with pytest.raises(ConfigError, match="joint_head"):
        resolve_run(*args, overrides={"joint_head": "low_rank"})


@pytest.mark.slow
def test_the_factored_head_learns_the_maximin_equilibrium_of_a_3x2_game() -> None:
    """Any m x 2 game is additive plus rank 1, so the factored head can hold it exactly."""
    payoff, equilibrium, value = EQUILIBRIA["three_by_two"]
    model = algos.build("ddqn", RepeatedMatrixGame(payoff), minimax=True, n_opponent_actions=2,
                        joint_head="factored", joint_rank=1, **LEARN)
    model.learn(700)
    with th.no_grad():
        learned_values, strategies = model.policy.maximin(all_states())
    expected = th.tensor(equilibrium, dtype=th.float32).expand(HORIZON, -1)
    assert (strategies - expected).abs().max().item() <= 0.05
    th.testing.assert_close(learned_values, th.tensor([value * (1 + GAMMA), value]),
                            atol=0.05, rtol=0)
