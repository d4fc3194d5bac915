"""The PettingZoo ParallelEnv: API test, zero-sum rewards, each side's view and info."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
from pettingzoo.test import parallel_api_test, parallel_seed_test

import envs
from envs.dogfight_env import DogfightEnv
from envs.scenario import apply_overrides, load_scenario


def tail_chase() -> Any:
    """Red 500 m behind blue, both flying south: red kills blue within seconds."""
    return apply_overrides(
        load_scenario("fig9c"),
        {"red.position_xyz_m": [-1497.48, 0.04, -6000.19], "red.heading_deg": 180.0},
    )


def test_passes_pettingzoo_parallel_api_and_seed_tests() -> None:
    parallel_api_test(envs.parallel_env(scenario="fig9c"), num_cycles=400)
    parallel_seed_test(lambda: envs.parallel_env(scenario="fig9c"), num_cycles=400)


def test_rewards_are_zero_sum_and_infos_carry_the_other_side_action() -> None:
    env = envs.parallel_env(scenario="fig9c")
    observations, infos = env.reset(seed=2)
    assert set(observations) == {"red", "blue"}
    assert infos["red"]["opponent_action"] == infos["blue"]["opponent_action"] == -1
    rng = np.random.default_rng(0)
    while env.agents:
        actions = {"red": int(rng.integers(7)), "blue": int(rng.integers(7))}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        assert rewards["blue"] == -rewards["red"]
        assert infos["red"]["opponent_action"] == actions["blue"]
        assert infos["blue"]["opponent_action"] == actions["red"]
        for name in ("r_env", "r_a", "r_d", "r_v", "r_blood", "r_shape"):
            assert infos["blue"][name] == -infos["red"][name]
        assert infos["blue"]["health"] == infos["red"]["health"][::-1]
        assert infos["blue"]["range_m"] == infos["red"]["range_m"]
        assert terminations["red"] == terminations["blue"]
        assert truncations["red"] == truncations["blue"]


def test_red_side_equals_the_single_env_with_blues_actions_scripted() -> None:
    """Playing blue's actions through a callable opponent reproduces red's side exactly."""
    rng = np.random.default_rng(4)
    red_actions = rng.integers(0, 7, 50)
    blue_actions = rng.integers(0, 7, 50)
    scripted: Iterator[int] = iter(int(a) for a in blue_actions)
    single = DogfightEnv(scenario="fig9c", opponent=lambda _obs: next(scripted))
    parallel = envs.parallel_env(scenario="fig9c")
    obs_single, info_single = single.reset(seed=9)
    observations, infos = parallel.reset(seed=9)
    np.testing.assert_array_equal(observations["red"], obs_single)
    assert infos["red"] == info_single
    for red, blue in zip(red_actions, blue_actions, strict=True):
        obs_single, reward, terminated, truncated, info_single = single.step(int(red))
        observations, rewards, terminations, truncations, infos = parallel.step(
            {"red": int(red), "blue": int(blue)}
        )
        np.testing.assert_array_equal(observations["red"], obs_single)
        assert rewards["red"] == reward
        assert (terminations["red"], truncations["red"]) == (terminated, truncated)
        assert infos["red"] == info_single
        if terminated or truncated:
            break


def test_blue_sees_the_round_from_its_own_side() -> None:
    env = envs.parallel_env(scenario=tail_chase())
    observations, _ = env.reset(seed=0)
    # Own quantities first: blue's view is red's with the roles swapped (noise-free start).
    red, blue = observations["red"], observations["blue"]
    np.testing.assert_allclose(blue[[0, 1, 2, 3, 4, 5, 6, 7]], red[[1, 0, 5, 6, 7, 2, 3, 4]])
    np.testing.assert_allclose(blue[[8, 9, 10, 11, 12]], red[[9, 8, 11, 10, 12]] * [1, 1, 1, 1, -1])
    while env.agents:
        _, _, _, _, infos = env.step({"red": 0, "blue": 0})
    assert (infos["red"]["outcome"], infos["blue"]["outcome"]) == ("win", "loss")
    assert infos["blue"]["health"] == (0, 3)
    assert infos["blue"]["r_env"] == -100.0
