"""SequenceReplayBuffer: episode edges, padding, no leakage, memory, stored state + burn-in."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

from algos.buffers.sequence_buffer import SequenceReplayBuffer, estimate_nbytes

OBS_SPACE = spaces.Box(-1e9, 1e9, (2,), np.float32)
ACTIONS = spaces.Discrete(7)


def _obs(env: int, episode: int, t: int) -> np.ndarray:
    """Observation encoding (episode, step) and env: any mix-up shows in the values."""
    return np.array([1000.0 * episode + t, env], np.float32)


def _fill(
    buffer: SequenceReplayBuffer,
    lengths: list[list[int]],
    truncate: bool = False,
    state_of: object = None,
) -> None:
    """Step every env through its episode lengths in lock-step, like a VecEnv does."""
    n_envs = buffer.n_envs
    episode = [0] * n_envs
    t = [0] * n_envs
    steps = max(sum(ls) for ls in lengths)
    for _ in range(steps):
        obs = np.stack([_obs(e, episode[e], t[e]) for e in range(n_envs)])
        done = np.zeros(n_envs, bool)
        infos: list[dict] = [{} for _ in range(n_envs)]
        next_obs = obs.copy()
        for e in range(n_envs):
            if episode[e] < len(lengths[e]) and t[e] + 1 == lengths[e][episode[e]]:
                done[e] = True
                next_obs[e] = _obs(e, episode[e], t[e] + 1)
                infos[e]["TimeLimit.truncated"] = truncate
        action = np.array([(t[e] % 7) for e in range(n_envs)])
        reward = obs[:, 0].copy()
        state = None
        if state_of is not None:
            state = state_of(obs)  # type: ignore[operator]
        buffer.add(obs, next_obs, action, reward, done, infos, lstm_state=state)
        for e in range(n_envs):
            t[e] += 1
            if done[e]:
                episode[e] += 1
                t[e] = 0


def _check_sample_consistency(buffer: SequenceReplayBuffer, batch: int = 256) -> None:
    s = buffer.sample(batch)
    obs = s.observations.numpy()
    mask = s.mask.numpy().astype(bool)
    for b in range(batch):
        episode, t0 = divmod(int(obs[b, 0, 0]), 1000)
        env = obs[b, 0, 1]
        assert mask[b, 0], "a sequence starts at a real transition"
        valid = mask[b]
        # valid steps form a prefix: padding only after the episode's end
        assert not np.any(valid[np.argmin(valid) :]) or valid.all()
        n_valid = int(valid.sum())
        # every valid step and its next observation belong to the same episode and env
        for i in range(n_valid + 1):
            assert obs[b, i, 0] == 1000.0 * episode + t0 + i
            assert obs[b, i, 1] == env
        np.testing.assert_array_equal(s.rewards.numpy()[b, :n_valid], obs[b, :n_valid, 0])


def test_sequences_stop_at_episode_edges_with_padding_masks() -> None:
    buffer = SequenceReplayBuffer(1000, OBS_SPACE, ACTIONS, device="cpu", sequence_length=4, seed=0)
    _fill(buffer, [[3, 6, 2, 5]])
    s = buffer.sample(512)
    obs = s.observations.numpy()
    mask = s.mask.numpy()
    lengths = {0: 3, 1: 6, 2: 2, 3: 5}
    for b in range(512):
        episode, t0 = divmod(int(obs[b, 0, 0]), 1000)
        expected = min(4, lengths[episode] - t0)
        assert mask[b].sum() == expected
        # terminated exactly at the episode's last transition
        term = s.terminated.numpy()[b]
        assert term.sum() == (1 if t0 + 4 >= lengths[episode] else 0)
        if term.sum():
            assert term[expected - 1] == 1.0
    _check_sample_consistency(buffer)
    # every transition is reachable as a start, and none of the final observations is
    starts = {tuple(o) for o in obs[:, 0].tolist()}
    assert len(starts) == sum(lengths.values())


def test_truncation_bootstraps_from_the_final_observation() -> None:
    buffer = SequenceReplayBuffer(100, OBS_SPACE, ACTIONS, device="cpu", sequence_length=3, seed=0)
    _fill(buffer, [[4, 4]], truncate=True)
    s = buffer.sample(128)
    assert s.terminated.sum() == 0  # truncated, never terminated
    obs, mask = s.observations.numpy(), s.mask.numpy()
    for b in range(128):
        n = int(mask[b].sum())
        # the next observation of the last valid step is the stored final observation
        assert obs[b, n, 0] == obs[b, 0, 0] + n


def test_no_leakage_across_envs_and_wrapped_storage() -> None:
    buffer = SequenceReplayBuffer(2 * 40, OBS_SPACE, ACTIONS, device="cpu", n_envs=2, seed=1,
                                  sequence_length=5)
    _fill(buffer, [[7, 3, 9, 4, 6, 8, 5, 7], [5, 5, 11, 2, 8, 6, 4, 9]])
    assert buffer.full
    for _ in range(5):
        _check_sample_consistency(buffer)


def test_running_episode_is_sampled_only_up_to_its_last_stored_next_observation() -> None:
    buffer = SequenceReplayBuffer(100, OBS_SPACE, ACTIONS, device="cpu", sequence_length=6, seed=0)
    obs = np.zeros((1, 2), np.float32)
    for t in range(5):
        obs[0] = _obs(0, 0, t)
        buffer.add(obs, obs, np.array([0]), np.array([0.0]), np.array([False]), [{}])
    s = buffer.sample(256)
    starts = s.observations.numpy()[:, 0, 0]
    # step 4's next observation is not stored yet, so it cannot be sampled
    assert set(starts.tolist()) == {0.0, 1.0, 2.0, 3.0}
    assert np.all(s.mask.numpy().sum(axis=1) == 4 - starts)


def test_opponent_actions_are_stored_and_required() -> None:
    buffer = SequenceReplayBuffer(
        100, OBS_SPACE, ACTIONS, device="cpu", sequence_length=2, n_opponent_actions=7, seed=0
    )
    obs = np.zeros((1, 2), np.float32)
    for t in range(6):
        obs[0, 0] = t
        buffer.add(obs, obs, np.array([t % 7]), np.array([0.0]), np.array([t == 5]),
                   [{"opponent_action": (3 * t) % 7}])
    s = buffer.sample(64)
    t0 = s.observations.numpy()[:, 0, 0].astype(int)
    np.testing.assert_array_equal(s.opponent_actions.numpy()[:, 0], (3 * t0) % 7)
    with pytest.raises(KeyError, match="opponent_action"):
        buffer.add(obs, obs, np.array([0]), np.array([0.0]), np.array([False]), [{}])


def test_one_million_transitions_fit_well_under_two_gigabytes() -> None:
    obs_space = spaces.Box(-1, 1, (14,), np.float32)
    zero = estimate_nbytes(1_000_000, obs_space, ACTIONS, sequence_length=100, n_opponent_actions=7)
    stored = estimate_nbytes(
        1_000_000,
        obs_space,
        ACTIONS,
        sequence_length=100,
        burn_in=40,
        initial_state="stored",
        lstm_hidden_size=256,
        state_stride=10,
        n_opponent_actions=7,
    )
    # 14 float32 per observation = 56 MB; everything else is a few bytes per step
    assert 56e6 <= zero < 0.1e9
    assert zero < stored < 0.25e9


def _encode_state(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A fake acting state that equals the step's observation value (exact in float16)."""
    value = (obs[:, 0] % 1000).astype(np.float32)
    h = np.repeat(value[None, :, None], 4, axis=2)
    return h, -h


def test_stored_state_and_burn_in_window() -> None:
    buffer = SequenceReplayBuffer(
        1000,
        OBS_SPACE,
        ACTIONS,
        device="cpu",
        sequence_length=3,
        burn_in=4,
        initial_state="stored",
        lstm_hidden_size=4,
        state_stride=3,
        seed=0,
    )
    _fill(buffer, [[20, 9, 13]], state_of=_encode_state)
    episode_starts = {0: 0, 1: 21, 2: 31}  # first rows; each episode ends with a final-obs row
    s = buffer.sample(512)
    obs = s.observations.numpy()
    burn = s.burn_in_observations.numpy()
    burn_mask = s.burn_in_mask.numpy()
    h, c = (x.numpy()[0] for x in s.initial_state)
    for b in range(512):
        episode, t0 = divmod(int(obs[b, 0, 0]), 1000)
        absolute = episode_starts[episode] + t0
        window = absolute - 4
        window -= window % 3  # stored states every 3 rows
        window = max(window, episode_starts[episode])
        n_burn = absolute - window
        assert burn_mask[b].sum() == n_burn
        assert not burn_mask[b, : burn_mask.shape[1] - n_burn].any()  # left-padded
        real = burn[b, burn_mask[b], 0]
        np.testing.assert_array_equal(real, 1000.0 * episode + np.arange(t0 - n_burn, t0))
        # stored state is the acting state at the window's start, zero at an episode start
        expected_state = float(window - episode_starts[episode]) if window > episode_starts[
            episode] else 0.0
        np.testing.assert_array_equal(h[b], expected_state)
        np.testing.assert_array_equal(c[b], -expected_state)


def test_zero_state_with_burn_in_never_reaches_into_the_previous_episode() -> None:
    buffer = SequenceReplayBuffer(
        1000, OBS_SPACE, ACTIONS, device="cpu", sequence_length=2, burn_in=5, seed=0
    )
    _fill(buffer, [[3, 8]])
    s = buffer.sample(256)
    assert s.initial_state is None
    obs, burn, burn_mask = (
        s.observations.numpy(),
        s.burn_in_observations.numpy(),
        s.burn_in_mask.numpy(),
    )
    for b in range(256):
        episode, t0 = divmod(int(obs[b, 0, 0]), 1000)
        assert burn_mask[b].sum() == min(5, t0)
        assert np.all(burn[b, burn_mask[b], 0] // 1000 == episode)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"initial_state": "random"}, "initial_state='random'; allowed values"),
        ({"sequence_length": 0}, "sequence_length=0; allowed values"),
        ({"initial_state": "stored"}, "needs lstm_hidden_size"),
        ({"burn_in": -1}, "burn_in=-1"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SequenceReplayBuffer(100, OBS_SPACE, ACTIONS, device="cpu", **kwargs)
