"""LSTM-DQN-HER on the real goal env: relabelled rewards are what the env would pay.

The HER buffer recomputes a relabelled sequence's rewards from the stored goal-independent
part (``reward_base``) and the env's ``compute_reward``. If that bookkeeping slips (a stale
``reward_base`` after the circular buffer wraps, the goal compared with the wrong
observation, a goal from another episode), the learner is trained on rewards the game never
pays. These tests train briefly on ``TZSG3D-Goal-v0`` with a buffer that wraps many times,
record every step the env really made, and check every minibatch the learner was handed
against that record.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from itertools import islice, takewhile
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import algos
import envs  # noqa: F401  (registers the ids)
from algos.buffers.her_sequence_buffer import HerSequenceReplayBuffer
from algos.buffers.sequence_buffer import SequenceSamples

th.set_num_threads(1)

SEQUENCE_LENGTH = 6
BUFFER_SIZE = 60  # rows; fig9c rounds against a random opponent last ~12 steps
TOTAL_STEPS = 600


@dataclass
class Row:
    """One buffer row as the env produced it: a transition, or an episode's final observation."""

    achieved: np.ndarray  # achieved goal of this row's observation
    episode: int
    transition: bool
    info: dict[str, Any] | None = None  # the step's info (transitions only)
    reward: float = 0.0  # what the env paid for the step under its own desired goal
    next_achieved: np.ndarray | None = None


class StepRecorder(gym.Wrapper):
    """Logs the rows the sequence buffer should hold, in its layout (one stream, one extra
    row per finished episode), independently of the buffer."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.rows: list[Row] = []
        self.episode = -1
        self._achieved: np.ndarray | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.episode += 1
        self._achieved = obs["achieved_goal"].copy()
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        assert self._achieved is not None
        achieved = obs["achieved_goal"].copy()
        self.rows.append(Row(self._achieved, self.episode, True, dict(info), float(reward),
                             achieved))
        if terminated or truncated:
            self.rows.append(Row(achieved, self.episode, False))
        self._achieved = achieved
        return obs, reward, terminated, truncated, info


@dataclass
class Batch:
    """A minibatch handed to the learner, with where its sequences start."""

    starts: np.ndarray
    env_idx: np.ndarray
    rows_written: int
    samples: SequenceSamples


def _capture_minibatches(buffer: HerSequenceReplayBuffer) -> list[Batch]:
    """Wrap the buffer's own ``sample`` / ``sample_starts`` to keep what the learner gets."""
    batches: list[Batch] = []
    starts_seen: list[tuple[np.ndarray, np.ndarray]] = []
    sample_starts, sample = buffer.sample_starts, buffer.sample

    def recording_starts(batch_size: int) -> tuple[np.ndarray, np.ndarray]:
        env_idx, start = sample_starts(batch_size)
        starts_seen.append((env_idx.copy(), start.copy()))
        return env_idx, start

    def recording_sample(batch_size: int, env: Any = None) -> SequenceSamples:
        samples = sample(batch_size, env)
        env_idx, start = starts_seen.pop()
        batches.append(Batch(start, env_idx, int(buffer.env_rows_written.max()), samples))
        return samples

    buffer.sample_starts = recording_starts  # type: ignore[method-assign]
    buffer.sample = recording_sample  # type: ignore[method-assign]
    return batches


def _train(minimax: bool, n_envs: int = 1) -> tuple[Any, list[StepRecorder], list[Batch]]:
    recorders = [StepRecorder(gym.make("TZSG3D-Goal-v0", scenario="fig9c", opponent="random"))
                 for _ in range(n_envs)]
    model = algos.build(
        "lstm_dqn_her",
        DummyVecEnv([partial(Monitor, recorder) for recorder in recorders]),
        minimax=minimax,
        seed=3,
        sequence_length=SEQUENCE_LENGTH,
        batch_size=16,
        buffer_size=BUFFER_SIZE * n_envs,
        learning_starts=40,
        train_freq=10,
        lstm_hidden_size=8,
        fc_before=[8],
        fc_after=[8],
        goal_selection_strategy="future",
        n_sampled_goal=4,
        device="cpu",
    )
    batches = _capture_minibatches(model.replay_buffer)
    model.learn(TOTAL_STEPS * n_envs)
    return model, recorders, batches


def _rest_of_episode(log: list[Row], start: int) -> list[Row]:
    """The rows after ``start`` up to its episode's final observation."""
    episode = log[start].episode
    return list(takewhile(lambda r: r.episode == episode, islice(log, start + 1, None)))


@pytest.mark.parametrize(("minimax", "n_envs"), [(False, 1), (True, 1), (False, 2)],
                         ids=["plain", "minimax", "plain-2-envs"])
def test_relabelled_rewards_are_what_the_env_pays_even_after_the_buffer_wraps(
    minimax: bool, n_envs: int,
) -> None:
    """With several envs (``n_envs`` training rounds at once) each env has its own rows:
    every sequence is checked against the record of the env it was drawn from."""
    model, recorders, batches = _train(minimax, n_envs)
    env = recorders[0].unwrapped
    buffer = model.replay_buffer
    rows = buffer.rows
    original_goal = env.goal_reward.desired_goal

    assert rows == BUFFER_SIZE
    for index, recorder in enumerate(recorders):  # each recorder mirrors its env's layout
        assert len(recorder.rows) == int(buffer.env_rows_written[index])
        assert len(recorder.rows) > 5 * rows, "the buffer must wrap several times"
    assert model._n_updates == len(batches) > 20

    checked = relabelled_steps = bonus_steps = wrapped_steps = straddling = 0
    for batch in batches:
        s = batch.samples
        achieved = s.observations["achieved_goal"].numpy()
        desired = s.observations["desired_goal"].numpy()
        rewards = s.rewards.numpy()
        mask = s.mask.numpy().astype(bool)
        assert set(batch.env_idx.tolist()) <= set(range(n_envs))
        for b, start in enumerate(batch.starts):
            start = int(start)
            log = recorders[int(batch.env_idx[b])].rows
            goal = desired[b, 0]
            relabelled = not np.array_equal(goal, original_goal)
            first = log[start]
            assert first.transition
            if relabelled:
                # "future": a goal achieved after the sequence's first step, same episode
                later = _rest_of_episode(log, start)
                assert any(np.array_equal(goal, r.achieved) for r in later), "goal not from here"
            for i in np.flatnonzero(mask[b]):
                row = log[start + i]
                assert row.transition and row.episode == first.episode and row.info is not None
                # what the learner sees is what the env produced, wrapped rows included
                np.testing.assert_array_equal(achieved[b, i], row.achieved)
                np.testing.assert_array_equal(achieved[b, i + 1], row.next_achieved)
                np.testing.assert_array_equal(desired[b, i], goal)  # one goal per sequence
                pays = float(env.compute_reward(achieved[b, i + 1], desired[b, i], row.info))
                bonus = env.goal_reward.bonus * bool(
                    env.goal_reward.is_success(row.next_achieved, goal)
                )
                assert pays == pytest.approx(row.info["reward_base"] + bonus, abs=1e-6)
                assert rewards[b, i] == pytest.approx(pays, rel=1e-6, abs=1e-6)
                if not relabelled:
                    assert rewards[b, i] == pytest.approx(row.reward, rel=1e-6, abs=1e-6)
                checked += 1
                relabelled_steps += relabelled
                bonus_steps += relabelled and bonus > 0
                wrapped_steps += start + i >= rows
            straddling += (start % rows) + SEQUENCE_LENGTH >= rows and mask[b].sum() > 1
    assert checked > 1000
    assert relabelled_steps > 0.5 * checked  # SB3's ratio 1 - 1 / (4 + 1) = 0.8 of sequences
    assert 0 < bonus_steps < relabelled_steps  # both reward cases of the goal contract occur
    assert wrapped_steps > 0.5 * checked  # most samples come from rows written over again
    assert straddling > 0  # and some sequences run across the end of the circular storage
    if n_envs > 1:
        assert {int(e) for batch in batches for e in batch.env_idx} == set(range(n_envs))
    bases = {float(r.info["reward_base"]) for r in recorders[0].rows if r.info is not None}
    assert len(bases) > 3, "reward_base should vary, or a stale one could go unnoticed"
