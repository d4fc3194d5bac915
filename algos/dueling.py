"""Dueling Q-network (Wang et al., 2016) as Stable-Baselines3 DQN policies.

``Q(s, a) = V(s) + A(s, a) - mean_a A(s, a)``: a shared trunk feeds a value stream and
an advantage stream. Subtracting the mean advantage makes the split identifiable
(advantages average to zero, so ``V`` is the mean of ``Q`` over actions).

The policies plug into any DQN-family algorithm of this package (``DQN``, ``DDQN``, the
minimax head): only the network changes, never the target. The registry's
``dueling_dqn`` is SB3's DQN target with this network, so that each row of the paper's
Table 3 differs from plain DQN in one ingredient (see ``algos/__init__.py``).
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    create_mlp,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.dqn.policies import DQNPolicy, QNetwork
from torch import nn

__all__ = [
    "DuelingHead",
    "DuelingDQNPolicy",
    "DuelingQNetwork",
    "MultiInputDuelingDQNPolicy",
]


class DuelingHead(nn.Module):
    """Shared MLP trunk, then a value stream ``[B, 1]`` and an advantage stream ``[B, n]``."""

    def __init__(
        self,
        features_dim: int,
        n_actions: int,
        net_arch: list[int],
        activation_fn: type[nn.Module],
        stream_arch: list[int] | None = None,
    ) -> None:
        super().__init__()
        stream_arch = [] if stream_arch is None else list(stream_arch)
        trunk = create_mlp(features_dim, -1, net_arch, activation_fn)
        self.trunk = nn.Sequential(*trunk)
        trunk_dim = net_arch[-1] if net_arch else features_dim
        self.value_stream = nn.Sequential(*create_mlp(trunk_dim, 1, stream_arch, activation_fn))
        self.advantage_stream = nn.Sequential(
            *create_mlp(trunk_dim, n_actions, stream_arch, activation_fn)
        )

    def value_and_advantage(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """``V [B, 1]`` and the mean-zero advantages ``A - mean A`` ``[B, n]``."""
        hidden = self.trunk(features)
        value = self.value_stream(hidden)
        advantage = self.advantage_stream(hidden)
        return value, advantage - advantage.mean(dim=1, keepdim=True)

    def forward(self, features: th.Tensor) -> th.Tensor:
        value, advantage = self.value_and_advantage(features)
        return value + advantage


class DuelingQNetwork(QNetwork):
    """SB3's ``QNetwork`` whose MLP is a :class:`DuelingHead` (``forward`` is unchanged)."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Discrete,
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
        stream_arch: list[int] | None = None,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            features_extractor,
            features_dim,
            net_arch=net_arch,
            activation_fn=activation_fn,
            normalize_images=normalize_images,
        )
        self.stream_arch = [] if stream_arch is None else list(stream_arch)
        self.q_net = DuelingHead(
            self.features_dim,
            int(self.action_space.n),
            self.net_arch,
            self.activation_fn,
            self.stream_arch,
        )

    def value_and_advantage(self, obs: PyTorchObs) -> tuple[th.Tensor, th.Tensor]:
        """The two streams for ``obs``: ``V [B, 1]`` and mean-zero ``A [B, n]``."""
        return self.q_net.value_and_advantage(self.extract_features(obs, self.features_extractor))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(stream_arch=self.stream_arch)
        return data


class DuelingDQNPolicy(DQNPolicy):
    """DQN policy whose online and target networks are :class:`DuelingQNetwork`.

    ``net_arch`` is the shared trunk; ``stream_arch`` the hidden layers of each stream
    (none by default: each stream is one linear layer on the trunk).
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        features_extractor_class: type[BaseFeaturesExtractor] = FlattenExtractor,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        stream_arch: list[int] | None = None,
    ) -> None:
        # Read by make_q_net(), which the parent constructor calls.
        self.stream_arch = [] if stream_arch is None else list(stream_arch)
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch=net_arch,
            activation_fn=activation_fn,
            features_extractor_class=features_extractor_class,
            features_extractor_kwargs=features_extractor_kwargs,
            normalize_images=normalize_images,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
        )

    def make_q_net(self) -> DuelingQNetwork:
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return DuelingQNetwork(**net_args, stream_arch=self.stream_arch).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(stream_arch=self.stream_arch)
        return data


class MultiInputDuelingDQNPolicy(DuelingDQNPolicy):
    """:class:`DuelingDQNPolicy` for ``Dict`` observations (SB3's ``CombinedExtractor``)."""

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        stream_arch: list[int] | None = None,
    ) -> None:
        super().__init__(
            observation_space,
            action_space,
            lr_schedule,
            net_arch=net_arch,
            activation_fn=activation_fn,
            features_extractor_class=features_extractor_class,
            features_extractor_kwargs=features_extractor_kwargs,
            normalize_images=normalize_images,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            stream_arch=stream_arch,
        )
