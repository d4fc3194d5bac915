"""Double DQN (van Hasselt et al., 2016) on Stable-Baselines3.

SB3's ``DQN.train`` computes its bootstrap value inline, so :class:`TDTargetDQN` repeats
that loop with the value of the next state moved into one method,
:meth:`TDTargetDQN.next_state_values`. Left alone it is SB3's DQN step for step (the
tests check that both learn identical weights); :class:`DDQN` overrides only that
method, and the minimax head (``algos.minimax_dqn``) overrides it again with the value
of the next state's matrix game.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3 import DQN
from stable_baselines3.common.type_aliases import PyTorchObs

from algos.losses import check_loss, td_loss

__all__ = ["DDQN", "TDTargetDQN"]


class TDTargetDQN(DQN):
    """SB3's DQN with the bootstrap value ``V(s')`` factored out into :meth:`next_state_values`.

    The TD target stays ``r + (1 - done) * discount * V(s')`` with SB3's n-step
    ``discounts`` when the buffer provides them (``gamma`` otherwise).

    :param loss: ``"huber"`` (SB3's, the default) or ``"mse"`` (the paper's Eq. 18);
        ``algos.losses``. The other parameters are SB3 ``DQN``'s.
    """

    def __init__(self, *args: Any, loss: str = "huber", **kwargs: Any) -> None:
        self.loss = check_loss(loss)
        super().__init__(*args, **kwargs)

    def next_state_values(self, next_observations: PyTorchObs) -> th.Tensor:
        """Vanilla DQN: ``max_a Q_target(s', a)``, shape ``[B, 1]``."""
        next_q_values = self.q_net_target(next_observations)
        return next_q_values.max(dim=1).values.reshape(-1, 1)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """One round of gradient steps; identical to ``DQN.train`` but for the hook above."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)

        losses = []
        for _ in range(gradient_steps):
            replay_data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)  # type: ignore[union-attr]
            discounts = replay_data.discounts if replay_data.discounts is not None else self.gamma

            with th.no_grad():
                next_values = self.next_state_values(replay_data.next_observations)
                target_q_values = (
                    replay_data.rewards + (1 - replay_data.dones) * discounts * next_values
                )

            current_q_values = self.q_net(replay_data.observations)
            current_q_values = th.gather(current_q_values, dim=1, index=replay_data.actions.long())

            loss = td_loss(current_q_values, target_q_values, self.loss)
            losses.append(loss.item())

            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()

        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", np.mean(losses))


class DDQN(TDTargetDQN):
    """Double DQN: the next action is chosen by the online network, valued by the target network.

    ``V(s') = Q_target(s', argmax_a Q_online(s', a))``; this decoupling removes the
    overestimation that ``max_a Q_target`` introduces.
    """

    def next_state_values(self, next_observations: PyTorchObs) -> th.Tensor:
        """Double-Q value of the next state, shape ``[B, 1]``."""
        next_actions = self.q_net(next_observations).argmax(dim=1, keepdim=True)
        return th.gather(self.q_net_target(next_observations), dim=1, index=next_actions)
