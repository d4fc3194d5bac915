"""The native vector env: make_vec wiring, NEXT_STEP autoreset, lockstep with the single env."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import envs  # noqa: F401  (registers the ids)
from envs.dogfight_env import DogfightEnv
from envs.goal_env import DogfightGoalEnv
from envs.scenario import apply_overrides, load_scenario
from envs.vector_env import DogfightGoalVectorEnv, DogfightVectorEnv


def short_rounds() -> Any:
    """fig9c cut to 6 s, so that rounds truncate and autoreset within a short test."""
    return apply_overrides(load_scenario("fig9c"), {"timing.max_time_s": 6.0})


def tail_chase() -> Any:
    """Red 500 m behind blue: flying straight, red kills blue within seconds (termination)."""
    return apply_overrides(
        load_scenario("fig9c"),
        {"red.position_xyz_m": [-1497.48, 0.04, -6000.19], "red.heading_deg": 180.0},
    )


def assert_same(vector_value: Any, single_value: Any, where: str) -> None:
    if isinstance(single_value, dict):
        for key, value in single_value.items():
            assert_same(vector_value[key], value, f"{where}[{key!r}]")
    else:
        np.testing.assert_array_equal(
            np.asarray(vector_value), np.asarray(single_value), err_msg=where
        )


def run_lockstep(
    vector: DogfightVectorEnv, singles: list[DogfightEnv], seed: int, actions: np.ndarray
) -> int:
    """Drive both with the same actions; every round must match its single env. Returns resets."""
    n = vector.num_envs
    v_obs, v_info = vector.reset(seed=seed)
    done = [False] * n
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        assert_same(_row(v_obs, i), obs, f"reset obs {i}")
        assert_same(_row(v_info, i), info, f"reset info {i}")
    resets = 0
    for t, step_actions in enumerate(actions):
        v_obs, v_rew, v_term, v_trunc, v_info = vector.step(step_actions)
        for i, env in enumerate(singles):
            if done[i]:
                obs, info = env.reset()
                reward, terminated, truncated = 0.0, False, False
                resets += 1
            else:
                obs, reward, terminated, truncated, info = env.step(int(step_actions[i]))
            where = f"step {t} round {i}"
            assert_same(_row(v_obs, i), obs, f"{where} obs")
            assert v_rew[i] == reward, where
            assert (v_term[i], v_trunc[i]) == (terminated, truncated), where
            assert_same(_row(v_info, i), info, f"{where} info")
            done[i] = terminated or truncated
    return resets


def _row(batch: Any, i: int) -> Any:
    if isinstance(batch, dict):
        return {key: _row(value, i) for key, value in batch.items() if not key.startswith("_")}
    return batch[i]


def test_make_vec_gives_the_native_vector_env() -> None:
    vector = gym.make_vec("TZSG3D-v0", num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(vector.unwrapped, DogfightVectorEnv)
    assert vector.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert vector.single_observation_space.shape == (14,)
    assert vector.observation_space.shape == (8, 14)
    assert vector.action_space == gym.spaces.MultiDiscrete([7] * 8)
    observation, info = vector.reset(seed=0)
    assert observation.shape == (8, 14) and observation.dtype == np.float32
    assert info["health"].shape == (8, 2) and info["_health"].all()
    goal = gym.make_vec("TZSG3D-Goal-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(goal.unwrapped, DogfightGoalVectorEnv)
    for batch_info in (info, goal.reset(seed=0)[1], goal.step(np.zeros(2, int))[4]):
        keys = {key for key in batch_info if not key.startswith("_")}
        assert {key for key in batch_info if key.startswith("_")} == {"_" + k for k in keys}


@pytest.mark.parametrize(
    ("scenario", "opponent", "policy"),
    [(short_rounds, "expert", "random"), (tail_chase, "straight", "straight")],
    ids=["truncations", "terminations"],
)
def test_each_round_equals_the_single_env_with_its_seed(
    scenario: Any, opponent: str, policy: str
) -> None:
    n, steps = 4, 20
    game = scenario()
    vector = DogfightVectorEnv(num_envs=n, scenario=game, opponent=opponent)
    singles = [DogfightEnv(scenario=game, opponent=opponent) for _ in range(n)]
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 7, (steps, n)) if policy == "random" else np.zeros((steps, n), int)
    for seed in (0, 100):
        resets = run_lockstep(vector, singles, seed, actions)
        assert resets >= n, "every round should have autoreset at least once"


def test_goal_vector_env_equals_the_single_goal_env() -> None:
    game = short_rounds()
    vector = DogfightGoalVectorEnv(num_envs=3, scenario=game, opponent="pursuit")
    singles = [DogfightGoalEnv(scenario=game, opponent="pursuit") for _ in range(3)]
    actions = np.random.default_rng(1).integers(0, 7, (10, 3))
    assert run_lockstep(vector, singles, 7, actions) >= 3
    observation, reward, _, _, info = vector.step(actions[0])
    achieved, desired = observation["achieved_goal"], observation["desired_goal"]
    expected = vector.compute_reward(achieved, desired, info)
    stepped = info["time_s"] > 0  # a round restarted this step reports reward 0
    assert stepped.any()
    np.testing.assert_array_equal(reward[stepped], expected[stepped])


def test_callable_opponent_and_sync_vectorisation_work() -> None:
    vector = DogfightVectorEnv(num_envs=3, opponent=lambda observation: 5)
    vector.reset(seed=0)
    _, _, _, _, info = vector.step(np.zeros(3, int))
    np.testing.assert_array_equal(info["opponent_action"], [5, 5, 5])
    sync = gym.make_vec("TZSG3D-v0", num_envs=2, vectorization_mode="sync", opponent="straight")
    observation, _ = sync.reset(seed=0)
    assert observation.shape == (2, 14)


def test_reset_takes_one_seed_per_round() -> None:
    vector = DogfightVectorEnv(num_envs=3, opponent="random")
    obs_list, _ = vector.reset(seed=[5, 6, 7])
    obs_int, _ = vector.reset(seed=5)
    np.testing.assert_array_equal(obs_list, obs_int)
    with pytest.raises(ValueError, match="3 seeds"):
        vector.reset(seed=[1, 2])


def test_gymnasium_vector_wrappers_see_next_step_autoresets() -> None:
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    vector = RecordEpisodeStatistics(
        DogfightVectorEnv(num_envs=4, scenario=short_rounds(), opponent="straight")
    )
    vector.reset(seed=0)
    lengths: list[int] = []
    for _ in range(21):  # three 6-decision rounds, each followed by its reset step
        _, _, _, _, info = vector.step(np.zeros(4, int))
        if "episode" in info:
            lengths += info["episode"]["l"][info["_episode"]].tolist()
    assert lengths == [6] * 12


def test_disabled_autoreset_plays_each_round_once() -> None:
    """Rounds of different lengths: each equals its single env up to its end, then stays
    there (same observation, reward 0, no end flags, its clock stopped) while others fly."""
    game = apply_overrides(tail_chase(), {"timing.max_time_s": 12.0})
    n, seed = 3, 0
    vector = DogfightVectorEnv(num_envs=n, scenario=game, opponent="straight",
                               autoreset_mode=AutoresetMode.DISABLED)
    assert vector.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    singles = [DogfightEnv(scenario=game, opponent="straight") for _ in range(n)]
    red = np.array([[0, 1, 2]] * 14)  # trim kills within 5 s; the two turns time out at 12 s
    v_obs, _ = vector.reset(seed=seed)
    final: dict[int, tuple[np.ndarray, float]] = {}
    for i, env in enumerate(singles):
        env.reset(seed=seed + i)
    for t, actions in enumerate(red):
        v_obs, v_rew, v_term, v_trunc, v_info = vector.step(actions)
        for i, env in enumerate(singles):
            where = f"step {t} round {i}"
            if i in final:
                np.testing.assert_array_equal(v_obs[i], final[i][0], err_msg=where)
                assert (v_rew[i], v_term[i], v_trunc[i]) == (0.0, False, False), where
                assert v_info["time_s"][i] == final[i][1], where
                continue
            obs, reward, terminated, truncated, info = env.step(int(actions[i]))
            assert_same(v_obs[i], obs, f"{where} obs")
            assert (v_rew[i], v_term[i], v_trunc[i]) == (reward, terminated, truncated), where
            if terminated or truncated:
                final[i] = (obs, info["time_s"])
    assert set(final) == set(range(n)), "every round should have ended once"
    assert len({t for _, t in final.values()}) > 1, "rounds should end at different times"


def test_reset_mask_restarts_only_the_masked_rounds() -> None:
    vector = DogfightVectorEnv(num_envs=3, scenario=short_rounds(), opponent="expert",
                               autoreset_mode="Disabled")
    vector.reset(seed=0)
    for _ in range(3):
        before, *_ = vector.step(np.zeros(3, int))
    mask = np.array([False, True, False])
    observation, info = vector.reset(seed=[0, 42, 0], options={"reset_mask": mask})
    np.testing.assert_array_equal(observation[~mask], before[~mask])
    single, _ = DogfightEnv(scenario=short_rounds(), opponent="expert").reset(seed=42)
    np.testing.assert_array_equal(observation[1], single)
    assert info["time_s"][1] == 0.0 and (info["time_s"][~mask] > 0).all()
    with pytest.raises(ValueError, match="reset_mask: expected 3 booleans"):
        vector.reset(options={"reset_mask": [1, 0, 1]})
    with pytest.raises(ValueError, match="autoreset_mode: allowed"):
        DogfightVectorEnv(num_envs=2, autoreset_mode=AutoresetMode.SAME_STEP)
