"""LSTM-DQN mechanics: carried state, unrolled target, minimax, save/load, seeding, SB3 glue."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import algos.lstm_dqn as lstm_dqn_module
from algos.lstm_dqn import LSTMDQN, n_step_sequence_targets
from algos.minimax import solve_matrix_games

th.set_num_threads(1)

SMALL_NET: dict[str, Any] = {"lstm_hidden_size": 16, "fc_before": (16,), "fc_after": (16,)}


class Countdown(gym.Env):
    """Observations are noisy and step-dependent; 3 actions; episodes of random length."""

    def __init__(self, opponent: bool = False) -> None:
        self.observation_space = spaces.Box(-5, 5, (3,), np.float32)
        self.action_space = spaces.Discrete(3)
        self.opponent = opponent

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        super().reset(seed=seed)
        self.t, self.length = 0, int(self.np_random.integers(3, 9))
        return self._obs(), {}

    def _obs(self) -> np.ndarray:
        noise = self.np_random.normal(size=2).astype(np.float32)
        return np.array([self.t / 10, *noise], np.float32)

    def step(self, action: int) -> tuple:
        self.t += 1
        opp = int(self.np_random.integers(3))
        # rock-paper-scissors payoff against a uniformly random opponent
        reward = float([[0, -1, 1], [1, 0, -1], [-1, 1, 0]][int(action)][opp])
        info = {"opponent_action": opp} if self.opponent else {}
        return self._obs(), reward, self.t >= self.length, False, info


def _model(n_envs: int = 1, seed: int = 0, opponent: bool = False, **kwargs: Any) -> LSTMDQN:
    env = make_vec_env(lambda: Countdown(opponent), n_envs=n_envs, seed=seed)
    params: dict[str, Any] = {
        "sequence_length": 5,
        "learning_starts": 50,
        "batch_size": 16,
        "buffer_size": 2000,
        "train_freq": 4,
        "target_update_interval": 100,
        "seed": seed,
        "device": "cpu",
        **SMALL_NET,
        **kwargs,
    }
    return LSTMDQN("MlpLstmPolicy", env, **params)


def _params(model: LSTMDQN) -> list[th.Tensor]:
    return [p.detach().clone() for p in model.q_net.parameters()]


def test_predict_carries_the_state_and_resets_it_at_episode_start() -> None:
    model = _model(n_envs=2)
    obs = np.random.default_rng(0).normal(size=(2, 3)).astype(np.float32)
    state = None
    for _ in range(3):
        _, state = model.predict(obs, state, deterministic=True)
    assert np.abs(state[0]).sum() > 0
    _, fresh = model.predict(obs, None, deterministic=True)
    _, carried = model.predict(obs, state, np.array([False, False]), deterministic=True)
    _, mixed = model.predict(obs, state, np.array([True, False]), deterministic=True)
    for i in range(2):  # h and c
        np.testing.assert_array_equal(mixed[i][:, 0], fresh[i][:, 0])
        np.testing.assert_array_equal(mixed[i][:, 1], carried[i][:, 1])
        assert not np.allclose(carried[i][:, 0], fresh[i][:, 0])


def test_rollouts_reset_the_state_at_episode_start_and_store_it() -> None:
    model = _model(initial_state="stored", burn_in=2, state_stride=1, learning_starts=40)
    model.learn(300)
    buffer = model.replay_buffer
    written = int(buffer.env_rows_written[0])
    rows = np.arange(written)
    at_start = buffer.is_transition[rows, 0] & (buffer.position_in_episode[rows, 0] == 0)
    later = buffer.is_transition[rows, 0] & (buffer.position_in_episode[rows, 0] > 0)
    states = np.abs(buffer.lstm_states[rows, 0].astype(np.float32)).sum(axis=(1, 2))
    assert at_start.sum() > 10 and np.all(states[at_start] == 0)
    assert np.all(states[later] > 0)
    assert model.num_timesteps == 300 and model._n_updates > 0


def test_fused_training_unroll_equals_step_by_step_acting() -> None:
    model = _model()
    obs = th.randn(4, 6, 3)
    with th.no_grad():
        q_fused, _ = model.q_net(model.policy.features(obs, 2))
    state = None
    h = c = th.zeros(1, 4, 16)
    for t in range(6):
        with th.no_grad():
            q_t, (h, c) = model.q_net(obs[:, t : t + 1], (h, c))
        th.testing.assert_close(q_t[:, 0], q_fused[:, t])
        actions, state = model.policy.predict(obs[:, t].numpy(), state, np.zeros(4, bool), True)
        np.testing.assert_allclose(state[0], h.numpy(), rtol=1e-6, atol=1e-6)
        np.testing.assert_array_equal(actions, q_fused[:, t].argmax(-1).numpy())


def test_targets_unroll_the_target_network_over_the_same_sequence() -> None:
    model = _model(gamma=0.9)
    model.learn(200)
    with th.no_grad():
        for p in model.q_net_target.parameters():
            p.add_(0.3 * th.randn_like(p))
    samples = model.replay_buffer.sample(32)
    targets = model.sequence_targets(samples)
    with th.no_grad():
        q_target, _ = model.q_net_target(samples.observations)  # zero state, o_0 .. o_L
        expected = samples.rewards + 0.9 * (1 - samples.terminated) * q_target[:, 1:].max(-1).values
        # the online network would give something else
        q_online, _ = model.q_net(samples.observations)
        online = samples.rewards + 0.9 * (1 - samples.terminated) * q_online[:, 1:].max(-1).values
    th.testing.assert_close(targets, expected)
    assert not th.allclose(targets, online)
    # the unrolled target differs from evaluating each next observation from a zero state
    with th.no_grad():
        per_step, _ = model.q_net_target(samples.observations[:, 1:].reshape(-1, 1, 3))
    assert not th.allclose(q_target[:, 1:].reshape(-1, 3), per_step[:, 0])


def _n_step_by_hand(rewards: np.ndarray, terminated: np.ndarray, mask: np.ndarray,
                    values: np.ndarray, gamma: float, n: int) -> np.ndarray:
    """The n-step return of every step, one step at a time."""
    batch, length = rewards.shape
    out = np.zeros((batch, length))
    for b in range(batch):
        for t in range(length):
            if not mask[b, t]:
                continue
            total, k = 0.0, 0
            while True:
                total += gamma**k * rewards[b, t + k]
                if terminated[b, t + k]:
                    break
                at_end = t + k + 1 == length or not mask[b, t + k + 1]
                if k + 1 == n or at_end:
                    total += gamma ** (k + 1) * values[b, t + k]
                    break
                k += 1
            out[b, t] = total
    return out


def _double_q_next_values(model: LSTMDQN, samples: Any) -> tuple[th.Tensor, th.Tensor]:
    """The online network's Q of ``o_<=t+1`` and, by hand, the double-Q value of each next
    observation: the target network's Q of the online network's best action."""
    with th.no_grad():
        q_online, _ = model.q_net(samples.observations)
        q_target, _ = model.q_net_target(samples.observations)
    best = q_online[:, 1:].argmax(-1, keepdim=True)
    return q_online[:, 1:], q_target[:, 1:].gather(-1, best).squeeze(-1)


def test_n_step_targets_of_a_hand_solved_sequence() -> None:
    rewards = th.tensor([[1.0, 2.0, 3.0, 4.0]])
    values = th.tensor([[10.0, 20.0, 30.0, 40.0]])  # V(o_1) .. V(o_4)
    mask = th.tensor([[1.0, 1.0, 1.0, 0.0]])  # the episode's last step is the third
    ended = th.tensor([[0.0, 0.0, 1.0, 0.0]])
    kept_on = th.zeros(1, 4)  # the same episode truncated there (a time limit)
    # t0: 1 + .5 * 2 + .25 V(o_2); t1: 2 + .5 * 3, nothing after the end; t2: 3
    th.testing.assert_close(n_step_sequence_targets(rewards, ended, mask, values, 0.5, 2),
                            th.tensor([[7.0, 3.5, 3.0, 0.0]]))
    # truncated: the final observation's value is the bootstrap, t2 bootstraps at once
    th.testing.assert_close(n_step_sequence_targets(rewards, kept_on, mask, values, 0.5, 2),
                            th.tensor([[7.0, 11.0, 18.0, 0.0]]))
    # a sequence that runs on bootstraps from its last observation, whatever n is
    full = th.ones(1, 4)
    th.testing.assert_close(n_step_sequence_targets(rewards, kept_on, full, values, 0.5, 9),
                            th.tensor([[1 + 1 + 0.75 + 0.5 + 2.5, 2 + 1.5 + 1 + 5,
                                        3 + 2 + 10, 4 + 20.0]]))


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_n_step_targets_equal_the_sum_step_by_step(n: int) -> None:
    rng = np.random.default_rng(n)
    batch, length = 64, 6
    ends = rng.integers(1, length + 3, size=batch)  # past `length`: the episode runs on
    mask = (np.arange(length)[None, :] < ends[:, None]).astype(np.float32)
    terminated = np.zeros((batch, length), np.float32)
    last = ends - 1
    cut = (last < length) & (rng.random(batch) < 0.5)  # the others were truncated there
    terminated[np.flatnonzero(cut), last[cut]] = 1.0
    rewards = rng.normal(size=(batch, length)).astype(np.float32) * mask
    values = rng.normal(size=(batch, length)).astype(np.float32)
    got = n_step_sequence_targets(*(th.as_tensor(x) for x in (rewards, terminated, mask, values)),
                                  0.9, n)
    expected = _n_step_by_hand(rewards, terminated, mask, values, 0.9, n)
    np.testing.assert_allclose(got.numpy(), expected, rtol=1e-5, atol=1e-5)
    if n == 1:
        one_step = (rewards + 0.9 * (1 - terminated) * values) * mask
        np.testing.assert_allclose(got.numpy(), one_step, rtol=1e-6, atol=1e-6)


def test_n_step_model_trains_on_n_step_targets_and_keeps_n_after_loading(
        tmp_path: Path) -> None:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # SB3's "n_steps is ignored" would be wrong here
        model = _model(gamma=0.9, n_steps=3, double_q=True)
        model.learn(200)
        samples = model.replay_buffer.sample(32)
        q_online_next, values = _double_q_next_values(model, samples)
        targets = model.sequence_targets(samples, None, q_online_next)
        th.testing.assert_close(targets, n_step_sequence_targets(
            samples.rewards, samples.terminated, samples.mask, values, 0.9, 3))
        one_step = samples.rewards + 0.9 * (1 - samples.terminated) * values
        assert not th.allclose(targets * samples.mask, one_step * samples.mask)
        model.save(tmp_path / "model.zip")
        loaded = LSTMDQN.load(tmp_path / "model.zip", env=model.get_env(), device="cpu")
    assert loaded.n_steps == 3


def test_double_q_target_picks_the_action_with_the_online_network() -> None:
    model = _model(double_q=True, gamma=0.5)
    model.learn(120)
    samples = model.replay_buffer.sample(8)
    q_online_next, values = _double_q_next_values(model, samples)
    expected = samples.rewards + 0.5 * (1 - samples.terminated) * values
    th.testing.assert_close(model.sequence_targets(samples, None, q_online_next), expected)


def test_minimax_trains_with_the_solver_and_acts_with_the_maximin_strategy(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    calls: list[int] = []

    def counting_solver(q: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        calls.append(q.shape[0])
        return solve_matrix_games(q)

    monkeypatch.setattr(lstm_dqn_module, "solve_matrix_games", counting_solver)
    model = _model(opponent=True, minimax=True, batch_size=8)
    assert model.q_net.n_outputs == 9 and model.n_opponent_actions == 3
    model.learn(150)
    # one solver call per gradient step, over the whole unrolled batch (8 sequences x 5 steps)
    assert len(calls) == model._n_updates > 0 and set(calls) == {8 * 5}
    samples = model.replay_buffer.sample(8)
    assert samples.opponent_actions is not None
    with th.no_grad():
        q_target, _ = model.q_net_target(samples.observations)
        value, _ = solve_matrix_games(q_target[:, 1:].reshape(-1, 3, 3))
    expected = samples.rewards + model.gamma * (1 - samples.terminated) * value.view(8, 5)
    th.testing.assert_close(model.sequence_targets(samples), expected)
    # acting: deterministic = most probable maximin action; stochastic samples the strategy
    obs = np.zeros((1, 3), np.float32)
    with th.no_grad():
        q, _ = model.q_net(th.as_tensor(obs)[:, None])
        _, policy = solve_matrix_games(q[:, 0].view(1, 3, 3))
    action, _ = model.predict(obs, deterministic=True)
    assert action[0] == int(policy.argmax())
    model.exploration_rate = 0.0
    sampled = {int(model.predict(obs)[0][0]) for _ in range(60)}
    support = set(th.nonzero(policy[0] > 0.05).flatten().tolist())
    assert sampled <= set(th.nonzero(policy[0] > 0).flatten().tolist())
    assert len(support) <= 1 or len(sampled) > 1


def test_minimax_needs_the_opponent_action_in_info() -> None:
    model = _model(opponent=False, minimax=True, learning_starts=5)
    with pytest.raises(KeyError, match="opponent_action"):
        model.learn(10)


def test_save_load_predicts_identically(tmp_path: Path) -> None:
    model = _model(minimax=False, initial_state="stored", burn_in=2)
    model.learn(150)
    model.save(tmp_path / "model.zip")
    loaded = LSTMDQN.load(tmp_path / "model.zip", env=model.get_env(), device="cpu")
    assert loaded.sequence_length == 5 and loaded.initial_state == "stored"
    obs = np.random.default_rng(1).normal(size=(7, 1, 3)).astype(np.float32)
    state_a = state_b = None
    for t in range(7):
        start = np.array([t == 4])
        a, state_a = model.predict(obs[t], state_a, start, deterministic=True)
        b, state_b = loaded.predict(obs[t], state_b, start, deterministic=True)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(state_a[0], state_b[0])
    # the replay buffer round-trips too, and training resumes from it
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    assert loaded.replay_buffer.size() == model.replay_buffer.size()
    np.testing.assert_array_equal(loaded.replay_buffer.lstm_states, model.replay_buffer.lstm_states)
    updates = loaded._n_updates
    loaded.learn(60, reset_num_timesteps=False)
    assert loaded._n_updates > updates


def test_same_seed_gives_identical_runs() -> None:
    runs = []
    for seed in (3, 3, 4):
        model = _model(seed=seed, n_envs=2, initial_state="stored", burn_in=2)
        model.learn(240)
        runs.append(_params(model))
    for a, b in zip(runs[0], runs[1], strict=True):
        th.testing.assert_close(a, b, rtol=0, atol=0)
    assert any(not th.equal(a, c) for a, c in zip(runs[0], runs[2], strict=True))


class _CountSteps(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.steps = 0

    def _on_step(self) -> bool:
        self.steps += 1
        return True


def test_vectorised_envs_callbacks_and_tensorboard(tmp_path: Path) -> None:
    model = _model(n_envs=3, tensorboard_log=str(tmp_path))
    callback = _CountSteps()
    model.learn(300, callback=callback)
    assert callback.steps == 100  # one call per VecEnv step of 3 envs
    assert model.replay_buffer.env_rows_written.min() >= 100
    assert list(tmp_path.rglob("events.out.tfevents.*"))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"initial_state": "learned"}, "initial_state='learned'; allowed values"),
        ({"sequence_length": 0}, "sequence_length=0; allowed values"),
        ({"n_steps": 0}, "n_steps=0; allowed values"),
        ({"loss": "l1"}, "loss='l1'; allowed values"),
        ({"n_opponent_actions": 3}, "only used with minimax=True"),
        ({"minimax": True, "n_opponent_actions": 0}, "n_opponent_actions=0"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        _model(**kwargs)


def test_recurrent_benchmark_rows() -> None:
    import argparse

    from benchmark.perf import recurrent as perf_recurrent

    args = argparse.Namespace(lstm_batch=4, lstm_sequence=3, lstm_repeats=1, device="cpu")
    rows = perf_recurrent.measure(args)
    names = [row["name"] for row in rows]
    assert names[:2] == ["lstm_dqn gradient steps",
                         "lstm_dqn gradient steps against the LSTM floor"]
    # the floor (bare forward + backward and the target's unroll) is dearer than the bare kernel
    assert rows[1]["baseline"] < rows[0]["baseline"]
    assert all(row["value"] > 0 and row["ratio"] > 0 for row in rows)
    memory = [row for row in rows if row["unit"] == "MB"]
    assert len(memory) == 3 and all(row["value"] < 500 for row in memory)


@pytest.mark.parametrize(
    ("minimax", "double_q", "initial_state", "burn_in", "n_steps"),
    [(True, True, "stored", 3, 1), (True, False, "zero", 2, 4), (False, True, "stored", 0, 1),
     (True, True, "zero", 0, 3)],
)
def test_switch_combinations_train_to_finite_losses(
    minimax: bool, double_q: bool, initial_state: str, burn_in: int, n_steps: int
) -> None:
    model = _model(
        opponent=True,
        minimax=minimax,
        double_q=double_q,
        initial_state=initial_state,
        burn_in=burn_in,
        state_stride=2,
        n_steps=n_steps,
    )
    model.learn(120)
    samples = model.replay_buffer.sample(8)
    assert (samples.burn_in_observations is not None) == (burn_in > 0 or initial_state == "stored")
    loss = model.sequence_loss(samples)
    assert th.isfinite(loss) and model._n_updates > 0


@pytest.mark.skipif(not th.cuda.is_available(), reason="needs CUDA")
@pytest.mark.parametrize("minimax", [False, True])
def test_a_gradient_step_on_cuda_matches_the_cpu(minimax: bool) -> None:
    """The same weights and the same sampled sequences give the same loss and gradients on
    CUDA as on the CPU, up to float32 tolerance (minimax: the solver on the GPU too)."""
    from benchmark.perf.recurrent import _filled_model

    cpu = _filled_model(16, 10, th.device("cpu"), minimax)
    gpu = _filled_model(16, 10, th.device("cuda"), minimax)
    gpu.policy.load_state_dict(cpu.policy.state_dict())
    samples = cpu.replay_buffer.sample(16)
    moved = type(samples)(*(None if x is None else x.to("cuda") if isinstance(x, th.Tensor)
                            else tuple(t.to("cuda") for t in x) for x in samples))
    losses = []
    for model, batch in ((cpu, samples), (gpu, moved)):
        model.policy.optimizer.zero_grad()
        loss = model.sequence_loss(batch)
        loss.backward()
        losses.append(loss.item())
    assert losses[1] == pytest.approx(losses[0], rel=1e-4)
    for p_cpu, p_gpu in zip(cpu.q_net.parameters(), gpu.q_net.parameters(), strict=True):
        np.testing.assert_allclose(p_gpu.grad.cpu().numpy(), p_cpu.grad.numpy(),
                                   rtol=1e-3, atol=1e-5)
