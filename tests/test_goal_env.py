"""TZSG3D-Goal-v0: checkers, the goal-reward contract, the default weapon-zone goal, HER."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs  # noqa: F401  (registers the ids)
from envs.goal_env import DogfightGoalEnv, GoalConfig
from envs.scenario import apply_overrides, load_scenario


def tail_chase() -> object:
    """Red 500 m behind blue, both flying south: red holds the weapon-zone posture."""
    return apply_overrides(
        load_scenario("fig9c"),
        {"red.position_xyz_m": [-1497.48, 0.04, -6000.19], "red.heading_deg": 180.0},
    )


def test_passes_gymnasium_and_sb3_checkers() -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")
        gymnasium_check_env(gym.make("TZSG3D-Goal-v0").unwrapped, skip_render_check=True)
    sb3_check_env(DogfightGoalEnv(), warn=True)


def test_default_desired_goal_is_the_active_weapon_zone_posture() -> None:
    env = DogfightGoalEnv(scenario="fig9c")
    observation, info = env.reset(seed=0)
    zone = env.scenario.weapon_zone.zone
    scale = env.scenario.observation.position_scale_m
    middle = (zone.min_range_m + zone.range_m) / 2
    np.testing.assert_allclose(observation["desired_goal"], [middle / scale, 0.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(
        env.goal_reward.tolerance,
        [(zone.range_m - zone.min_range_m) / 2 / scale, zone.cone_deg / 180, 60 / 180],
    )
    np.testing.assert_allclose(
        observation["achieved_goal"],
        [info["range_m"] / scale, info["ata_deg"] / 180, info["aa_deg"] / 180],
        rtol=1e-6,
    )
    assert info["is_success"] is False  # fig9c starts tail to tail, 2.2 km apart


def test_step_reward_is_compute_reward_of_the_step() -> None:
    env = DogfightGoalEnv(scenario=tail_chase(), opponent="straight")
    observation, info = env.reset(seed=1)
    successes = []
    for _ in range(8):
        observation, reward, terminated, truncated, info = env.step(0)
        achieved, desired = observation["achieved_goal"], observation["desired_goal"]
        assert reward == env.compute_reward(achieved, desired, info)
        assert reward == info["reward_base"] + env.goal_reward.bonus * info["is_success"]
        successes.append(info["is_success"])
        if terminated or truncated:
            break
    assert all(successes), "red sits in blue's six at 500 m: the zone posture is reached"


def test_compute_reward_accepts_every_info_form() -> None:
    env = DogfightGoalEnv(goal={"bonus": 2.0})
    desired = env.goal_reward.desired_goal
    far = np.array([0.5, 0.5, 0.5], np.float32)
    achieved = np.stack([desired, far, desired])
    dg = np.stack([desired] * 3)
    assert env.compute_reward(desired, desired, None) == 2.0
    assert env.compute_reward(far, desired, {"reward_base": -1.5}) == -1.5
    infos = [{"reward_base": 1.0}, {"reward_base": 2.0}, {}]
    expected = np.array([3.0, 2.0, 2.0])
    np.testing.assert_array_equal(env.compute_reward(achieved, dg, infos), expected)
    np.testing.assert_array_equal(env.compute_reward(achieved, dg, np.array(infos)), expected)
    as_array = {"reward_base": np.array([1.0, 2.0, 0.0])}
    np.testing.assert_array_equal(env.compute_reward(achieved, dg, as_array), expected)
    # Sequence buffers relabel (batch, time, 3) goals with (batch, time) bases.
    batch = np.broadcast_to(achieved, (2, 3, 3))
    bases = {"reward_base": np.zeros((2, 3))}
    np.testing.assert_array_equal(
        env.compute_reward(batch, np.broadcast_to(dg, (2, 3, 3)), bases),
        np.broadcast_to([2.0, 0.0, 2.0], (2, 3)),
    )


def test_desired_goal_from_reset_options_and_config() -> None:
    env = DogfightGoalEnv(goal=GoalConfig(range_m=800.0, aa_tolerance_deg=30.0))
    observation, _ = env.reset(seed=0)
    assert observation["desired_goal"][0] == pytest.approx(0.08)
    assert env.goal_reward.tolerance[2] == pytest.approx(30 / 180)
    observation, _ = env.reset(seed=0, options={"desired_goal": [0.2, 0.1, 0.0]})
    np.testing.assert_allclose(observation["desired_goal"], [0.2, 0.1, 0.0])
    with pytest.raises(ValueError, match="desired_goal"):
        env.reset(options={"desired_goal": [0.2]})


def test_bad_goal_config_names_the_field() -> None:
    with pytest.raises(ValueError, match="aa_tolerance_deg"):
        DogfightGoalEnv(goal={"aa_tolerance_deg": -1.0})
    with pytest.raises(ValueError, match="bonnus"):
        DogfightGoalEnv(goal={"bonnus": 1.0})


@pytest.mark.slow
def test_sb3_her_replay_buffer_trains_on_the_goal_env() -> None:
    """SB3's HER relabels through compute_reward with its own batch of infos."""
    from stable_baselines3 import DQN, HerReplayBuffer

    env = DogfightGoalEnv(opponent="straight")
    model = DQN(
        "MultiInputPolicy", env, replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs={"n_sampled_goal": 2, "goal_selection_strategy": "future"},
        learning_starts=64, batch_size=32, train_freq=16, seed=0, device="cpu",
        policy_kwargs={"net_arch": [16]},
    )  # fmt: skip
    model.learn(200)
    assert model.replay_buffer.size() > 0


def test_goal_defaults_come_from_the_scenario_config_and_arguments_override_them() -> None:
    scenario = apply_overrides(
        load_scenario("fig9c"), {"goal.aa_tolerance_deg": 45.0, "goal.range_m": 700.0}
    )
    env = DogfightGoalEnv(scenario=scenario)
    observation, _ = env.reset(seed=0)
    assert observation["desired_goal"][0] == pytest.approx(0.07)
    assert env.goal_reward.tolerance[2] == pytest.approx(45 / 180)
    # A partial dict overrides only its fields; the scenario's others stay.
    env = DogfightGoalEnv(scenario=scenario, goal={"aa_tolerance_deg": 20.0})
    observation, _ = env.reset(seed=0)
    assert observation["desired_goal"][0] == pytest.approx(0.07)
    assert env.goal_reward.tolerance[2] == pytest.approx(20 / 180)


def test_a_bad_goal_section_names_the_field() -> None:
    from envs.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r"goal\.aa_tolerance_deg"):
        apply_overrides(load_scenario("fig9c"), {"goal.aa_tolerance_deg": -5.0})
    with pytest.raises(ScenarioError, match=r"goal\.bonus_points.*unknown field"):
        apply_overrides(load_scenario("fig9c"), {"goal.bonus_points": 3.0})
