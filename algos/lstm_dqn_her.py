"""LSTM-DQN-HER: LSTM-DQN on goal-conditioned observations with sequence hindsight relabelling.

The network sees ``observation || desired_goal``. Replayed sequences are relabelled by
:class:`~algos.buffers.HerSequenceReplayBuffer` with goals achieved later in the same episode
("future", the paper's choice, "final" or "episode"; ``n_sampled_goal`` relabelled per
original, SB3's HER conventions), and their rewards recomputed with the env's vectorised
``compute_reward(achieved_goal, desired_goal, {"reward_base": ...})``. Everything else,
the minimax switch included, is :class:`~algos.lstm_dqn.LSTMDQN`. Each training call logs
where the replayed goals came from and how often each kind was reached (``her/*``).
"""

from __future__ import annotations

import io
import pathlib
from typing import Any, ClassVar

from stable_baselines3.common.type_aliases import GymEnv, Schedule
from stable_baselines3.her.goal_selection_strategy import GoalSelectionStrategy

from algos.buffers.her_sequence_buffer import ComputeReward, HerSequenceReplayBuffer
from algos.buffers.sequence_buffer import SequenceReplayBuffer
from algos.lstm_dqn import LSTMDQN
from algos.policies.recurrent_q import RecurrentQPolicy


class LSTMDQNHER(LSTMDQN):
    """:class:`LSTMDQN` with hindsight relabelling of whole sequences.

    :param n_sampled_goal: relabelled sequences per original one (SB3's ``n_sampled_goal``).
    :param goal_selection_strategy: "future", "final" or "episode".
    :param buffer_goal_fraction: share of the relabelled sequences whose goal is instead
        achieved anywhere in the buffer (the paper's "k states throughout training").
    :param compute_reward: optional direct vectorised reward function; by default the env's
        ``compute_reward`` is called through ``VecEnv.env_method`` as SB3's HER does.
    Other parameters are :class:`LSTMDQN`'s.
    """

    buffer_class: ClassVar[type[SequenceReplayBuffer]] = HerSequenceReplayBuffer
    replay_buffer: HerSequenceReplayBuffer

    def __init__(
        self,
        policy: str | type[RecurrentQPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-4,
        *,
        n_sampled_goal: int = 4,
        goal_selection_strategy: GoalSelectionStrategy | str = "future",
        buffer_goal_fraction: float = 0.0,
        compute_reward: ComputeReward | None = None,
        _init_setup_model: bool = True,
        **kwargs: Any,
    ) -> None:
        self.n_sampled_goal = n_sampled_goal
        self.goal_selection_strategy = goal_selection_strategy
        self.buffer_goal_fraction = buffer_goal_fraction
        self.compute_reward = compute_reward
        super().__init__(policy, env, learning_rate, _init_setup_model=False, **kwargs)
        if _init_setup_model:
            self._setup_model()

    def _buffer_kwargs(self) -> dict[str, Any]:
        return {
            **super()._buffer_kwargs(),
            "n_sampled_goal": self.n_sampled_goal,
            "goal_selection_strategy": self.goal_selection_strategy,
            "buffer_goal_fraction": self.buffer_goal_fraction,
        }

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        super().train(gradient_steps, batch_size)
        for key, value in self.replay_buffer.pop_goal_statistics().items():
            self.logger.record(f"her/{key}", value)

    def _runtime_buffer_kwargs(self) -> dict[str, Any]:
        # Without either (a model loaded only to act) sampling raises a clear error.
        return {"env": self.env, "compute_reward": self.compute_reward}

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "compute_reward"]

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)
        if self.replay_buffer is not None:
            self.replay_buffer.set_env(self.env)  # type: ignore[arg-type]

    def load_replay_buffer(
        self, path: str | pathlib.Path | io.BufferedIOBase, truncate_last_traj: bool = True
    ) -> None:
        super().load_replay_buffer(path, truncate_last_traj)
        if not isinstance(self.replay_buffer, HerSequenceReplayBuffer):
            raise ValueError(f"{path}: not a HerSequenceReplayBuffer")
        self.replay_buffer.set_env(self.env)  # type: ignore[arg-type]
        self.replay_buffer.compute_reward = self.compute_reward


__all__ = ["LSTMDQNHER"]
