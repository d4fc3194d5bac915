"""The TD losses: Huber's gradient is bounded by 1, the paper's squared loss grows with the
error; the feed-forward train loop and the recurrent one use the loss they are given."""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch as th
from stable_baselines3.common.type_aliases import ReplayBufferSamples

import algos
from algos.ddqn import DDQN
from algos.losses import td_loss


@pytest.mark.parametrize(("loss", "value", "slope"), [("huber", 99.5, 1.0), ("mse", 5000.0, 100.0)])
def test_a_large_error_pulls_as_each_loss_says(loss: str, value: float, slope: float) -> None:
    predicted = th.zeros(1, requires_grad=True)
    result = td_loss(predicted, th.full((1,), 100.0), loss)
    result.backward()
    assert result.item() == pytest.approx(value)
    assert predicted.grad is not None and predicted.grad.item() == pytest.approx(-slope)


def test_per_element_losses_average_to_the_mean() -> None:
    predicted, targets = th.tensor([0.0, 1.0, 5.0]), th.tensor([0.5, -2.0, 5.0])
    for loss in ("huber", "mse"):
        per_element = td_loss(predicted, targets, loss, reduction="none")
        assert per_element.shape == (3,)
        assert per_element.mean().item() == pytest.approx(td_loss(predicted, targets, loss).item())


@pytest.mark.parametrize("loss", ["huber", "mse"])
def test_double_dqn_trains_on_the_loss_it_is_given(loss: str) -> None:
    model = DDQN("MlpPolicy", gym.make("CartPole-v1"), loss=loss, learning_starts=0,
                 batch_size=4, policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    model.learn(8)
    generator = th.Generator().manual_seed(1)
    batch = ReplayBufferSamples(
        observations=th.randn(4, 4, generator=generator),
        actions=th.tensor([[0], [1], [1], [0]]),
        next_observations=th.randn(4, 4, generator=generator),
        dones=th.tensor([[0.0], [1.0], [0.0], [0.0]]),
        rewards=th.tensor([[100.0], [-100.0], [0.5], [0.0]]),
    )
    with th.no_grad():
        next_values = model.next_state_values(batch.next_observations)
        targets = batch.rewards + (1 - batch.dones) * model.gamma * next_values
        taken = model.q_net(batch.observations).gather(1, batch.actions)
        error = taken - targets
    expected = (0.5 * error**2).mean() if loss == "mse" else th.nn.functional.smooth_l1_loss(
        taken, targets)
    model.replay_buffer.sample = lambda *args, **kwargs: batch  # type: ignore[method-assign]
    model.train(gradient_steps=1, batch_size=4)
    assert model.logger.name_to_value["train/loss"] == pytest.approx(expected.item(), rel=1e-6)


def test_an_unknown_loss_is_named() -> None:
    with pytest.raises(ValueError, match=r"loss='l1'; allowed values: \('huber', 'mse'\)"):
        DDQN("MlpPolicy", gym.make("CartPole-v1"), loss="l1", device="cpu")


def test_sb3s_own_dqn_has_no_loss_switch() -> None:
    with pytest.raises(ValueError, match=r"unknown hyperparameter\(s\) \['loss'\]"):
        algos.check_hyperparameters("dqn", algos.ALGOS["dqn"].algorithm_class(False),
                                    {"loss": "mse"})
    algos.check_hyperparameters("ddqn", algos.ALGOS["ddqn"].algorithm_class(False),
                                {"loss": "mse"})
    algos.check_hyperparameters("dqn", algos.ALGOS["dqn"].algorithm_class(True),
                                {"loss": "mse"})
