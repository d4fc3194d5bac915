"""The minimax head (paper Algorithm 2) for the feed-forward DQN family.

With the head, the Q-network has ``|U| * |V|`` outputs, one per joint action
(own action ``u``, opponent action ``v``, flattened as ``u * |V| + v``). Each step's
opponent action comes from ``info["opponent_action"]`` and is stored in the replay
buffer (``algos.buffers.joint_action_buffer``). The TD target bootstraps from the value
of the next state's matrix game,

    y = r + discount * max_x min_v sum_u x_u Q_target(s', u, v),

solved for the whole minibatch at once by :func:`algos.minimax.solve_matrix_games`, and
the agent acts with the maximin mixed strategy of ``Q(s, ., .)``: sampled in training
(with SB3's epsilon-greedy on top), its most probable action when deterministic.

The env's action space stays ``Discrete(|U|)``; ``|V|`` is the constructor argument
``n_opponent_actions`` (default ``|U|``, the symmetric game).

* :class:`MinimaxDQN`: vanilla target (target network solves the game).
* :class:`MinimaxDDQN`: double target, the strategy from the online network's game,
  valued on the target network's game (:func:`algos.minimax.double_minimax_value`).
* Policies: :class:`MinimaxDQNPolicy` (MLP), :class:`MinimaxDuelingDQNPolicy` (dueling
  network over joint actions) and their ``MultiInput`` twins for ``Dict`` observations.
  ``joint_head="factored"`` (MLP policies; not the paper's method) builds the joint values
  from state, own-action, reply and ``joint_rank`` interaction terms
  (:class:`FactoredJointQNetwork`, :mod:`algos.policies.factored_joint`).
"""

from __future__ import annotations

import warnings
from typing import Any, ClassVar

import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer, NStepReplayBuffer, ReplayBuffer
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    create_mlp,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.dqn.policies import DQNPolicy, MultiInputPolicy, QNetwork
from torch import nn

from algos.buffers.joint_action_buffer import (
    JointActionDictReplayBuffer,
    JointActionMixin,
    JointActionNStepReplayBuffer,
    JointActionReplayBuffer,
)
from algos.ddqn import TDTargetDQN
from algos.dueling import DuelingDQNPolicy, DuelingQNetwork, MultiInputDuelingDQNPolicy
from algos.minimax import as_matrix, double_minimax_value, maximin_action, solve_matrix_games
from algos.policies.factored_joint import FactoredJointHead, JointHead, check_joint_head

__all__ = [
    "MINIMAX_TWINS",
    "FactoredJointQNetwork",
    "MinimaxDDQN",
    "MinimaxDQN",
    "MinimaxDQNPolicy",
    "MinimaxDuelingDQNPolicy",
    "MultiInputMinimaxDQNPolicy",
    "MultiInputMinimaxDuelingDQNPolicy",
]


class FactoredJointQNetwork(QNetwork):
    """SB3's ``QNetwork`` whose last layer is a :class:`FactoredJointHead` (same outputs)."""

    def __init__(self, *, n_own: int, n_opp: int, rank: int, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.n_own, self.n_opp, self.rank = n_own, n_opp, rank
        trunk = create_mlp(self.features_dim, -1, self.net_arch, self.activation_fn)
        trunk_dim = self.net_arch[-1] if self.net_arch else self.features_dim
        self.q_net = nn.Sequential(*trunk, FactoredJointHead(trunk_dim, n_own, n_opp, rank))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(n_own=self.n_own, n_opp=self.n_opp, rank=self.rank)
        return data


class MinimaxDQNPolicy(DQNPolicy):
    """DQN policy over joint actions that acts with the maximin mixed strategy.

    :param n_opponent_actions: ``|V|``; ``None`` means ``|U|`` (the action space's size).
    :param joint_head: "full" (one output per joint action) or "factored"
        (:class:`FactoredJointQNetwork`; not with the dueling network, which already
        separates a state value).
    :param joint_rank: the factored head's number of interaction terms.
    Other parameters are SB3's ``DQNPolicy``'s; ``q_net_class`` picks the network.
    """

    q_net_class: ClassVar[type[QNetwork]] = QNetwork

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
        n_opponent_actions: int | None = None,
        joint_head: JointHead = "full",
        joint_rank: int = 1,
    ) -> None:
        if not isinstance(action_space, spaces.Discrete):
            raise TypeError(
                f"{type(self).__name__}: the minimax head needs a Discrete action space, "
                f"got {action_space}"
            )
        n_own = int(action_space.n)
        n_opp = n_own if n_opponent_actions is None else int(n_opponent_actions)
        if n_opp < 1:
            raise ValueError(
                f"{type(self).__name__}: n_opponent_actions must be >= 1 or None, "
                f"got {n_opponent_actions}"
            )
        check_joint_head(joint_head, joint_rank)
        if joint_head == "factored" and self.q_net_class is not QNetwork:
            raise ValueError(
                f"{type(self).__name__}: joint_head='factored' builds its own network (it "
                f"already separates a state value); allowed with this policy: 'full'"
            )
        # Read by make_q_net(), which the parent constructor calls.
        self.n_own_actions = n_own
        self.n_opponent_actions = n_opp
        self.joint_head = joint_head
        self.joint_rank = int(joint_rank)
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

    def make_q_net(self) -> QNetwork:
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        net_args["action_space"] = spaces.Discrete(self.n_own_actions * self.n_opponent_actions)
        if self.joint_head == "factored":
            return FactoredJointQNetwork(
                n_own=self.n_own_actions, n_opp=self.n_opponent_actions, rank=self.joint_rank,
                **net_args,
            ).to(self.device)
        return self.q_net_class(**net_args).to(self.device)

    def q_matrix(self, obs: PyTorchObs, target: bool = False) -> th.Tensor:
        """Joint-action Q-values as games ``[B, |U|, |V|]`` (row = own action)."""
        net = self.q_net_target if target else self.q_net
        return as_matrix(net(obs), self.n_own_actions, self.n_opponent_actions)

    def maximin(self, obs: PyTorchObs) -> tuple[th.Tensor, th.Tensor]:
        """Value ``[B]`` and maximin strategy ``[B, |U|]`` of the online network's games."""
        return solve_matrix_games(self.q_matrix(obs))

    def _predict(self, obs: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        return maximin_action(self.q_matrix(obs), deterministic=deterministic)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(n_opponent_actions=self.n_opponent_actions, joint_head=self.joint_head,
                    joint_rank=self.joint_rank)
        return data


class MinimaxDuelingDQNPolicy(MinimaxDQNPolicy):
    """:class:`MinimaxDQNPolicy` with a dueling network: ``Q(s,u,v) = V(s) + A(s,u,v) - mean A``."""

    q_net_class = DuelingQNetwork


class MultiInputMinimaxDQNPolicy(MinimaxDQNPolicy):
    """:class:`MinimaxDQNPolicy` for ``Dict`` observations (SB3's ``CombinedExtractor``)."""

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
        n_opponent_actions: int | None = None,
        joint_head: JointHead = "full",
        joint_rank: int = 1,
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
            n_opponent_actions=n_opponent_actions,
            joint_head=joint_head,
            joint_rank=joint_rank,
        )


class MultiInputMinimaxDuelingDQNPolicy(MultiInputMinimaxDQNPolicy):
    """:class:`MinimaxDuelingDQNPolicy` for ``Dict`` observations."""

    q_net_class = DuelingQNetwork


# Plain policy -> its minimax twin, so that a policy chosen for the plain algorithm (e.g.
# ``DuelingDQNPolicy``) keeps its network when the minimax head is switched on.
MINIMAX_TWINS: dict[type[BasePolicy], type[MinimaxDQNPolicy]] = {
    DQNPolicy: MinimaxDQNPolicy,
    MultiInputPolicy: MultiInputMinimaxDQNPolicy,
    DuelingDQNPolicy: MinimaxDuelingDQNPolicy,
    MultiInputDuelingDQNPolicy: MultiInputMinimaxDuelingDQNPolicy,
}


class MinimaxDQN(TDTargetDQN):
    """DQN with the minimax head: joint-action Q, matrix-game target, maximin acting.

    :param n_opponent_actions: ``|V|``; ``None`` means ``|U|``.
    :param joint_head: "full" (the paper's 49 outputs) or "factored" (state, own-action,
        reply and ``joint_rank`` interaction terms; MLP policies only).
    :param joint_rank: interaction terms of the factored head. Every other parameter is
        SB3's ``DQN``'s. The env must report ``info["opponent_action"]`` each step.
        A plain policy class (``DQNPolicy``, ``DuelingDQNPolicy``, ...) is replaced by its
        twin in :data:`MINIMAX_TWINS`.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpPolicy": MinimaxDQNPolicy,
        "MultiInputPolicy": MultiInputMinimaxDQNPolicy,
        "DuelingMlpPolicy": MinimaxDuelingDQNPolicy,
        "DuelingMultiInputPolicy": MultiInputMinimaxDuelingDQNPolicy,
    }
    policy: MinimaxDQNPolicy

    def __init__(
        self,
        policy: str | type[MinimaxDQNPolicy],
        env: Any,
        *args: Any,
        n_opponent_actions: int | None = None,
        joint_head: JointHead = "full",
        joint_rank: int = 1,
        **kwargs: Any,
    ) -> None:
        check_joint_head(joint_head, joint_rank)
        self.n_opponent_actions = n_opponent_actions
        self.joint_head = joint_head
        self.joint_rank = joint_rank
        super().__init__(policy, env, *args, **kwargs)

    def _setup_model(self) -> None:
        policy_class = MINIMAX_TWINS.get(self.policy_class, self.policy_class)  # type: ignore[arg-type]
        self.policy_class = policy_class
        if not (isinstance(policy_class, type) and issubclass(policy_class, MinimaxDQNPolicy)):
            raise TypeError(
                f"{type(self).__name__}: policy must be a MinimaxDQNPolicy subclass or one of "
                f"{sorted(self.policy_aliases)}, got {self.policy_class}"
            )
        assert isinstance(self.action_space, spaces.Discrete)
        in_policy_kwargs = self.policy_kwargs.get("n_opponent_actions")
        if self.n_opponent_actions is None:
            self.n_opponent_actions = in_policy_kwargs or int(self.action_space.n)
        elif in_policy_kwargs is not None and in_policy_kwargs != self.n_opponent_actions:
            raise ValueError(
                f"{type(self).__name__}: n_opponent_actions={self.n_opponent_actions} but "
                f"policy_kwargs['n_opponent_actions']={in_policy_kwargs}; give one of them"
            )
        self.policy_kwargs = {**self.policy_kwargs, "n_opponent_actions": self.n_opponent_actions}
        if self.joint_head != "full":
            self.policy_kwargs.update(joint_head=self.joint_head, joint_rank=self.joint_rank)
        self._choose_joint_action_buffer()
        n_step_configured = (
            self.replay_buffer_class is JointActionNStepReplayBuffer
            and "n_steps" in self.replay_buffer_kwargs
        )
        with warnings.catch_warnings():
            if n_step_configured:  # SB3 warns that n_steps needs configuring: it is, above
                warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored")
            super()._setup_model()

    def _choose_joint_action_buffer(self) -> None:
        """Pick the joint-action twin of the buffer SB3 would have chosen."""
        if self.replay_buffer_class is None:
            if isinstance(self.observation_space, spaces.Dict):
                self.replay_buffer_class = JointActionDictReplayBuffer
            elif self.n_steps > 1:
                self.replay_buffer_class = JointActionNStepReplayBuffer
                self.replay_buffer_kwargs = {
                    **self.replay_buffer_kwargs,
                    "n_steps": self.n_steps,
                    "gamma": self.gamma,
                }
            else:
                self.replay_buffer_class = JointActionReplayBuffer
        else:
            twins: dict[type[ReplayBuffer], type[ReplayBuffer]] = {
                ReplayBuffer: JointActionReplayBuffer,
                DictReplayBuffer: JointActionDictReplayBuffer,
                NStepReplayBuffer: JointActionNStepReplayBuffer,
            }
            self.replay_buffer_class = twins.get(self.replay_buffer_class, self.replay_buffer_class)
            if not issubclass(self.replay_buffer_class, JointActionMixin):
                raise TypeError(
                    f"{type(self).__name__}: replay_buffer_class must store opponent actions "
                    f"(a JointActionMixin subclass), got {self.replay_buffer_class.__name__}"
                )
        self.replay_buffer_kwargs = {
            **self.replay_buffer_kwargs,
            "n_opponent_actions": self.n_opponent_actions,
        }

    def next_state_values(self, next_observations: PyTorchObs) -> th.Tensor:
        """Value of the target network's matrix game at ``s'``, shape ``[B, 1]``."""
        value, _ = solve_matrix_games(self.policy.q_matrix(next_observations, target=True))
        return value.reshape(-1, 1)


class MinimaxDDQN(MinimaxDQN):
    """Minimax head with the double target: online strategy, target-network valuation."""

    def next_state_values(self, next_observations: PyTorchObs) -> th.Tensor:
        """``min_v sum_u x_u Q_target(s', u, v)``, ``x`` the online game's maximin strategy."""
        q_online = self.policy.q_matrix(next_observations)
        q_target = self.policy.q_matrix(next_observations, target=True)
        return double_minimax_value(q_online, q_target).reshape(-1, 1)
