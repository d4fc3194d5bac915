"""Hindsight relabelling of whole sequences for goal-conditioned recurrent Q-learning.

SB3's ``HerReplayBuffer`` relabels single transitions; a recurrent learner needs one goal
held over a whole sequence. Each sampled sequence is relabelled with probability
``1 - 1 / (n_sampled_goal + 1)`` (SB3's ratio) by one goal, achieved in the same episode:

- ``"future"``: achieved after a step of the sequence, i.e. the achieved goal of an
  observation drawn uniformly from ``o_{t+1} .. o_end`` (``t`` = the sequence's first step);
- ``"final"``: the achieved goal of the episode's final observation;
- ``"episode"``: the achieved goal of any observation after the episode's first.

A fraction ``buffer_goal_fraction`` of the relabelled sequences instead takes the achieved
goal of an observation drawn uniformly from everything stored, any episode: a goal that says
nothing of the sequence's own future (the paper's Algorithm 1 also relabels with "k states
throughout the entire training process").

The new goal replaces ``desired_goal`` in every observation of the sequence (burn-in
included) and rewards are recomputed with the env's vectorised ``compute_reward`` from the
next observation's achieved goal, passing the stored goal-independent part as
``{"reward_base": array}`` (the project's goal-reward contract). Relabelling needs the
episode's end, so sequences of a still running episode keep their original goal.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.her.goal_selection_strategy import (
    KEY_TO_GOAL_STRATEGY,
    GoalSelectionStrategy,
)

from algos.buffers.sequence_buffer import NumpyObs, SequenceReplayBuffer

ComputeReward = Callable[[np.ndarray, np.ndarray, Any], np.ndarray]
GOAL_KEYS = ("observation", "achieved_goal", "desired_goal")
# Where a sampled sequence's goal comes from: stored, relabelled from its own episode, or
# relabelled from anywhere in the buffer.
GOAL_SOURCES = ("original", "same_episode", "buffer")


def _empty_goal_counts() -> dict[str, np.ndarray]:
    """Per goal source: sequences sampled, and those that reached their goal."""
    return {source: np.zeros(2, np.int64) for source in GOAL_SOURCES}


class HerSequenceReplayBuffer(SequenceReplayBuffer):
    """:class:`SequenceReplayBuffer` for Dict goal observations with sequence hindsight relabelling.

    :param env: the training VecEnv; its ``compute_reward`` is called through ``env_method``
        like SB3's HER does. Not pickled; set it again with :meth:`set_env` after loading.
    :param compute_reward: a direct vectorised ``compute_reward`` callable, used instead of
        ``env`` (faster: no VecEnv round trip).
    :param n_sampled_goal: relabelled sequences per original one (SB3's ``n_sampled_goal``).
    :param goal_selection_strategy: "future", "final" or "episode" (or SB3's enum).
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        env: VecEnv | None = None,
        compute_reward: ComputeReward | None = None,
        n_sampled_goal: int = 4,
        goal_selection_strategy: GoalSelectionStrategy | str = "future",
        buffer_goal_fraction: float = 0.0,
        **kwargs: Any,
    ) -> None:
        if not isinstance(observation_space, spaces.Dict) or any(
            key not in observation_space.spaces for key in GOAL_KEYS
        ):
            raise ValueError(
                f"observation space must be a Dict with keys {GOAL_KEYS}, got {observation_space}"
            )
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device,
            n_envs,
            optimize_memory_usage,
            **kwargs,
        )
        if isinstance(goal_selection_strategy, str):
            if goal_selection_strategy.lower() not in KEY_TO_GOAL_STRATEGY:
                raise ValueError(
                    f"goal_selection_strategy={goal_selection_strategy!r}; allowed values: "
                    f"{sorted(KEY_TO_GOAL_STRATEGY)}"
                )
            goal_selection_strategy = KEY_TO_GOAL_STRATEGY[goal_selection_strategy.lower()]
        if not isinstance(goal_selection_strategy, GoalSelectionStrategy):
            raise ValueError(f"goal_selection_strategy={goal_selection_strategy!r} is not valid")
        if not isinstance(n_sampled_goal, int) or n_sampled_goal < 0:
            raise ValueError(f"n_sampled_goal={n_sampled_goal!r}; allowed values: integers >= 0")
        if isinstance(buffer_goal_fraction, bool) or not 0.0 <= buffer_goal_fraction <= 1.0:
            raise ValueError(
                f"buffer_goal_fraction={buffer_goal_fraction!r}; allowed values: numbers in [0, 1]"
            )
        self.goal_selection_strategy = goal_selection_strategy
        self.n_sampled_goal = n_sampled_goal
        self.her_ratio = 1.0 - 1.0 / (n_sampled_goal + 1)
        self.buffer_goal_fraction = float(buffer_goal_fraction)
        self.env = env
        self.compute_reward = compute_reward
        self.reward_base = np.zeros((self.rows, self.n_envs), np.float32)
        # Length of the episode each row belongs to; 0 while the episode is still running.
        self.episode_length = np.zeros((self.rows, self.n_envs), np.int32)
        # Which sequences of the batch being assembled got a new goal, and which of those
        # took it from anywhere in the buffer (set per sample).
        self._relabelled = np.zeros(0, np.bool_)
        self._from_buffer = np.zeros(0, np.bool_)
        self._goal_counts = _empty_goal_counts()  # behind ``pop_goal_statistics``

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["env"] = None  # a VecEnv does not pickle; see set_env
        state["compute_reward"] = None  # may be bound to the env
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        # A buffer pickled before goals could come from the whole buffer: none did.
        state.setdefault("buffer_goal_fraction", 0.0)
        state.setdefault("_from_buffer", np.zeros(0, np.bool_))
        state.setdefault("_goal_counts", _empty_goal_counts())
        self.__dict__.update(state)

    def set_env(self, env: VecEnv) -> None:
        self.env = env

    def _extra_arrays(self) -> list[np.ndarray]:
        return [self.reward_base, self.episode_length]

    def _add_extra(self, row: int, env: int, info: dict[str, Any]) -> None:
        self.reward_base[row, env] = float(info.get("reward_base", 0.0))
        self.episode_length[row, env] = 0

    def _on_episode_end(self, env: int, final_absolute: int, length: int) -> None:
        first = max(final_absolute - length, int(self._oldest(np.array([env]))[0]))
        rows = np.arange(first, final_absolute + 1) % self.rows
        self.episode_length[rows, env] = length

    # -------------------------------------------------------------- relabelling
    def _episode_bounds(
        self, env_idx: np.ndarray, start: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Absolute rows of each sampled episode's first and final observation."""
        row = start % self.rows
        first = start - self.position_in_episode[row, env_idx]
        final = first + self.episode_length[row, env_idx]
        return first, final

    def sample_goal_rows(self, env_idx: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Absolute rows whose achieved goal becomes the new desired goal, per the strategy."""
        first, final = self._episode_bounds(env_idx, start)
        if self.goal_selection_strategy == GoalSelectionStrategy.FINAL:
            return final
        if self.goal_selection_strategy == GoalSelectionStrategy.FUTURE:
            low = start + 1
        else:
            low = np.maximum(first + 1, self._oldest(env_idx))
        return self.rng.integers(low, final + 1)

    def _transform_observations(
        self,
        env_idx: np.ndarray,
        start: np.ndarray,
        observations: NumpyObs,
        burn_obs: NumpyObs | None,
    ) -> tuple[NumpyObs, NumpyObs | None]:
        assert isinstance(observations, dict)
        finished = self.episode_length[start % self.rows, env_idx] > 0
        relabel = (self.rng.random(len(start)) < self.her_ratio) & finished
        from_buffer = np.zeros_like(relabel)
        if self.buffer_goal_fraction > 0.0:  # no draw otherwise: a seed's stream stays as it was
            from_buffer = relabel & (self.rng.random(len(start)) < self.buffer_goal_fraction)
        self._relabelled, self._from_buffer = relabel, from_buffer
        if not relabel.any():
            return observations, burn_obs
        goal_env, goal_rows = env_idx.copy(), start.copy()
        same_episode = relabel & ~from_buffer
        goal_rows[same_episode] = self.sample_goal_rows(env_idx[same_episode], start[same_episode])
        # from anywhere: uniform over every stored observation, any env and episode
        goal_env[from_buffer], goal_rows[from_buffer] = self._draw_candidates(
            int(from_buffer.sum())
        )
        goals = self.observations["achieved_goal"][
            goal_rows[relabel] % self.rows, goal_env[relabel]
        ]
        observations["desired_goal"][relabel] = goals[:, None]
        if burn_obs is not None:
            assert isinstance(burn_obs, dict)
            burn_obs["desired_goal"][relabel] = goals[:, None]
        return observations, burn_obs

    def _rewards(
        self, env_idx: np.ndarray, absolute: np.ndarray, observations: NumpyObs,
        mask: np.ndarray,
    ) -> np.ndarray:
        rewards = super()._rewards(env_idx, absolute, observations, mask)
        assert isinstance(observations, dict)
        relabel = self._relabelled
        base = self.reward_base[absolute % self.rows, env_idx[:, None]]
        length = absolute.shape[1]
        if relabel.any():
            next_achieved = observations["achieved_goal"][relabel, 1 : length + 1]
            desired = observations["desired_goal"][relabel, :length]
            goal_shape = next_achieved.shape[2:]
            flat = self._call_compute_reward(
                next_achieved.reshape(-1, *goal_shape),
                desired.reshape(-1, *goal_shape),
                {"reward_base": base[relabel].reshape(-1)},
            )
            rewards[relabel] = np.asarray(flat, np.float32).reshape(-1, length)
        self._count_reached(observations["desired_goal"][:, 0], rewards - base, mask)
        return rewards

    def _count_reached(self, goals: np.ndarray, goal_term: np.ndarray, mask: np.ndarray) -> None:
        """Count, per goal source, the sequences that reach their goal (one per sequence,
        ``goals``) at a real step: where the goal-dependent part of the reward is what it is
        with the goal achieved exactly."""
        if self.compute_reward is None and self.env is None:
            return  # nothing to compute rewards with (a model loaded only to act)
        at_goal = np.asarray(
            self._call_compute_reward(goals, goals, {"reward_base": np.zeros(len(goals))}),
            np.float32,
        )
        reached = np.any(np.isclose(goal_term, at_goal[:, None], atol=1e-5) & mask, axis=1)
        relabel, from_buffer = self._relabelled, self._from_buffer
        for source, members in zip(
            GOAL_SOURCES, (~relabel, relabel & ~from_buffer, from_buffer), strict=True
        ):
            self._goal_counts[source] += (int(members.sum()), int(reached[members].sum()))

    def pop_goal_statistics(self) -> dict[str, float]:
        """Per goal source, since the last call: its share of the sampled sequences
        (``<source>_share``) and the share of those that reach their goal at some real step
        (``<source>_goal_reached``).
        Sources: ``original`` (the stored goal), ``same_episode`` (the strategy's) and
        ``buffer``. Empty when nothing was sampled."""
        total = sum(int(counts[0]) for counts in self._goal_counts.values())
        statistics: dict[str, float] = {}
        for source, (sequences, reached) in self._goal_counts.items():
            if total:
                statistics[f"{source}_share"] = sequences / total
            if sequences:
                statistics[f"{source}_goal_reached"] = reached / sequences
        self._goal_counts = _empty_goal_counts()
        return statistics

    def _call_compute_reward(
        self, achieved: np.ndarray, desired: np.ndarray, info: dict[str, np.ndarray]
    ) -> np.ndarray:
        if self.compute_reward is not None:
            return self.compute_reward(achieved, desired, info)
        if self.env is None:
            raise ValueError("HerSequenceReplayBuffer needs env or compute_reward to relabel")
        return self.env.env_method("compute_reward", achieved, desired, info, indices=[0])[0]
