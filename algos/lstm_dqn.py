"""LSTM-DQN: DQN with a recurrent Q-network trained on replayed sequences (paper Fig. 7).

Acting carries the LSTM state of every env and zeroes it when that env starts an episode.
Training samples ``batch_size`` sequences of ``sequence_length`` transitions from a
:class:`~algos.buffers.SequenceReplayBuffer`, unrolls the online network over each sequence
and the target network over the same sequence shifted by one observation, and regresses

    Q(o_<=t, a_t) -> r_t + gamma * (1 - terminated_t) * max_a Q_target(o_<=t+1, a)

on the unpadded steps (truncated episodes bootstrap from their final observation). With
``n_steps = n > 1`` the target is the n-step return inside the sequence,
``r_t + ... + gamma^(m-1) r_(t+m-1) + gamma^m (1 - terminated) V(o_<=t+m)``, where ``m <= n``
stops at the episode's end and at the sequence's last step (:func:`n_step_sequence_targets`);
``n_steps = 1`` (the paper's) is the one-step target above. The
recurrent state at a sequence's start is zero, as in the paper, or with
``initial_state="stored"`` the state the acting network had (R2D2); ``burn_in`` steps before
the start warm it up without gradient.

Switches: ``double_q`` (target action from the online network) and ``minimax`` (paper
Algorithm 2): Q over joint actions ``u * n_opp + v``, the opponent's action read from
``info["opponent_action"]``, the target bootstrapping from the value of the next state's
matrix game (``algos.minimax.solve_matrix_games`` over the whole unrolled batch at once), and
acting with the maximin mixed strategy. ``opponent_model`` (with ``minimax``; not the paper's
method) keeps the joint-action values but learns ``p(v | o_<=t)`` from the stored opponent
actions (a cross-entropy term added to the TD loss) and replaces the maximin by the best
response to that model, in acting and in the target:
``V(o) = max_u sum_v p(v | o) Q_target(o, u, v)`` (the model and values of the target network;
with ``double_q`` the online network's model and values pick ``u``). Without ``minimax`` the
model is an auxiliary task only: its cross-entropy joins the TD loss on the same network, and
acting and targets are the plain learner's. ``opponent_model_weight`` scales that
cross-entropy, so the model's pull on the shared features can be told apart from its use.
``uniform_reply`` (with ``minimax``; not the paper's method) acts and bootstraps as the best
response to a uniformly random reply, ``V(o) = max_u mean_v Q_target(o, u, v)``.
``joint_head="factored"`` (with ``minimax``; not the paper's method) builds the joint values
from state, own-action, reply and ``joint_rank`` interaction terms
(:mod:`algos.policies.factored_joint`), so every decision's TD error reaches every entry of
the game; targets and acting are unchanged. Everything else (exploration schedule, target
updates with ``tau`` / ``target_update_interval``, callbacks, logging, save/load) is SB3's
DQN.
"""

from __future__ import annotations

import io
import math
import pathlib
import warnings
from collections.abc import Sequence
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_pkl
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from torch.nn import functional as F

from algos.buffers.sequence_buffer import INITIAL_STATES, SequenceReplayBuffer, SequenceSamples
from algos.losses import check_loss, td_loss
from algos.minimax import double_minimax_value, solve_matrix_games
from algos.policies.factored_joint import JointHead, check_joint_head
from algos.policies.recurrent_q import RecurrentQNetwork, RecurrentQPolicy

SelfLSTMDQN = TypeVar("SelfLSTMDQN", bound="LSTMDQN")


class LSTMDQN(DQN):
    """Recurrent DQN (FC -> LSTM -> FC) on sequences, SB3 ``DQN`` API.

    Arguments beyond SB3's ``DQN`` (whose meaning and defaults are kept):

    :param sequence_length: transitions per sampled training sequence (paper "Timestep" 100).
    :param burn_in: steps before each sequence used only to warm up the recurrent state.
    :param initial_state: "zero" (the paper: state reset before each update) or "stored"
        (the acting network's state kept in the buffer, R2D2).
    :param state_stride: with ``initial_state="stored"``, keep the state every this many steps.
    :param lstm_hidden_size: LSTM units.
    :param fc_before: sizes of the FC layers before the LSTM.
    :param fc_after: sizes of the FC layers between the LSTM and the Q head.
    :param minimax: Q over joint actions, matrix-game target, maximin acting.
    :param n_opponent_actions: ``|V|`` for minimax; None means ``|U|``.
    :param opponent_model: learn a model of the opponent's action from the stored replies;
        with ``minimax``, act and bootstrap as the best response to it instead of the maximin,
        without, only its cross-entropy is added to the loss (an auxiliary task).
    :param opponent_model_weight: the factor of the model's cross-entropy in the loss.
    :param uniform_reply: with ``minimax``, act and bootstrap as the best response to a
        uniformly random reply instead of the maximin.
    :param joint_head: with ``minimax``, "full" (one output per joint action, the paper's) or
        "factored" (state, own-action, reply and low-rank interaction terms).
    :param joint_rank: interaction terms of the factored head.
    :param double_q: target action chosen by the online network (for minimax: the online
        network's maximin strategy, valued on the target network's game).
    :param loss: "huber" (SB3's DQN) or "mse" (the paper's Eq. 22).
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "MlpLstmPolicy": RecurrentQPolicy,
        "MultiInputLstmPolicy": RecurrentQPolicy,
    }
    policy: RecurrentQPolicy
    q_net: RecurrentQNetwork
    q_net_target: RecurrentQNetwork
    replay_buffer: SequenceReplayBuffer
    buffer_class: ClassVar[type[SequenceReplayBuffer]] = SequenceReplayBuffer

    def __init__(
        self,
        policy: str | type[RecurrentQPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 32,
        tau: float = 1.0,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = 4,
        gradient_steps: int = 1,
        replay_buffer_class: type[SequenceReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        target_update_interval: int = 10000,
        exploration_fraction: float = 0.1,
        exploration_initial_eps: float = 1.0,
        exploration_final_eps: float = 0.05,
        max_grad_norm: float = 10,
        sequence_length: int = 100,
        burn_in: int = 0,
        initial_state: str = "zero",
        state_stride: int = 10,
        lstm_hidden_size: int = 256,
        fc_before: Sequence[int] = (256,),
        fc_after: Sequence[int] = (256,),
        minimax: bool = False,
        n_opponent_actions: int | None = None,
        opponent_model: bool = False,
        opponent_model_weight: float = 1.0,
        joint_head: JointHead = "full",
        joint_rank: int = 1,
        uniform_reply: bool = False,
        double_q: bool = False,
        loss: str = "huber",
        n_steps: int = 1,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ) -> None:
        if initial_state not in INITIAL_STATES:
            raise ValueError(f"initial_state={initial_state!r}; allowed values: {INITIAL_STATES}")
        check_loss(loss)
        for name, value, minimum in (
            ("sequence_length", sequence_length, 1),
            ("burn_in", burn_in, 0),
            ("state_stride", state_stride, 1),
            ("lstm_hidden_size", lstm_hidden_size, 1),
            ("n_steps", n_steps, 1),
        ):
            if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
                raise ValueError(f"{name}={value!r}; allowed values: integers >= {minimum}")
        if n_opponent_actions is not None and not (minimax or opponent_model):
            raise ValueError("n_opponent_actions is only used with minimax=True or opponent_model")
        if uniform_reply and (not minimax or opponent_model):
            raise ValueError("uniform_reply is only used with minimax=True and no opponent_model")
        if isinstance(opponent_model_weight, bool) or not (
            isinstance(opponent_model_weight, int | float) and 0 < opponent_model_weight < math.inf
        ):
            raise ValueError(
                f"opponent_model_weight={opponent_model_weight!r}; "
                "allowed values: finite numbers > 0"
            )
        if opponent_model_weight != 1.0 and not opponent_model:
            raise ValueError("opponent_model_weight is only used with opponent_model=True")
        check_joint_head(joint_head, joint_rank)
        if joint_head != "full" and not minimax:
            raise ValueError(f"joint_head={joint_head!r} is only used with minimax=True")
        if n_opponent_actions is not None and (
            not isinstance(n_opponent_actions, int) or n_opponent_actions < 1
        ):
            raise ValueError(
                f"n_opponent_actions={n_opponent_actions!r}; allowed values: None or integers >= 1"
            )
        self.sequence_length = sequence_length
        self.burn_in = burn_in
        self.initial_state = initial_state
        self.state_stride = state_stride
        self.lstm_hidden_size = lstm_hidden_size
        self.fc_before = tuple(fc_before)
        self.fc_after = tuple(fc_after)
        self.minimax = minimax
        self.n_opponent_actions = n_opponent_actions
        self.opponent_model = bool(opponent_model)
        self.opponent_model_weight = float(opponent_model_weight)
        self.uniform_reply = bool(uniform_reply)
        self.joint_head = joint_head
        self.joint_rank = joint_rank
        self.double_q = double_q
        self.loss = loss
        # Acting state per env: (h, c) before the next step, and which envs start an episode.
        self._rollout_state: tuple[np.ndarray, np.ndarray] | None = None
        self._state_before_step: tuple[np.ndarray, np.ndarray] | None = None
        self._rollout_episode_starts: np.ndarray | None = None
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            target_update_interval=target_update_interval,
            exploration_fraction=exploration_fraction,
            exploration_initial_eps=exploration_initial_eps,
            exploration_final_eps=exploration_final_eps,
            max_grad_norm=max_grad_norm,
            n_steps=n_steps,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )
        if _init_setup_model:
            self._setup_model()

    # ------------------------------------------------------------------ setup
    def _setup_model(self) -> None:
        if self.reads_replies and self.n_opponent_actions is None:
            assert isinstance(self.action_space, spaces.Discrete)
            self.n_opponent_actions = int(self.action_space.n)
        if self.replay_buffer_class is None:
            self.replay_buffer_class = self.buffer_class
        if not issubclass(self.replay_buffer_class, SequenceReplayBuffer):
            raise ValueError(
                f"replay_buffer_class={self.replay_buffer_class.__name__}; "
                "allowed values: SequenceReplayBuffer and its subclasses"
            )
        self.replay_buffer_kwargs = {
            **self._buffer_kwargs(),
            **self.replay_buffer_kwargs,
        }
        if self.replay_buffer is None:
            self.replay_buffer = self._make_replay_buffer()
        self.policy_kwargs = {
            "fc_before": self.fc_before,
            "lstm_hidden_size": self.lstm_hidden_size,
            "fc_after": self.fc_after,
            **self.policy_kwargs,
            "n_opponent_actions": self.n_opponent_actions if self.reads_replies else None,
            "minimax": self.minimax,
            "opponent_model": self.opponent_model,
            "uniform_reply": self.uniform_reply,
            "joint_head": self.joint_head,
            "joint_rank": self.joint_rank,
        }
        with warnings.catch_warnings():
            # SB3 warns that a custom buffer ignores n_steps: this one reads it (the targets).
            warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored")
            super()._setup_model()
        self._explore_rng = np.random.default_rng(self.seed)

    @property
    def reads_replies(self) -> bool:
        """Whether training reads the opponent's stored actions (the joint head or the model)."""
        return bool(self.minimax or self.opponent_model)

    def _make_replay_buffer(self) -> SequenceReplayBuffer:
        """Build the buffer here (not in SB3) so subclasses can hand it runtime-only objects."""
        assert self.replay_buffer_class is not None
        return self.replay_buffer_class(
            self.buffer_size,
            self.observation_space,
            self.action_space,
            device=self.device,
            n_envs=self.n_envs,
            **self.replay_buffer_kwargs,
            **self._runtime_buffer_kwargs(),
        )

    def _runtime_buffer_kwargs(self) -> dict[str, Any]:
        """Buffer arguments that are not saved with the model (e.g. the env)."""
        return {}

    def _buffer_kwargs(self) -> dict[str, Any]:
        return {
            "sequence_length": self.sequence_length,
            "burn_in": self.burn_in,
            "initial_state": self.initial_state,
            "lstm_hidden_size": self.lstm_hidden_size,
            "state_stride": self.state_stride,
            "n_opponent_actions": self.n_opponent_actions if self.reads_replies else None,
            "seed": self.seed,
        }

    def _excluded_save_params(self) -> list[str]:
        return [
            *super()._excluded_save_params(),
            "_rollout_state",
            "_state_before_step",
            "_rollout_episode_starts",
        ]

    def load_replay_buffer(
        self, path: str | pathlib.Path | io.BufferedIOBase, truncate_last_traj: bool = True
    ) -> None:
        """Load a pickled :class:`SequenceReplayBuffer` (SB3's loader insists on ReplayBuffer)."""
        del truncate_last_traj  # an unfinished episode is never sampled past its last step
        buffer = load_from_pkl(path, self.verbose)
        if not isinstance(buffer, SequenceReplayBuffer):
            raise ValueError(f"{path}: not a SequenceReplayBuffer but {type(buffer).__name__}")
        buffer.device = self.device
        self.replay_buffer = buffer

    # ----------------------------------------------------------------- acting
    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ) -> tuple[int, Any]:
        restarted = reset_num_timesteps or self._last_obs is None
        result = super()._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        if restarted or self._rollout_state is None:
            self._reset_rollout_state()
        return result

    def _reset_rollout_state(self) -> None:
        shape = (1, self.n_envs, self.lstm_hidden_size)
        self._rollout_state = (np.zeros(shape, np.float32), np.zeros(shape, np.float32))
        self._rollout_episode_starts = np.ones(self.n_envs, dtype=bool)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Recurrent ``predict``; when not deterministic each env explores with prob. epsilon."""
        actions, new_state = self.policy.predict(observation, state, episode_start, deterministic)
        if not deterministic and self.exploration_rate > 0:
            flat = np.atleast_1d(actions)
            explore = self._explore_rng.random(flat.shape[0]) < self.exploration_rate
            if explore.any():
                n = int(self.action_space.n)  # type: ignore[attr-defined]
                flat = flat.copy()
                flat[explore] = self._explore_rng.integers(n, size=int(explore.sum()))
            actions = flat.reshape(np.shape(actions))
        return actions, new_state

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Act for every env carrying its LSTM state (random actions during warm-up)."""
        assert self._rollout_state is not None and self._rollout_episode_starts is not None
        keep = (1.0 - self._rollout_episode_starts.astype(np.float32)).reshape(1, -1, 1)
        state_in = (self._rollout_state[0] * keep, self._rollout_state[1] * keep)
        self._state_before_step = state_in
        actions, new_state = self.predict(self._last_obs, state_in, None, deterministic=False)
        self._rollout_state = (new_state[0], new_state[1])
        if self.num_timesteps < learning_starts:
            actions = np.array([self.action_space.sample() for _ in range(n_envs)])
        actions = np.asarray(actions).reshape(n_envs)
        return actions, actions

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store the step with the state it was acted from; mark envs that start anew."""
        if self._vec_normalize_env is not None:
            stored_new_obs = self._vec_normalize_env.get_original_obs()
            reward = self._vec_normalize_env.get_original_reward()
            last_obs = self._last_original_obs
        else:
            stored_new_obs, last_obs = new_obs, self._last_obs
        next_obs = _with_terminal_observations(stored_new_obs, dones, infos)
        if self._vec_normalize_env is not None:
            for i, done in enumerate(dones):
                if done and infos[i].get("terminal_observation") is not None:
                    _set_env_obs(
                        next_obs,
                        i,
                        self._vec_normalize_env.unnormalize_obs(infos[i]["terminal_observation"]),
                    )
        assert isinstance(replay_buffer, SequenceReplayBuffer)
        replay_buffer.add(
            last_obs,  # type: ignore[arg-type]
            next_obs,
            buffer_action,
            reward,
            dones,
            infos,
            lstm_state=self._state_before_step,
        )
        self._last_obs = new_obs
        if self._vec_normalize_env is not None:
            self._last_original_obs = stored_new_obs
        self._rollout_episode_starts = np.asarray(dones, dtype=bool).copy()

    # --------------------------------------------------------------- training
    def _initial_states(
        self, samples: SequenceSamples
    ) -> tuple[tuple[th.Tensor, th.Tensor] | None, tuple[th.Tensor, th.Tensor] | None]:
        """States for online and target networks at the sequence start (burn-in applied)."""
        state = samples.initial_state
        if samples.burn_in_observations is None:
            return state, state
        assert samples.burn_in_mask is not None
        features = self.policy.features(samples.burn_in_observations, 2)
        if state is None:
            state = self.q_net.initial_state(features.shape[0], self.device)
        with th.no_grad():
            online = self.q_net.burn_in(features, samples.burn_in_mask, state)
            target = self.q_net_target.burn_in(features, samples.burn_in_mask, state)
        return online, target

    def sequence_targets(
        self,
        samples: SequenceSamples,
        target_state: tuple[th.Tensor, th.Tensor] | None = None,
        q_online_next: th.Tensor | None = None,
    ) -> th.Tensor:
        """TD targets ``(B, L)`` from the target network unrolled over ``o_0 .. o_L``."""
        features = self.policy.features(samples.observations, 2)
        with th.no_grad():
            q_target, _ = self.q_net_target(features, target_state)
            q_next = q_target[:, 1:]  # (B, L, n_outputs): Q_target(o_<=t+1)
            next_values = self._next_values(q_next, q_online_next)
        if self.n_steps == 1:
            not_end = 1.0 - samples.terminated
            return samples.rewards + self.gamma * not_end * next_values
        return n_step_sequence_targets(samples.rewards, samples.terminated, samples.mask,
                                       next_values, self.gamma, self.n_steps)

    def _next_values(self, q_next: th.Tensor, q_online_next: th.Tensor | None) -> th.Tensor:
        batch, length, _ = q_next.shape
        if self.policy.best_responds:
            expected = self.policy.expected_q(q_next)  # (B, L, |U|)
            if self.double_q:
                assert q_online_next is not None
                best = self.policy.expected_q(q_online_next).argmax(dim=-1, keepdim=True)
                return expected.gather(-1, best).squeeze(-1)
            return expected.max(dim=-1).values
        if self.minimax:
            games = self.policy.joint_q(q_next).reshape(batch * length, *self._game_shape())
            if self.double_q:
                assert q_online_next is not None
                online = self.policy.joint_q(q_online_next)
                online = online.reshape(batch * length, *self._game_shape())
                values = double_minimax_value(online, games)
            else:
                values, _ = solve_matrix_games(games)
            return values.reshape(batch, length)
        q_next = self.policy.own_q(q_next)
        if self.double_q:
            assert q_online_next is not None
            best = self.policy.own_q(q_online_next).argmax(dim=-1, keepdim=True)
            return q_next.gather(-1, best).squeeze(-1)
        return q_next.max(dim=-1).values

    def _game_shape(self) -> tuple[int, int]:
        assert self.n_opponent_actions is not None
        return int(self.action_space.n), int(self.n_opponent_actions)  # type: ignore[attr-defined]

    def sequence_loss(self, samples: SequenceSamples) -> th.Tensor:
        """Masked TD loss of one batch of sequences (the graph for one gradient step)."""
        online_state, target_state = self._initial_states(samples)
        features = self.policy.features(samples.observations, 2)
        length = samples.actions.shape[1]
        if self.double_q:
            q_all, _ = self.q_net(features, online_state)
            q_online, q_online_next = q_all[:, :length], q_all[:, 1:].detach()
        else:
            q_online, _ = self.q_net(features[:, :length], online_state)
            q_online_next = None
        taken = samples.actions
        if self.minimax:
            assert samples.opponent_actions is not None and self.n_opponent_actions is not None
            taken = taken * self.n_opponent_actions + samples.opponent_actions
        q_taken = q_online.gather(-1, taken.unsqueeze(-1)).squeeze(-1)
        targets = self.sequence_targets(samples, target_state, q_online_next)
        per_step = td_loss(q_taken, targets, self.loss, reduction="none")
        if self.opponent_model:  # the model's cross-entropy on the opponent's actual action
            assert samples.opponent_actions is not None
            logits = self.policy.opponent_logits(q_online)
            per_step = per_step + self.opponent_model_weight * F.cross_entropy(
                logits.reshape(-1, logits.shape[-1]), samples.opponent_actions.reshape(-1),
                reduction="none").view_as(per_step)
        return (per_step * samples.mask).sum() / samples.mask.sum().clamp_min(1.0)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        losses = []
        for _ in range(gradient_steps):
            samples = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            loss = self.sequence_loss(samples)
            losses.append(loss.item())
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.q_net.parameters(), self.max_grad_norm)
            self.policy.optimizer.step()
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/loss", float(np.mean(losses)))

    def learn(
        self: SelfLSTMDQN,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "LSTMDQN",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfLSTMDQN:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )


def n_step_sequence_targets(
    rewards: th.Tensor,
    terminated: th.Tensor,
    mask: th.Tensor,
    next_values: th.Tensor,
    gamma: float,
    n_steps: int,
) -> th.Tensor:
    """n-step TD targets ``(B, L)`` of replayed sequences, all arguments ``(B, L)``.

    ``next_values[:, t]`` is the bootstrap value of ``o_<=t+1``. Each step ``t`` sums the
    rewards of up to ``n_steps`` steps ``t .. t+m-1`` and adds ``gamma^m`` times the value
    after the last of them, or nothing where that step ended the episode (``terminated``).
    The sum stops early at the episode's last step (``mask`` falls to 0 after it: a
    truncated episode bootstraps from its final observation) and at the sequence's last
    step (a sequence cannot see further). Padded steps (``mask == 0``) get 0.
    """
    length = rewards.shape[1]

    def ahead(x: th.Tensor, k: int) -> th.Tensor:
        """``x[:, t + k]``, zero past the sequence's end."""
        return F.pad(x[:, k:], (0, k)) if k else x

    targets = th.zeros_like(rewards)
    going = mask.clone()  # 1 while step t + k is summed
    for k in range(min(n_steps, length)):
        step_valid = going * ahead(mask, k)
        ended = ahead(terminated, k)
        targets = targets + step_valid * gamma**k * ahead(rewards, k)
        last = step_valid if k == n_steps - 1 else step_valid * th.maximum(
            ended, 1.0 - ahead(mask, k + 1))
        targets = targets + last * (1.0 - ended) * gamma ** (k + 1) * ahead(next_values, k)
        going = step_valid - last
    return targets


def _set_env_obs(obs: np.ndarray | dict[str, np.ndarray], i: int, value: Any) -> None:
    if isinstance(obs, dict):
        for key in obs:
            obs[key][i] = value[key]
    else:
        obs[i] = value


def _with_terminal_observations(
    new_obs: np.ndarray | dict[str, np.ndarray], dones: np.ndarray, infos: list[dict[str, Any]]
) -> np.ndarray | dict[str, np.ndarray]:
    """``new_obs`` with each finished env's reset observation replaced by its final one."""
    if isinstance(new_obs, dict):
        next_obs: np.ndarray | dict[str, np.ndarray] = {k: v.copy() for k, v in new_obs.items()}
    else:
        next_obs = np.array(new_obs, copy=True)
    for i, done in enumerate(dones):
        if done and infos[i].get("terminal_observation") is not None:
            _set_env_obs(next_obs, i, infos[i]["terminal_observation"])
    return next_obs
