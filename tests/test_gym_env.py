"""TZSG3D-v0: ecosystem checkers, seeding, info contents, how rounds end, opponents."""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs
from envs.core import DogfightCore
from envs.dogfight_env import DogfightEnv
from envs.experts import make_opponent
from envs.info import OUTCOME_NAMES, REWARD_TERMS
from envs.scenario import apply_overrides, load_scenario

INFO_KEYS = {
    "outcome", "end_reason", "health", "hits", "opponent_action", "range_m", "ata_deg",
    "aa_deg", "time_s", *REWARD_TERMS,
}  # fmt: skip


def tail_chase(**extra: Any) -> Any:
    """fig9c moved so that red sits 500 m behind blue, both flying south: red shoots first."""
    overrides = {
        "red.position_xyz_m": [-1497.48, 0.04, -6000.19],
        "red.heading_deg": 180.0,
        **extra,
    }
    return apply_overrides(load_scenario("fig9c"), overrides)


def play(env: gym.Env, actions: Any, seed: int) -> list[tuple[Any, ...]]:
    """(obs, reward, terminated, truncated, info) of every step of one seeded round."""
    observation, info = env.reset(seed=seed)
    steps: list[tuple[Any, ...]] = [(observation, 0.0, False, False, info)]
    for action in actions:
        step = env.step(action)
        steps.append(step)
        if step[2] or step[3]:
            break
    return steps


def test_import_registers_ids_and_make_builds_the_env() -> None:
    env = gym.make("TZSG3D-v0", scenario="fig9c", opponent="expert")
    assert isinstance(env.unwrapped, DogfightEnv)
    space = env.observation_space
    assert space.shape == (14,) and space.dtype == np.float32
    angles = [8, 9, 10, 11, 13]
    np.testing.assert_array_equal(space.low[angles], -1.0)
    np.testing.assert_array_equal(space.high[angles], 1.0)
    assert env.action_space == gym.spaces.Discrete(7)
    assert envs.GOAL_ENV_ID in gym.registry


def test_outcome_names_are_each_sides_view() -> None:
    assert OUTCOME_NAMES[0].tolist() == ["ongoing", "win", "loss", "draw"]
    assert OUTCOME_NAMES[1].tolist() == ["ongoing", "loss", "win", "draw"]


def test_passes_gymnasium_and_sb3_checkers() -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")
        gymnasium_check_env(gym.make("TZSG3D-v0").unwrapped, skip_render_check=True)
    sb3_check_env(DogfightEnv(), warn=True)


@pytest.mark.parametrize("opponent", ["expert", "random"])
def test_same_seed_same_round_and_different_seed_different_round(opponent: str) -> None:
    """The seed drives the sensor frame timing (and a random opponent's draws)."""
    actions = np.random.default_rng(0).integers(0, 7, size=40)
    first = play(DogfightEnv(opponent=opponent), actions, seed=5)
    again = play(DogfightEnv(opponent=opponent), actions, seed=5)
    other = play(DogfightEnv(opponent=opponent), actions, seed=6)
    assert len(first) == len(again)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]
    differs = any(
        not np.array_equal(a[0], b[0]) for a, b in zip(first, other, strict=False)
    )
    assert differs, "two seeds gave the same round"


def test_info_matches_the_core_step_by_step() -> None:
    """The env is a thin layer: its outputs are the core's, driven the same way."""
    scenario = load_scenario("fig9c")
    env = DogfightEnv(scenario=scenario, opponent="expert")
    core = DogfightCore(scenario, n_rounds=1)
    opponent = make_opponent("expert", 1, seed=0)
    observation, info = env.reset(seed=3)
    core.reset(seeds=[3])
    opponent.reset(seeds=[3])
    assert set(info) >= INFO_KEYS
    assert info["outcome"] == "ongoing" and info["opponent_action"] == -1
    assert info["health"] == (3, 3) and info["hits"] == (0, 0) and info["time_s"] == 0.0
    assert all(info[name] == 0.0 for name in REWARD_TERMS)
    assert info["range_m"] == pytest.approx(2234.0, abs=5.0)
    np.testing.assert_array_equal(observation, core.observation(0)[0])
    rng = np.random.default_rng(1)
    for _ in range(30):
        action = int(rng.integers(7))
        blue = opponent.act(core, 1)
        result = core.step(np.array([action]), blue)
        observation, reward, terminated, truncated, info = env.step(action)
        assert set(info) >= INFO_KEYS
        np.testing.assert_array_equal(observation, core.observation(0)[0])
        assert reward == float(result.reward[0])
        assert (terminated, truncated) == (bool(result.terminated[0]), bool(result.truncated[0]))
        assert info["opponent_action"] == int(blue[0])
        assert info["health"] == tuple(int(h) for h in core.health[0])
        assert info["hits"] == tuple(int(h) for h in result.hits[0])
        assert info["range_m"] == float(result.range_m[0])
        assert info["ata_deg"] == float(result.ata_deg[0, 0])
        assert info["aa_deg"] == float(result.aa_deg[0, 0])
        assert info["time_s"] == float(core.time_s[0])
        for name in REWARD_TERMS:
            assert info[name] == float(result.terms[name][0])
        assert info["r_shape"] + info["r_env"] == pytest.approx(reward)
        if terminated or truncated:
            break


def test_time_limit_is_a_truncation() -> None:
    scenario = apply_overrides(load_scenario("fig9c"), {"escape_range_m": 1e9})
    env = DogfightEnv(scenario=scenario, opponent="straight")
    env.reset(seed=0)
    decisions = 0
    while True:
        _, _, terminated, truncated, info = env.step(0)
        decisions += 1
        if terminated or truncated or decisions > 400:
            break
    assert (decisions, terminated, truncated) == (300, False, True)
    assert info["time_s"] == pytest.approx(300.0)
    assert (info["outcome"], info["end_reason"]) == ("draw", "timeout")


def test_kill_is_a_termination_and_a_win() -> None:
    env = DogfightEnv(scenario=tail_chase(), opponent="straight")
    steps = play(env, [0] * 60, seed=0)
    _, reward, terminated, truncated, info = steps[-1]
    assert (terminated, truncated) == (True, False)
    assert (info["outcome"], info["end_reason"]) == ("win", "kill")
    assert info["health"] == (3, 0)
    assert info["r_env"] == 100.0 and reward > 90.0
    assert sum(step[4]["hits"][0] for step in steps) == 3


def test_crash_is_a_termination_and_a_loss() -> None:
    low = apply_overrides(load_scenario("fig9c"), {"red.position_xyz_m": [-0.04, 2.5, -900.0]})
    steps = play(DogfightEnv(scenario=low, opponent="straight"), [2] * 60, seed=0)
    _, _, terminated, truncated, info = steps[-1]
    assert (terminated, truncated) == (True, False)
    assert (info["outcome"], info["end_reason"]) == ("loss", "crash")
    assert info["r_env"] == -100.0


def test_callable_opponent_gets_blues_view_and_flies_its_choice() -> None:
    seen: list[np.ndarray] = []

    def pull_up(observation: np.ndarray) -> int:
        seen.append(observation.copy())
        return 1

    env = DogfightEnv(opponent=pull_up)
    env.reset(seed=0)
    for _ in range(3):
        _, _, _, _, info = env.step(0)
        assert info["opponent_action"] == 1
    assert len(seen) == 3 and all(o.shape == (14,) for o in seen)
    # Blue's own altitude (6000 m) comes first in its view: h = (6000 - 6000) / 6000 = 0.
    assert seen[0][4] == pytest.approx(0.0, abs=1e-3)


def test_bad_arguments_are_named() -> None:
    with pytest.raises(ValueError, match="render_mode"):
        DogfightEnv(render_mode="human")
    with pytest.raises(TypeError, match="scenario"):
        DogfightEnv(scenario=42)
    with pytest.raises(ValueError, match="no scenario named"):
        DogfightEnv(scenario="fig99")
    with pytest.raises(ValueError, match="allowed"):
        DogfightEnv(opponent="ace")


def test_recorded_round_exports_to_tacview(tmp_path: Any) -> None:
    from envs.tacview import read_acmi, write_acmi

    env = gym.make("TZSG3D-v0", scenario=tail_chase(), opponent="straight", record=True)
    steps = play(env, [0] * 60, seed=0)
    record = env.unwrapped.round_record()
    decision_times = [step[4]["time_s"] for step in steps]
    assert record.states.shape == (10 * (len(steps) - 1) + 1, 2, 7)  # 10 frames per second
    np.testing.assert_array_equal(record.times[::10], decision_times)
    assert record.times[0] == 0.0 and record.times[-1] == steps[-1][4]["time_s"]
    kinds = [(event.kind, event.shooter, event.target) for event in record.events]
    assert kinds == [("hit", 0, 1)] * 3 + [("kill", 0, 1)]
    parsed = read_acmi(write_acmi(tmp_path / "round.acmi", record))
    assert len(parsed.objects) == 2
    with pytest.raises(RuntimeError, match="record=True"):
        DogfightEnv().round_record()


def test_stepping_a_finished_round_asks_for_a_reset() -> None:
    env = DogfightEnv(scenario=tail_chase(), opponent="straight")
    play(env, [0] * 60, seed=0)
    with pytest.raises(gym.error.ResetNeeded, match="reset"):
        env.step(0)
