"""Replay buffer of whole episodes, sampled as fixed-length sequences for recurrent Q-learning.

Layout: one circular stream of ``rows`` per env (SB3's ``(rows, n_envs, ...)`` arrays). A row is
either a transition (its observation, action, reward, flags) or, once per episode, the
episode's final observation. The next observation of transition row ``i`` is row ``i + 1``, so
observations are stored once per step plus one per episode, with no separate ``next_obs``
copy. Every row carries its position in the episode, which tells where episodes start and end
without a scan and keeps samples from leaking across episode edges.

A sample is ``batch`` sequences. Each starts at a transition drawn uniformly, covers
``sequence_length`` transitions (``sequence_length + 1`` observations), and is padded past the
end of its episode with ``mask == 0``. The recurrent state at the start is either zero (the
paper: reset before every update) or, with ``initial_state="stored"``, the state the acting
network had there (R2D2). With ``burn_in > 0`` the observations before the start are returned
too (left-padded where the episode begins later) so the learner can warm the state up first.
Stored states are kept in float16 every ``state_stride`` rows; burn-in then starts at the
stored state at or before ``start - burn_in``, so it spans up to ``burn_in + state_stride - 1``
steps.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import BaseBuffer
from stable_baselines3.common.vec_env import VecNormalize

INITIAL_STATES = ("zero", "stored")

TensorObs = th.Tensor | dict[str, th.Tensor]
NumpyObs = np.ndarray | dict[str, np.ndarray]


class SequenceSamples(NamedTuple):
    """A batch of ``B`` sequences of ``L`` transitions; padded steps have ``mask == 0``."""

    observations: TensorObs  # (B, L + 1, *obs_shape): o_t .. o_{t+L}
    actions: th.Tensor  # (B, L) int64
    rewards: th.Tensor  # (B, L) float32
    terminated: th.Tensor  # (B, L) float32, 1 where the episode ended without truncation
    mask: th.Tensor  # (B, L) float32, 1 on real transitions of the sampled episode
    opponent_actions: th.Tensor | None  # (B, L) int64 when opponent actions are stored
    burn_in_observations: TensorObs | None  # (B, K, *obs_shape) before o_t, left-padded
    burn_in_mask: th.Tensor | None  # (B, K) bool, True on real burn-in steps
    initial_state: tuple[th.Tensor, th.Tensor] | None  # (1, B, H) each; None = zero


def _action_dtype(n: int) -> type[np.integer]:
    return np.int16 if n <= np.iinfo(np.int16).max else np.int64


class SequenceReplayBuffer(BaseBuffer):
    """Episode-structured replay for recurrent DQN (``add`` follows SB3's ``ReplayBuffer``).

    :param buffer_size: capacity in rows (transitions plus one final observation per episode).
    :param sequence_length: transitions per sampled sequence (the paper's "Timestep").
    :param burn_in: steps before each sequence returned for warming up the recurrent state.
    :param initial_state: "zero" (the paper) or "stored" (R2D2's stored recurrent state).
    :param lstm_hidden_size: size of ``h`` and ``c``; needed for ``initial_state="stored"``.
    :param state_stride: keep the stored state every this many rows (memory / staleness).
    :param n_opponent_actions: when set, ``infos[i]["opponent_action"]`` is stored per step.
    :param handle_timeout_termination: treat ``TimeLimit.truncated`` as a cut, not an end.
    :param seed: seeds the sampling generator (the algorithm passes its own seed).
    """

    observations: NumpyObs

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        sequence_length: int = 100,
        burn_in: int = 0,
        initial_state: str = "zero",
        lstm_hidden_size: int | None = None,
        state_stride: int = 10,
        n_opponent_actions: int | None = None,
        handle_timeout_termination: bool = True,
        seed: int | None = None,
    ) -> None:
        super().__init__(buffer_size, observation_space, action_space, device, n_envs=n_envs)
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(f"action_space must be Discrete, got {action_space}")
        _check_int("sequence_length", sequence_length, 1)
        _check_int("burn_in", burn_in, 0)
        _check_int("state_stride", state_stride, 1)
        if initial_state not in INITIAL_STATES:
            raise ValueError(f"initial_state={initial_state!r}; allowed values: {INITIAL_STATES}")
        if initial_state == "stored":
            if lstm_hidden_size is None:
                raise ValueError('initial_state="stored" needs lstm_hidden_size')
            _check_int("lstm_hidden_size", lstm_hidden_size, 1)
        if n_opponent_actions is not None:
            _check_int("n_opponent_actions", n_opponent_actions, 1)
        del optimize_memory_usage  # storage is always compact
        self.sequence_length = int(sequence_length)
        self.burn_in = int(burn_in)
        self.initial_state = initial_state
        self.lstm_hidden_size = lstm_hidden_size
        self.state_stride = int(state_stride)
        self.n_opponent_actions = n_opponent_actions
        self.handle_timeout_termination = handle_timeout_termination
        self.rng = np.random.default_rng(seed)

        self.rows = max(buffer_size // n_envs, self.sequence_length + self.burn_in + 2)
        self.buffer_size = self.rows
        rows, n = self.rows, n_envs
        self.observations = self._allocate_observations(observation_space, rows, n)
        self.actions = np.zeros((rows, n), _action_dtype(int(action_space.n)))
        self.rewards = np.zeros((rows, n), np.float32)
        self.terminated = np.zeros((rows, n), np.bool_)
        self.is_transition = np.zeros((rows, n), np.bool_)
        self.position_in_episode = np.zeros((rows, n), np.int32)
        self.opponent_actions = (
            np.zeros((rows, n), _action_dtype(n_opponent_actions)) if n_opponent_actions else None
        )
        self.n_state_slots = -(-rows // self.state_stride)
        self.lstm_states = (
            np.zeros((self.n_state_slots, n, 2, lstm_hidden_size), np.float16)
            if initial_state == "stored" and lstm_hidden_size
            else None
        )
        # Per env: absolute number of rows written, and the running episode's length so far.
        self.env_rows_written = np.zeros(n, np.int64)
        self.episode_step = np.zeros(n, np.int64)

    # ------------------------------------------------------------------ storage
    @staticmethod
    def _allocate_observations(space: spaces.Space, rows: int, n_envs: int) -> NumpyObs:
        if isinstance(space, spaces.Dict):
            return {
                key: np.zeros((rows, n_envs, *sub.shape), sub.dtype)
                for key, sub in space.spaces.items()
            }
        return np.zeros((rows, n_envs, *space.shape), space.dtype)

    def nbytes(self) -> int:
        """Bytes held by the storage arrays (what capacity planning needs)."""
        arrays: list[np.ndarray] = [
            self.actions,
            self.rewards,
            self.terminated,
            self.is_transition,
            self.position_in_episode,
        ]
        if isinstance(self.observations, dict):
            arrays += list(self.observations.values())
        else:
            arrays.append(self.observations)
        arrays += [a for a in (self.opponent_actions, self.lstm_states) if a is not None]
        arrays += self._extra_arrays()
        return int(sum(a.nbytes for a in arrays))

    def _extra_arrays(self) -> list[np.ndarray]:
        return []

    def size(self) -> int:
        return int(np.minimum(self.env_rows_written, self.rows).sum())

    def reset(self) -> None:
        super().reset()
        self.env_rows_written[:] = 0
        self.episode_step[:] = 0

    def _write_obs(self, row: int, env: int, obs: NumpyObs, source: int) -> None:
        if isinstance(self.observations, dict):
            assert isinstance(obs, dict)
            for key, store in self.observations.items():
                store[row, env] = np.asarray(obs[key])[source]
        else:
            self.observations[row, env] = np.asarray(obs)[source]

    def add(  # type: ignore[override]
        self,
        obs: NumpyObs,
        next_obs: NumpyObs,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
        lstm_state: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Store one step of every env; ``next_obs`` is kept only where the episode ended.

        ``lstm_state`` is the acting network's ``(h, c)`` before this step, each
        ``(1, n_envs, hidden)``; it is needed when ``initial_state="stored"``.
        """
        action = np.asarray(action).reshape(self.n_envs)
        reward = np.asarray(reward, np.float32).reshape(self.n_envs)
        done = np.asarray(done, np.bool_).reshape(self.n_envs)
        if self.lstm_states is not None and lstm_state is None:
            raise ValueError('initial_state="stored" needs lstm_state in add()')
        for env in range(self.n_envs):
            absolute = int(self.env_rows_written[env])
            row = absolute % self.rows
            self._write_obs(row, env, obs, env)
            self.actions[row, env] = action[env]
            self.rewards[row, env] = reward[env]
            truncated = self.handle_timeout_termination and bool(
                infos[env].get("TimeLimit.truncated", False)
            )
            self.terminated[row, env] = done[env] and not truncated
            self.is_transition[row, env] = True
            self.position_in_episode[row, env] = self.episode_step[env]
            if self.opponent_actions is not None:
                if "opponent_action" not in infos[env]:
                    raise KeyError(
                        "n_opponent_actions is set (minimax) but info has no 'opponent_action'"
                        f"; info keys: {sorted(infos[env])}"
                    )
                self.opponent_actions[row, env] = int(infos[env]["opponent_action"])
            if self.lstm_states is not None and absolute % self.state_stride == 0:
                assert lstm_state is not None
                slot = (absolute // self.state_stride) % self.n_state_slots
                self.lstm_states[slot, env, 0] = lstm_state[0][0, env]
                self.lstm_states[slot, env, 1] = lstm_state[1][0, env]
            self._add_extra(row, env, infos[env])
            self.env_rows_written[env] += 1
            self.episode_step[env] += 1
            if done[env]:
                self._end_episode(env, next_obs)
        self.pos = int(self.env_rows_written.max() % self.rows)
        self.full = bool(self.env_rows_written.max() >= self.rows)

    def _add_extra(self, row: int, env: int, info: dict[str, Any]) -> None:
        """Hook for subclasses storing more per step."""

    def _end_episode(self, env: int, next_obs: NumpyObs) -> None:
        absolute = int(self.env_rows_written[env])
        row = absolute % self.rows
        self._write_obs(row, env, next_obs, env)
        self.is_transition[row, env] = False
        self.terminated[row, env] = False
        self.position_in_episode[row, env] = self.episode_step[env]
        self._on_episode_end(env, absolute, int(self.episode_step[env]))
        self.env_rows_written[env] += 1
        self.episode_step[env] = 0

    def _on_episode_end(self, env: int, final_absolute: int, length: int) -> None:
        """Hook: the episode of ``env`` ended with its final observation at ``final_absolute``."""

    # ----------------------------------------------------------------- sampling
    def _oldest(self, env: np.ndarray) -> np.ndarray:
        return np.maximum(self.env_rows_written[env] - self.rows, 0)

    def _draw_candidates(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Uniform (env, absolute row) pairs over everything currently stored."""
        filled = np.minimum(self.env_rows_written, self.rows)
        k = self.rng.integers(0, int(filled.sum()), size=n)
        env = np.searchsorted(np.cumsum(filled), k, side="right")
        start = np.cumsum(filled) - filled
        absolute = self._oldest(env) + (k - start[env])
        return env, absolute

    def _valid_starts(self, env: np.ndarray, absolute: np.ndarray) -> np.ndarray:
        """Transitions whose next observation is stored and whose burn-in start is kept."""
        row = absolute % self.rows
        ok = self.is_transition[row, env] & (absolute + 1 < self.env_rows_written[env])
        window = self._window_start(env, absolute)
        return ok & (window >= self._oldest(env))

    def _window_start(self, env: np.ndarray, absolute: np.ndarray) -> np.ndarray:
        """Absolute row where the recurrent state starts: a stored state or an episode start."""
        row = absolute % self.rows
        episode_start = absolute - self.position_in_episode[row, env]
        window = absolute - self.burn_in
        if self.initial_state == "stored":
            window = window - window % self.state_stride
            return np.maximum(window, episode_start)
        return np.maximum(np.maximum(window, episode_start), self._oldest(env))

    def sample_starts(self, batch_size: int) -> tuple[np.ndarray, np.ndarray]:
        """Draw ``batch_size`` valid sequence starts by rejection (few rows are rejected)."""
        envs: list[np.ndarray] = []
        starts: list[np.ndarray] = []
        found, tries = 0, 0
        while found < batch_size:
            env, absolute = self._draw_candidates(2 * batch_size)
            keep = self._valid_starts(env, absolute)
            envs.append(env[keep])
            starts.append(absolute[keep])
            found += int(keep.sum())
            tries += 1
            if tries > 1000:
                raise RuntimeError(
                    "no transition with a stored next observation to sample from; "
                    "raise learning_starts"
                )
        return np.concatenate(envs)[:batch_size], np.concatenate(starts)[:batch_size]

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> SequenceSamples:  # type: ignore[override]
        env_idx, start = self.sample_starts(batch_size)
        return self._get_samples(env_idx, start, env)

    def _gather_obs(self, rows: np.ndarray, env_idx: np.ndarray) -> NumpyObs:
        columns = env_idx[:, None]
        if isinstance(self.observations, dict):
            return {key: store[rows, columns] for key, store in self.observations.items()}
        return self.observations[rows, columns]

    def _sequence_mask(self, env_idx: np.ndarray, absolute: np.ndarray) -> np.ndarray:
        """(B, T) True where row ``absolute[b, i]`` is a transition of the sampled episode."""
        columns = env_idx[:, None]
        rows = absolute % self.rows
        offset = absolute - absolute[:, :1]
        same_episode = self.position_in_episode[rows, columns] == (
            self.position_in_episode[rows[:, :1], columns] + offset
        )
        written = absolute + 1 < self.env_rows_written[env_idx][:, None]
        return same_episode & written & self.is_transition[rows, columns]

    def _get_samples(  # type: ignore[override]
        self, env_idx: np.ndarray, start: np.ndarray, env: VecNormalize | None = None
    ) -> SequenceSamples:
        length = self.sequence_length
        absolute = start[:, None] + np.arange(length + 1)
        rows = absolute % self.rows
        columns = env_idx[:, None]
        mask = self._sequence_mask(env_idx, absolute[:, :length])
        observations = self._gather_obs(rows, env_idx)
        burn_obs, burn_mask, state = self._burn_in(env_idx, start)
        observations, burn_obs = self._transform_observations(
            env_idx, start, observations, burn_obs
        )
        rewards = self._rewards(env_idx, absolute[:, :length], observations, mask)
        opponent = (
            None
            if self.opponent_actions is None
            else self.to_torch(self.opponent_actions[rows[:, :length], columns].astype(np.int64))
        )
        return SequenceSamples(
            observations=self._obs_to_torch(observations, env),
            actions=self.to_torch(self.actions[rows[:, :length], columns].astype(np.int64)),
            rewards=self.to_torch(np.where(mask, rewards, 0.0).astype(np.float32)),
            terminated=self.to_torch((self.terminated[rows[:, :length], columns] & mask).astype(
                np.float32
            )),
            mask=self.to_torch(mask.astype(np.float32)),
            opponent_actions=opponent,
            burn_in_observations=None if burn_obs is None else self._obs_to_torch(burn_obs, env),
            burn_in_mask=None if burn_mask is None else self.to_torch(burn_mask),
            initial_state=state,
        )

    def _burn_in(
        self, env_idx: np.ndarray, start: np.ndarray
    ) -> tuple[NumpyObs | None, np.ndarray | None, tuple[th.Tensor, th.Tensor] | None]:
        """Burn-in observations (left-padded), their mask, and the state they start from."""
        window = self._window_start(env_idx, start)
        lengths = start - window
        state = None
        if self.lstm_states is not None:
            row = window % self.rows
            at_episode_start = self.position_in_episode[row, env_idx] == 0
            slot = (window // self.state_stride) % self.n_state_slots
            stored = self.lstm_states[slot, env_idx].astype(np.float32)  # (B, 2, H)
            stored[at_episode_start] = 0.0
            h = self.to_torch(np.ascontiguousarray(stored[None, :, 0]))
            c = self.to_torch(np.ascontiguousarray(stored[None, :, 1]))
            state = (h, c)
        width = int(lengths.max()) if len(lengths) else 0
        if width == 0:
            return None, None, state
        steps = np.arange(width) - width  # -width .. -1, relative to the start
        absolute = start[:, None] + steps
        burn_mask = steps[None, :] >= -lengths[:, None]
        absolute = np.where(burn_mask, absolute, start[:, None])  # padding reads a real row
        return self._gather_obs(absolute % self.rows, env_idx), burn_mask, state

    def _transform_observations(
        self,
        env_idx: np.ndarray,
        start: np.ndarray,
        observations: NumpyObs,
        burn_obs: NumpyObs | None,
    ) -> tuple[NumpyObs, NumpyObs | None]:
        """Hook for relabelling (HER); the base buffer returns what was stored."""
        return observations, burn_obs

    def _rewards(
        self, env_idx: np.ndarray, absolute: np.ndarray, observations: NumpyObs,
        mask: np.ndarray,
    ) -> np.ndarray:
        """Hook for recomputed rewards (HER; ``mask``: the sequences' real steps); the base
        buffer returns what was stored."""
        return self.rewards[absolute % self.rows, env_idx[:, None]]

    def _obs_to_torch(self, obs: NumpyObs, env: VecNormalize | None) -> TensorObs:
        if env is not None:
            obs = env.normalize_obs(obs)  # type: ignore[arg-type]
        if isinstance(obs, dict):
            return {key: self.to_torch(value) for key, value in obs.items()}
        return self.to_torch(obs)

    def to_torch(self, array: np.ndarray, copy: bool = True) -> th.Tensor:
        return th.as_tensor(np.ascontiguousarray(array), device=self.device)


def _check_int(name: str, value: Any, minimum: int) -> None:
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < minimum:
        raise ValueError(f"{name}={value!r}; allowed values: integers >= {minimum}")


def estimate_nbytes(
    buffer_size: int,
    observation_space: spaces.Space,
    action_space: spaces.Discrete,
    buffer_class: type[SequenceReplayBuffer] | None = None,
    **kwargs: Any,
) -> int:
    """Bytes a buffer of ``buffer_size`` rows holds; cheap, as the OS maps zeroed arrays lazily."""
    cls = SequenceReplayBuffer if buffer_class is None else buffer_class
    return cls(buffer_size, observation_space, action_space, device="cpu", **kwargs).nbytes()
