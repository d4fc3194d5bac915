"""Sequence hindsight relabelling: goals from the same episode, rewards from compute_reward."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.envs import BitFlippingEnv

from algos.buffers.her_sequence_buffer import HerSequenceReplayBuffer
from algos.lstm_dqn_her import LSTMDQNHER

th.set_num_threads(1)

BOX = spaces.Box(-1e9, 1e9, (1,), np.float32)
GOAL_SPACE = spaces.Dict({"observation": BOX, "achieved_goal": BOX, "desired_goal": BOX})
LENGTHS = [6, 9, 4, 7]
ORIGINAL_GOAL = -5.0


def _reward(achieved: np.ndarray, desired: np.ndarray, info: dict) -> np.ndarray:
    """Sparse goal term plus the stored goal-independent part (the project's contract)."""
    hit = np.abs(achieved - desired).sum(axis=-1) < 0.5
    return hit.astype(np.float32) + np.asarray(info["reward_base"], np.float32)


def _filled(
    strategy: str, n_sampled_goal: int = 4, buffer_goal_fraction: float = 0.0
) -> HerSequenceReplayBuffer:
    buffer = HerSequenceReplayBuffer(
        1000,
        GOAL_SPACE,
        spaces.Discrete(3),
        device="cpu",
        sequence_length=3,
        compute_reward=_reward,
        n_sampled_goal=n_sampled_goal,
        goal_selection_strategy=strategy,
        buffer_goal_fraction=buffer_goal_fraction,
        seed=0,
    )
    for episode, length in enumerate(LENGTHS):
        for t in range(length):
            # achieved goal encodes (episode, step); reward_base encodes it too
            now = np.array([[100.0 * episode + t]], np.float32)
            nxt = now + 1.0
            obs = {"observation": now, "achieved_goal": now,
                   "desired_goal": np.full((1, 1), ORIGINAL_GOAL, np.float32)}
            next_obs = {**obs, "observation": nxt, "achieved_goal": nxt}
            done = t + 1 == length
            info = {"reward_base": 0.01 * t}
            reward = _reward(nxt, obs["desired_goal"], {"reward_base": 0.01 * t})
            buffer.add(obs, next_obs, np.array([0]), reward, np.array([done]), [info])
    return buffer


def _bit_flipping_her(n_envs: int = 1, **kwargs: Any) -> tuple[LSTMDQNHER, Any]:
    """A small LSTM-DQN-HER on SB3's 4-bit flipping task, and its VecEnv."""
    env = make_vec_env(lambda: BitFlippingEnv(n_bits=4, max_steps=4), n_envs=n_envs, seed=0)
    model = LSTMDQNHER("MultiInputLstmPolicy", env, sequence_length=4, lstm_hidden_size=8,
                       fc_before=(8,), fc_after=(8,), seed=0, device="cpu", **kwargs)
    return model, env


@pytest.mark.parametrize("strategy", ["future", "final", "episode"])
def test_relabelled_goals_come_from_the_same_episode(strategy: str) -> None:
    s = _filled(strategy).sample(2000)
    achieved = s.observations["achieved_goal"].numpy()[..., 0]
    desired = s.observations["desired_goal"].numpy()[..., 0]
    relabelled = desired[:, 0] != ORIGINAL_GOAL
    # SB3's ratio: 1 - 1 / (n_sampled_goal + 1) = 0.8
    assert 0.75 < relabelled.mean() < 0.85
    # one goal over the whole sequence (its real steps and their next observations)
    mask = s.mask.numpy().astype(bool)
    real = np.zeros(desired.shape, bool)
    real[:, :-1] |= mask
    real[:, 1:] |= mask
    held = np.broadcast_to(desired[:, :1], desired.shape)
    np.testing.assert_array_equal(desired[real], held[real])
    episode, t0 = np.divmod(achieved[:, 0].astype(int), 100)
    goal_episode, goal_step = np.divmod(desired[relabelled, 0].astype(int), 100)
    np.testing.assert_array_equal(goal_episode, episode[relabelled])
    length = np.array(LENGTHS)[episode[relabelled]]
    if strategy == "final":
        np.testing.assert_array_equal(goal_step, length)
    elif strategy == "future":
        assert np.all((goal_step > t0[relabelled]) & (goal_step <= length))
        # and it is not always the final one
        assert np.any(goal_step < length)
    else:
        assert np.all((goal_step >= 1) & (goal_step <= length))
        assert np.any(goal_step <= t0[relabelled])  # "episode" may look back


@pytest.mark.parametrize("strategy", ["future", "final", "episode"])
def test_relabelled_rewards_equal_compute_reward(strategy: str) -> None:
    s = _filled(strategy).sample(1000)
    achieved = s.observations["achieved_goal"].numpy()
    desired = s.observations["desired_goal"].numpy()
    mask = s.mask.numpy().astype(bool)
    step = achieved[:, :-1, 0] % 100
    expected = _reward(achieved[:, 1:], desired[:, :-1], {"reward_base": 0.01 * step})
    np.testing.assert_allclose(s.rewards.numpy()[mask], expected[mask], rtol=1e-6)
    # the goal actually gets reached in some relabelled sequences
    assert (expected[mask] >= 1.0).any()


def test_buffer_goals_come_from_any_stored_episode_with_rewards_from_compute_reward() -> None:
    s = _filled("future", buffer_goal_fraction=1.0).sample(2000)
    achieved = s.observations["achieved_goal"].numpy()
    desired = s.observations["desired_goal"].numpy()
    relabelled = desired[:, 0, 0] != ORIGINAL_GOAL
    assert 0.75 < relabelled.mean() < 0.85
    episode = achieved[:, 0, 0].astype(int) // 100
    goal_episode, goal_step = np.divmod(desired[relabelled, 0, 0].astype(int), 100)
    # every goal is an observation stored in some episode (step 0 .. its length) ...
    assert np.all(goal_step <= np.array(LENGTHS)[goal_episode])
    # ... drawn from every episode, not only the sequence's own (4 stored: ~3/4 elsewhere)
    elsewhere = goal_episode != episode[relabelled]
    assert 0.6 < elsewhere.mean() < 0.85
    assert set(goal_episode) == set(range(len(LENGTHS)))
    mask = s.mask.numpy().astype(bool)
    step = achieved[:, :-1, 0] % 100
    expected = _reward(achieved[:, 1:], desired[:, :-1], {"reward_base": 0.01 * step})
    np.testing.assert_allclose(s.rewards.numpy()[mask], expected[mask], rtol=1e-6)


def test_goal_statistics_count_each_source_and_its_reached_goals() -> None:
    buffer = _filled("future", buffer_goal_fraction=0.5)
    buffer.pop_goal_statistics()  # nothing sampled yet: empty, and counting starts here
    s = buffer.sample(4000)
    stats = buffer.pop_goal_statistics()
    assert buffer.pop_goal_statistics() == {}
    # SB3's ratio 0.8 relabelled, half of them from anywhere in the buffer
    assert abs(stats["original_share"] - 0.2) < 0.03
    assert abs(stats["same_episode_share"] - 0.4) < 0.03
    assert abs(stats["buffer_share"] - 0.4) < 0.03
    achieved = s.observations["achieved_goal"].numpy()
    desired = s.observations["desired_goal"].numpy()
    mask = s.mask.numpy().astype(bool)
    reached = np.any((np.abs(achieved[:, 1:, 0] - desired[:, :-1, 0]) < 0.5) & mask, axis=1)
    original = desired[:, 0, 0] == ORIGINAL_GOAL
    assert stats["original_goal_reached"] == 0.0  # the stored goal is never reached
    relabelled_reached = reached[~original].mean()
    shares = stats["same_episode_share"] + stats["buffer_share"]
    pooled = (stats["same_episode_share"] * stats["same_episode_goal_reached"]
              + stats["buffer_share"] * stats["buffer_goal_reached"]) / shares
    assert pooled == pytest.approx(relabelled_reached)
    # a goal from later in the sequence's own episode is reached far more often
    assert stats["same_episode_goal_reached"] > stats["buffer_goal_reached"] + 0.2


def test_a_buffer_pickled_before_buffer_goals_samples_as_before() -> None:
    buffer = _filled("future")
    state = buffer.__getstate__()
    for key in ("buffer_goal_fraction", "_from_buffer", "_goal_counts"):
        del state[key]
    old = HerSequenceReplayBuffer.__new__(HerSequenceReplayBuffer)
    old.__setstate__(state)
    old.compute_reward = _reward
    assert old.buffer_goal_fraction == 0.0
    expected = _filled("future").sample(200)
    sample = old.sample(200)
    np.testing.assert_array_equal(sample.observations["desired_goal"].numpy(),
                                  expected.observations["desired_goal"].numpy())
    assert old.pop_goal_statistics()["original_share"] > 0.0


def test_no_relabelling_keeps_the_stored_goal_and_reward() -> None:
    s = _filled("future", n_sampled_goal=0).sample(300)
    mask = s.mask.numpy().astype(bool)
    assert np.all(s.observations["desired_goal"].numpy()[:, :-1, 0][mask] == ORIGINAL_GOAL)
    step = s.observations["achieved_goal"].numpy()[:, :-1, 0] % 100
    np.testing.assert_allclose(s.rewards.numpy()[mask], (0.01 * step)[mask], rtol=1e-6)


def test_rewards_come_from_the_envs_compute_reward_through_the_vec_env() -> None:
    model, _ = _bit_flipping_her(n_envs=2, learning_starts=10_000, buffer_size=1000)  # collect
    model.learn(200)
    s = model.replay_buffer.sample(256)
    mask = s.mask.numpy().astype(bool)
    achieved = s.observations["achieved_goal"].numpy()[:, 1:][mask]
    desired = s.observations["desired_goal"].numpy()[:, :-1][mask]
    expected = BitFlippingEnv(n_bits=4).compute_reward(achieved, desired, None)
    np.testing.assert_array_equal(s.rewards.numpy()[mask], expected)
    assert (expected == 0).any() and (expected == -1).any()


def test_save_load_without_env_predicts_identically(tmp_path: Path) -> None:
    model, env = _bit_flipping_her(learning_starts=30, batch_size=8,
                                   goal_selection_strategy="final")
    model.learn(100)
    model.save(tmp_path / "her.zip")
    loaded = LSTMDQNHER.load(tmp_path / "her.zip", device="cpu")
    assert loaded.replay_buffer.goal_selection_strategy.name == "FINAL"
    obs = env.reset()
    a, state_a = model.predict(obs, deterministic=True)
    b, state_b = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(state_a[1], state_b[1])


def test_training_logs_where_the_replayed_goals_came_from() -> None:
    model, _ = _bit_flipping_her(learning_starts=30, batch_size=64, buffer_goal_fraction=0.5)
    model.learn(100)
    assert model.replay_buffer.buffer_goal_fraction == 0.5
    model.train(gradient_steps=4, batch_size=64)
    logged = model.logger.name_to_value
    shares = [logged[f"her/{source}_share"] for source in ("original", "same_episode", "buffer")]
    assert sum(shares) == pytest.approx(1.0)
    assert all(share > 0.1 for share in shares)
    assert 0.0 <= logged["her/same_episode_goal_reached"] <= 1.0


def test_bad_strategy_is_named() -> None:
    with pytest.raises(ValueError, match="goal_selection_strategy='past'; allowed values"):
        HerSequenceReplayBuffer(10, GOAL_SPACE, spaces.Discrete(2), goal_selection_strategy="past")
    allowed = r"buffer_goal_fraction=1.5; allowed values: numbers in \[0, 1\]"
    with pytest.raises(ValueError, match=allowed):
        HerSequenceReplayBuffer(10, GOAL_SPACE, spaces.Discrete(2), buffer_goal_fraction=1.5)
    with pytest.raises(ValueError, match="Dict with keys"):
        HerSequenceReplayBuffer(10, BOX, spaces.Discrete(2))
