"""Replay buffers that store the joint action (own action, opponent action) of each step.

The minimax head learns ``Q(s, u, v)`` over joint actions, so each transition must
remember what the opponent did. The env reports it as ``info["opponent_action"]``;
:meth:`JointActionMixin.add` reads it and stores the joint index ``u * n_opp + v``
(``algos.minimax.joint_index``) in the usual ``actions`` array. Sampling is SB3's,
untouched: ``samples.actions`` are joint indices, which is exactly the column of the
joint-action Q-network that the TD loss gathers. :func:`algos.minimax.split_joint_index`
recovers ``(u, v)``; :attr:`JointActionMixin.own_actions` and
:attr:`JointActionMixin.opponent_actions` give the stored halves.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import DictReplayBuffer, NStepReplayBuffer, ReplayBuffer

__all__ = [
    "OPPONENT_ACTION_KEY",
    "JointActionDictReplayBuffer",
    "JointActionMixin",
    "JointActionNStepReplayBuffer",
    "JointActionReplayBuffer",
]

OPPONENT_ACTION_KEY = "opponent_action"


class JointActionMixin:
    """Turns an SB3 replay buffer into one that stores joint actions; see the module doc.

    :param n_opponent_actions: ``|V|``, the opponent's number of actions (keyword only).
    """

    actions: np.ndarray
    n_envs: int

    def __init__(self, *args: Any, n_opponent_actions: int, **kwargs: Any) -> None:
        if int(n_opponent_actions) < 1:
            raise ValueError(
                f"{type(self).__name__}: n_opponent_actions must be >= 1, got {n_opponent_actions}"
            )
        self.n_opponent_actions = int(n_opponent_actions)
        super().__init__(*args, **kwargs)

    def add(
        self,
        obs: Any,
        next_obs: Any,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        opponent = self._opponent_actions_from(infos)
        own = np.asarray(action).reshape(self.n_envs).astype(np.int64)
        joint = own * self.n_opponent_actions + opponent
        super().add(obs, next_obs, joint, reward, done, infos)  # type: ignore[misc]

    def _opponent_actions_from(self, infos: list[dict[str, Any]]) -> np.ndarray:
        if len(infos) != self.n_envs:
            raise ValueError(
                f"{type(self).__name__}.add: got {len(infos)} info dicts for {self.n_envs} envs"
            )
        values = []
        for env_index, info in enumerate(infos):
            if OPPONENT_ACTION_KEY not in info:
                raise KeyError(
                    f"{type(self).__name__}.add: info[{OPPONENT_ACTION_KEY!r}] missing for env "
                    f"{env_index}; the minimax head needs the env to report the opponent's "
                    f"action every step (an int in 0..{self.n_opponent_actions - 1})"
                )
            values.append(int(np.asarray(info[OPPONENT_ACTION_KEY]).reshape(())))
        opponent = np.asarray(values, dtype=np.int64)
        bad = (opponent < 0) | (opponent >= self.n_opponent_actions)
        if bad.any():
            raise ValueError(
                f"{type(self).__name__}.add: info[{OPPONENT_ACTION_KEY!r}] = "
                f"{opponent[bad].tolist()} out of range; allowed 0..{self.n_opponent_actions - 1}"
            )
        return opponent

    @property
    def own_actions(self) -> np.ndarray:
        """Stored own actions ``u``, shape ``[buffer_size, n_envs]``."""
        return self.actions[..., 0].astype(np.int64) // self.n_opponent_actions

    @property
    def opponent_actions(self) -> np.ndarray:
        """Stored opponent actions ``v``, shape ``[buffer_size, n_envs]``."""
        return self.actions[..., 0].astype(np.int64) % self.n_opponent_actions


class JointActionReplayBuffer(JointActionMixin, ReplayBuffer):
    """SB3's ``ReplayBuffer`` storing joint actions."""


class JointActionDictReplayBuffer(JointActionMixin, DictReplayBuffer):
    """SB3's ``DictReplayBuffer`` storing joint actions (Dict observations)."""


class JointActionNStepReplayBuffer(JointActionMixin, NStepReplayBuffer):
    """SB3's ``NStepReplayBuffer`` storing joint actions (n-step returns)."""
