"""Recurrent Q-network policy: FC -> LSTM -> FC (the paper's Fig. 7).

The network maps a sequence of observations to a sequence of Q-values while carrying an
LSTM state. With ``n_opponent_actions`` set, the head has ``|U| * |V|`` outputs laid out as
``u * n_opp + v`` (Q over joint actions, the minimax switch) and acting plays the maximin
mixed strategy of the matrix game ``Q(s, ., .)``. With ``opponent_model`` as well, ``|V|``
more outputs are the logits of a model of the opponent's next action, ``p(v | s)``, and
acting plays the best response to it, ``argmax_u sum_v p(v | s) Q(s, u, v)`` (not the paper's
method: it keeps the joint-action values and replaces the maximin); without the joint head
(``minimax=False``) the model's logits follow the ``|U|`` Q-values and acting ignores them.
``uniform_reply`` (with the joint head) acts as the best response to a uniformly random
opponent, ``argmax_u mean_v Q(s, u, v)`` (not the paper's method). ``joint_head="factored"``
builds the joint values from state, own-action, reply and low-rank interaction terms
(:mod:`algos.policies.factored_joint`; not the paper's method) instead of one linear output
each; the layout of the outputs stays the same.

Default sizes read the paper's "two fully connected layers of 256 nodes with an LSTM layer
between them" as ``fc_before=(256,)``, ``lstm_hidden_size=256``, ``fc_after=(256,)``; the
"input layer of 128 nodes" it also mentions has no unambiguous place, so it is left out
(interpretation: pass ``fc_before=(128, 256)`` to include it).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from algos.minimax import as_matrix, maximin_action
from algos.policies.factored_joint import FactoredJointHead, JointHead, check_joint_head

LSTMState = tuple[th.Tensor, th.Tensor]
"""``(h, c)``, each ``(1, batch, hidden)``: the layout ``torch.nn.LSTM`` uses."""

GOAL_INPUT_KEYS: tuple[str, ...] = ("observation", "desired_goal")
"""Dict keys fed to the network for goal-conditioned observations (observation || goal)."""


def _activation(activation_fn: type[nn.Module]) -> nn.Module:
    """ReLU in place: it follows a Linear, whose backward needs its input, not its output, so
    overwriting the output saves a (batch x time x width) tensor per layer and pass."""
    return nn.ReLU(inplace=True) if activation_fn is nn.ReLU else activation_fn()


def _mlp(input_dim: int, sizes: Sequence[int], activation_fn: type[nn.Module]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for size in sizes:
        layers += [nn.Linear(input_dim, size), _activation(activation_fn)]
        input_dim = size
    return nn.Sequential(*layers)


class RecurrentQNetwork(nn.Module):
    """FC layers, one LSTM layer, FC layers, a linear Q head; inputs are ``(batch, time, dim)``.

    ``factored_game = (n_own, n_opp, rank)`` makes the head a :class:`FactoredJointHead`
    whose first ``n_own * n_opp`` outputs are the joint values (the rest stay linear).

    Inside, the layers run time-major (``(time, batch, width)``), the LSTM kernel's own layout:
    only the narrow input and the Q-values change layout, not the wide hidden activations
    (a batch-first ``nn.LSTM`` copies its input and output, and their gradients, each pass).
    """

    def __init__(
        self,
        input_dim: int,
        n_outputs: int,
        fc_before: Sequence[int] = (256,),
        lstm_hidden_size: int = 256,
        fc_after: Sequence[int] = (256,),
        activation_fn: type[nn.Module] = nn.ReLU,
        factored_game: tuple[int, int, int] | None = None,
    ) -> None:
        super().__init__()
        self.input_dim = input_dim
        self.n_outputs = n_outputs
        self.lstm_hidden_size = lstm_hidden_size
        self.fc_before = _mlp(input_dim, fc_before, activation_fn)
        lstm_input = fc_before[-1] if len(fc_before) else input_dim
        self.lstm = nn.LSTM(lstm_input, lstm_hidden_size)
        self.fc_after = _mlp(lstm_hidden_size, fc_after, activation_fn)
        head_input = fc_after[-1] if len(fc_after) else lstm_hidden_size
        self.head: nn.Module
        if factored_game is None:
            self.head = nn.Linear(head_input, n_outputs)
        else:
            n_own, n_opp, rank = factored_game
            self.head = FactoredJointHead(head_input, n_own, n_opp, rank, n_outputs - n_own * n_opp)

    def initial_state(self, batch_size: int, device: th.device | str = "cpu") -> LSTMState:
        zeros = th.zeros(1, batch_size, self.lstm_hidden_size, device=device)
        return zeros, zeros.clone()

    def forward(
        self, features: th.Tensor, state: LSTMState | None = None
    ) -> tuple[th.Tensor, LSTMState]:
        """Unroll over the whole time axis in one fused LSTM call (zero state when None).

        Returns Q-values ``(batch, time, n_outputs)`` (a view of the time-major result).
        """
        x = self._lstm_input(features)
        if state is None:
            out, new_state = self.lstm(x)
        else:
            out, new_state = self.lstm(x, state)
        q = self.head(self.fc_after(out.reshape(-1, out.shape[-1])))
        return q.view(*out.shape[:2], -1).transpose(0, 1), new_state

    def _lstm_input(self, features: th.Tensor) -> th.Tensor:
        """``fc_before`` of batch-first features, as the LSTM's time-major input.

        The FC layers see 2-D ``(time * batch, width)`` tensors: an in-place ReLU on the
        reshaped view of a 3-D Linear's output would make autograd copy the whole gradient.
        """
        batch, time = features.shape[:2]
        x = self.fc_before(features.transpose(0, 1).reshape(time * batch, -1))
        return x.view(time, batch, -1)

    def burn_in(self, features: th.Tensor, active: th.Tensor, state: LSTMState) -> LSTMState:
        """Advance ``state`` over a left-padded prefix; the state holds where ``active`` is False.

        Used for R2D2 burn-in, whose length differs per sampled sequence; it runs step by step,
        so callers wrap it in ``torch.no_grad()``.
        """
        x = self._lstm_input(features)
        h, c = state
        for t in range(x.shape[0]):
            _, (h_new, c_new) = self.lstm(x[t : t + 1], (h, c))
            keep = active[:, t].view(1, -1, 1)
            h = th.where(keep, h_new, h)
            c = th.where(keep, c_new, c)
        return h, c


class RecurrentQPolicy(BasePolicy):
    """Online and target recurrent Q-networks plus the optimiser, SB3 ``DQNPolicy`` style.

    :param n_opponent_actions: None for Q over own actions; an int for Q over joint actions
        (minimax), acting with the maximin mixed strategy.
    :param minimax: whether the head is over joint actions; None (saved models before the
        switch) means "when ``n_opponent_actions`` is set". False with ``n_opponent_actions``
        keeps Q over own actions and sizes the opponent model only.
    :param opponent_model: with ``n_opponent_actions``, add the opponent-model logits; with
        the joint head, act as the best response to the model instead of the maximin.
    :param uniform_reply: with the joint head, act as the best response to a uniform reply.
    :param joint_head: with ``n_opponent_actions``, "full" (one output per joint action, the
        paper's) or "factored" (:class:`~algos.policies.factored_joint.FactoredJointHead`).
    :param joint_rank: the factored head's number of interaction terms.
    :param input_keys: for Dict observation spaces, the keys concatenated as network input.
    """

    q_net: RecurrentQNetwork
    q_net_target: RecurrentQNetwork

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        fc_before: Sequence[int] = (256,),
        lstm_hidden_size: int = 256,
        fc_after: Sequence[int] = (256,),
        activation_fn: type[nn.Module] = nn.ReLU,
        n_opponent_actions: int | None = None,
        opponent_model: bool = False,
        joint_head: JointHead = "full",
        joint_rank: int = 1,
        minimax: bool | None = None,
        uniform_reply: bool = False,
        input_keys: Sequence[str] = GOAL_INPUT_KEYS,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = False,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=normalize_images,
        )
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"action_space must be Discrete, got {action_space}")
        self.fc_before = tuple(int(s) for s in fc_before)
        self.lstm_hidden_size = int(lstm_hidden_size)
        self.fc_after = tuple(int(s) for s in fc_after)
        self.activation_fn = activation_fn
        if opponent_model and n_opponent_actions is None:
            raise ValueError("opponent_model needs n_opponent_actions (the size of its model)")
        self._minimax = n_opponent_actions is not None if minimax is None else bool(minimax)
        if self._minimax and n_opponent_actions is None:
            raise ValueError("minimax=True needs n_opponent_actions")
        if n_opponent_actions is not None and not (self._minimax or opponent_model):
            raise ValueError("n_opponent_actions is only used with minimax or opponent_model")
        if uniform_reply and (not self._minimax or opponent_model):
            raise ValueError("uniform_reply needs the minimax head and no opponent_model")
        self.n_opponent_actions = n_opponent_actions
        self.opponent_model = bool(opponent_model)
        self.uniform_reply = bool(uniform_reply)
        check_joint_head(joint_head, joint_rank)
        if joint_head != "full" and not self._minimax:
            raise ValueError(
                f"joint_head={joint_head!r} needs n_opponent_actions (the minimax head)")
        self.joint_head = joint_head
        self.joint_rank = int(joint_rank)
        self.input_keys = tuple(input_keys)
        self.n_actions = int(action_space.n)
        self.n_joint = self.n_actions * (n_opponent_actions if self._minimax else 1)
        self.n_outputs = self.n_joint + (n_opponent_actions or 0) * self.opponent_model
        self.input_dim = self._input_dim()
        self.q_net = self._make_network()
        self.q_net_target = self._make_network()
        self.q_net_target.load_state_dict(self.q_net.state_dict())
        self.q_net_target.train(False)
        self.optimizer = self.optimizer_class(
            self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    @property
    def minimax(self) -> bool:
        return self._minimax

    def _input_dim(self) -> int:
        space = self.observation_space
        if isinstance(space, spaces.Dict):
            missing = [k for k in self.input_keys if k not in space.spaces]
            if missing:
                raise ValueError(
                    f"observation space has no key(s) {missing}; input_keys must be among "
                    f"{list(space.spaces)}"
                )
            return sum(int(np.prod(space.spaces[k].shape)) for k in self.input_keys)
        if space.shape is None or len(space.shape) == 0:
            raise ValueError(f"observation space must be a Box/MultiBinary vector, got {space}")
        return int(np.prod(space.shape))

    def _make_network(self) -> RecurrentQNetwork:
        return RecurrentQNetwork(
            self.input_dim,
            self.n_outputs,
            self.fc_before,
            self.lstm_hidden_size,
            self.fc_after,
            self.activation_fn,
            factored_game=self._factored_game(),
        ).to(self.device)

    def _factored_game(self) -> tuple[int, int, int] | None:
        if self.joint_head != "factored":
            return None
        assert self.n_opponent_actions is not None
        return self.n_actions, self.n_opponent_actions, self.joint_rank

    def features(self, obs: PyTorchObs, n_leading: int) -> th.Tensor:
        """Flatten observations with ``n_leading`` batch/time axes into float network inputs."""
        if isinstance(obs, dict):
            parts = [obs[k].float().flatten(start_dim=n_leading) for k in self.input_keys]
            return th.cat(parts, dim=-1)
        return obs.float().flatten(start_dim=n_leading)

    def joint_q(self, q: th.Tensor) -> th.Tensor:
        """View the joint-action Q-values among the outputs ``(..., m * n [+ n])`` as
        matrices ``(..., m, n)``."""
        assert self.n_opponent_actions is not None
        return as_matrix(q[..., : self.n_joint], self.n_actions, self.n_opponent_actions)

    def opponent_logits(self, q: th.Tensor) -> th.Tensor:
        """The opponent model's logits ``(..., n)`` among the outputs (``opponent_model``)."""
        assert self.opponent_model
        return q[..., self.n_joint :]

    def own_q(self, q: th.Tensor) -> th.Tensor:
        """The Q-values over own actions ``(..., m)`` among the outputs (no joint head)."""
        assert not self.minimax
        return q[..., : self.n_joint]

    @property
    def best_responds(self) -> bool:
        """Whether the joint head acts as a best response (to the model or a uniform reply)
        instead of the maximin."""
        return self.minimax and (self.opponent_model or self.uniform_reply)

    def expected_q(self, q: th.Tensor) -> th.Tensor:
        """``sum_v p(v | s) Q(s, u, v)`` ``(..., m)``: each own action's value against the
        opponent model (``opponent_model``) or a uniform reply (``uniform_reply``)."""
        if self.uniform_reply:
            return self.joint_q(q).mean(dim=-1)
        probabilities = th.softmax(self.opponent_logits(q), dim=-1)
        return (self.joint_q(q) * probabilities.unsqueeze(-2)).sum(dim=-1)

    def select_actions(self, q: th.Tensor, deterministic: bool) -> th.Tensor:
        """Greedy action; for minimax the maximin strategy (its mode when deterministic), or
        the best response to the opponent model or the uniform reply."""
        if not self.minimax:
            return self.own_q(q).argmax(dim=-1)
        if self.best_responds:
            return self.expected_q(q).argmax(dim=-1)
        return maximin_action(self.joint_q(q), deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        """One step from the zero state (what BasePolicy requires; ``predict`` carries state)."""
        q, _ = self.q_net(self.features(observation, 1).unsqueeze(1))
        return self.select_actions(q[:, 0], deterministic)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """sb3-contrib recurrent convention: ``state = (h, c)`` each ``(1, n_envs, hidden)``.

        The state is zeroed for envs whose ``episode_start`` is True before the step.
        """
        self.set_training_mode(False)
        obs_tensor, vectorized = self.obs_to_tensor(observation)
        features = self.features(obs_tensor, 1)
        n_envs = features.shape[0]
        if state is None:
            state = tuple(np.zeros((1, n_envs, self.lstm_hidden_size), np.float32) for _ in "hc")
            episode_start = np.ones(n_envs, dtype=bool)
        if episode_start is None:
            episode_start = np.zeros(n_envs, dtype=bool)
        with th.no_grad():
            keep = th.as_tensor(1.0 - np.asarray(episode_start, np.float32), device=self.device)
            h, c = (th.as_tensor(s, dtype=th.float32, device=self.device) for s in state)
            h, c = h * keep.view(1, -1, 1), c * keep.view(1, -1, 1)
            q, (h, c) = self.q_net(features.unsqueeze(1), (h, c))
            actions = self.select_actions(q[:, 0], deterministic).cpu().numpy()
        if not vectorized:
            actions = actions.squeeze(axis=0)
        return actions, (h.cpu().numpy(), c.cpu().numpy())

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            fc_before=self.fc_before,
            lstm_hidden_size=self.lstm_hidden_size,
            fc_after=self.fc_after,
            activation_fn=self.activation_fn,
            n_opponent_actions=self.n_opponent_actions,
            minimax=self.minimax,
            opponent_model=self.opponent_model,
            uniform_reply=self.uniform_reply,
            joint_head=self.joint_head,
            joint_rank=self.joint_rank,
            input_keys=self.input_keys,
            lr_schedule=self._dummy_schedule,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
        )
        return data

    def set_training_mode(self, mode: bool) -> None:
        self.q_net.train(mode)
        self.training = mode
