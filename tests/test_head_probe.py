"""The head probe against games whose answers are known: a head blind to the opponent's
action is pure and loses nothing to the worst case; one column pushed down by a constant is
the only best reply, and the probe's margins are that constant wherever the opponent flew
something else. Recurrent and feed-forward heads alike."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch as th
from gymnasium.vector import AutoresetMode

import algos
from benchmark.matches.head_probe import discounted_returns, play_rounds, probe_head
from envs.dogfight_env import DogfightEnv
from envs.scenario import apply_overrides, load_scenario
from envs.vector_env import DogfightVectorEnv

th.set_num_threads(1)
N_ACTIONS = 7
ROUNDS = 3
PHANTOM = 50.0  # subtracted from one opponent column of every row


def _scenario() -> Any:
    return apply_overrides(load_scenario("fig9c"), {"timing.max_time_s": 40.0})


def _make_env(n: int) -> DogfightVectorEnv:
    return DogfightVectorEnv(num_envs=n, scenario=_scenario(), opponent="expert",
                             autoreset_mode=AutoresetMode.DISABLED)


def _model(algo: str) -> Any:
    env = DogfightEnv(scenario=_scenario(), opponent="expert")
    if algo == "lstm_dqn":
        return algos.build(algo, env, minimax=True, fc_before=(16,), lstm_hidden_size=16,
                           fc_after=(16,), seed=0, device="cpu")
    return algos.build(algo, env, minimax=True, policy_kwargs={"net_arch": [16]}, seed=0,
                       device="cpu")


def _output_layer(model: Any) -> th.nn.Linear:
    net = model.policy.q_net
    layer = net.head if hasattr(net, "head") else net.q_net[-1]
    assert layer.out_features == N_ACTIONS * N_ACTIONS
    return layer


def _blind_to_the_opponent(model: Any) -> Any:
    """Every output ``u * 7 + v`` copies output ``u * 7``: ``Q(s, u, v)`` ignores ``v``."""
    layer = _output_layer(model)
    with th.no_grad():
        rows = th.arange(N_ACTIONS) * N_ACTIONS
        layer.weight.copy_(layer.weight[rows].repeat_interleave(N_ACTIONS, dim=0))
        layer.bias.copy_(layer.bias[rows].repeat_interleave(N_ACTIONS))
    return model


def test_discounted_returns_match_the_closed_form() -> None:
    returns = discounted_returns(np.array([1.0, 1.0, 1.0]), 0.5, bootstrap=8.0)
    np.testing.assert_allclose(returns, [1 + 0.5 + 0.25 + 0.125 * 8, 1 + 0.5 + 0.25 * 8,
                                         1 + 0.5 * 8])


@pytest.mark.parametrize("algo", ["lstm_dqn", "ddqn"])
def test_a_head_blind_to_the_opponent_loses_nothing_to_the_worst_case(algo: str) -> None:
    probe = probe_head(_blind_to_the_opponent(_model(algo)), _make_env, rounds=ROUNDS)
    assert probe.decisions >= ROUNDS
    assert probe.top_probability == 1.0 and probe.mixed_share == 0.0
    assert probe.actual_is_best_reply == 1.0 and probe.acts_best_response == 1.0
    assert probe.actual_margin == pytest.approx(0.0, abs=1e-9)
    assert probe.best_response_gain == pytest.approx(0.0, abs=1e-9)
    assert probe.value_spread > 0.0


@pytest.mark.parametrize("algo", ["lstm_dqn", "ddqn"])
def test_a_phantom_column_is_the_reply_the_value_assumes(algo: str) -> None:
    model = _blind_to_the_opponent(_model(algo))
    env = _make_env(ROUNDS)
    flown = np.concatenate([r.opponent_actions for r in play_rounds(model, env, ROUNDS, 0)])
    env.close()
    phantom = int(np.bincount(flown, minlength=N_ACTIONS).argmax())  # the expert's favourite
    other = float(np.mean(flown != phantom))
    assert 0.0 < other < 1.0, "the expert should fly more than one manoeuvre"
    with th.no_grad():
        _output_layer(model).bias[phantom::N_ACTIONS] -= PHANTOM
    probe = probe_head(model, _make_env, rounds=ROUNDS)
    # the constant shift leaves the strategy and so the rounds as they were
    assert probe.decisions == len(flown)
    assert probe.top_probability == 1.0
    assert probe.actual_is_best_reply == pytest.approx(1.0 - other)
    assert probe.actual_margin == pytest.approx(PHANTOM * other, rel=1e-5)
    assert probe.best_response_gain == pytest.approx(PHANTOM * other, rel=1e-5)
    assert probe.acts_best_response == 1.0


@pytest.mark.parametrize("algo", ["lstm_dqn", "ddqn"])
def test_without_the_head_the_value_is_read_against_the_discounted_return(algo: str) -> None:
    """A constant network values every state at C: the gap is the mean discounted return,
    bootstrapped by C where the time limit cut a round off, minus C."""
    constant = 3.0
    env = DogfightEnv(scenario=_scenario(), opponent="expert")
    kwargs: dict[str, Any] = ({"fc_before": (16,), "lstm_hidden_size": 16, "fc_after": (16,)}
                              if algo == "lstm_dqn" else {"policy_kwargs": {"net_arch": [16]}})
    model = algos.build(algo, env, gamma=0.9, seed=0, device="cpu", **kwargs)
    net = model.policy.q_net
    layer = net.head if hasattr(net, "head") else net.q_net[-1]
    with th.no_grad():
        layer.weight.zero_()
        layer.bias.fill_(constant)
    played = play_rounds(model, _make_env(ROUNDS), ROUNDS, 0)
    returns = np.concatenate([discounted_returns(r.rewards, 0.9, 0.0 if r.terminated
                                                 else constant) for r in played])
    probe = probe_head(model, _make_env, rounds=ROUNDS)
    assert probe.decisions == len(returns)
    assert probe.return_gap == pytest.approx(returns.mean() - constant, rel=1e-6)
    assert probe.value_spread == 0.0 and np.isnan(probe.return_correlation)
    assert np.isnan(probe.top_probability) and np.isnan(probe.actual_margin)


@pytest.mark.parametrize("algo", ["lstm_dqn", "ddqn"])
def test_a_factored_head_without_reply_terms_is_blind_to_the_opponent(algo: str) -> None:
    """``joint_head="factored"`` with its reply and interaction terms zeroed: Q(s, u, v) =
    V + A(s, u) for every v, read by the probe as the full head blind to the opponent."""
    env = DogfightEnv(scenario=_scenario(), opponent="expert")
    kwargs: dict[str, Any] = ({"fc_before": (16,), "lstm_hidden_size": 16, "fc_after": (16,)}
                              if algo == "lstm_dqn" else {"policy_kwargs": {"net_arch": [16]}})
    model = algos.build(algo, env, minimax=True, joint_head="factored", joint_rank=1, seed=0,
                        device="cpu", **kwargs)
    net = model.policy.q_net
    head = net.head if hasattr(net, "head") else net.q_net[-1]
    with th.no_grad():  # outputs: V, A (7), then B (7), P (7), R (7)
        head.linear.weight[1 + N_ACTIONS:] = 0.0
        head.linear.bias[1 + N_ACTIONS:] = 0.0
    probe = probe_head(model, _make_env, rounds=ROUNDS)
    assert probe.top_probability == 1.0 and probe.mixed_share == 0.0
    assert probe.actual_is_best_reply == 1.0 and probe.acts_best_response == 1.0
    assert probe.actual_margin == pytest.approx(0.0, abs=1e-6)
    assert probe.value_spread > 0.0
