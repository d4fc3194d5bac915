"""``render_mode="rgb_array"``: the drawn round, the checkers, SB3's make_vec_env."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker
from stable_baselines3.common.env_util import make_vec_env

import envs
from envs.dogfight_env import DogfightEnv
from envs.render import render_round


def red_pixels(image: np.ndarray) -> int:
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(np.count_nonzero((r > 150) & (g < 90) & (b < 90)))


def blue_pixels(image: np.ndarray) -> int:
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(np.count_nonzero((b > 150) & (r < 90) & (g < 120)))


def played(env: gym.Env, decisions: int = 15, seed: int = 0) -> gym.Env:
    env.reset(seed=seed)
    for _ in range(decisions):
        _, _, terminated, truncated, _ = env.step(1)
        if terminated or truncated:
            break
    return env


def test_render_round_draws_both_tracks() -> None:
    env = played(DogfightEnv(record=True), decisions=25)
    image = render_round(env.round_record(), width=320, height=240)
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50  # not blank
    assert red_pixels(image) > 50 and blue_pixels(image) > 50
    with pytest.raises(ValueError, match="width and height"):
        render_round(env.round_record(), width=4)


@pytest.mark.parametrize("env_id", [envs.ENV_ID, envs.GOAL_ENV_ID])
def test_env_render_returns_the_round_so_far(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array")
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array"]
    with pytest.raises(gym.error.ResetNeeded, match="reset"):
        env.unwrapped.render()
    played(env)
    image = env.render()
    assert isinstance(image, np.ndarray) and image.shape == (480, 640, 3)
    assert image.dtype == np.uint8
    assert red_pixels(image) > 50 and blue_pixels(image) > 50
    assert env.unwrapped.round_record().times[-1] == pytest.approx(15.0)
    env_render_passive_checker(env.unwrapped)
    assert played(gym.make(env_id), decisions=1).render() is None  # no render mode: no image


@pytest.mark.parametrize("env_id", [envs.ENV_ID, envs.GOAL_ENV_ID])
def test_gymnasium_checker_passes_with_the_render_mode(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")
        gymnasium_check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)


def test_make_vec_env_builds_rgb_array_envs() -> None:
    vec = make_vec_env(envs.ENV_ID, n_envs=2, seed=0)
    vec.reset()
    for _ in range(3):
        vec.step(np.array([1, 5]))
    images = vec.get_images()
    assert len(images) == 2 and all(i.shape == (480, 640, 3) for i in images)
    vec.close()


def test_step_only_records_and_drawing_waits_for_render(monkeypatch: pytest.MonkeyPatch) -> None:
    import envs.render

    def refuse(*args: object, **kwargs: object) -> np.ndarray:
        raise AssertionError("drawn during step")

    monkeypatch.setattr(envs.render, "render_round", refuse)
    played(DogfightEnv(render_mode="rgb_array"), decisions=5)
    with pytest.raises(ValueError, match="render_mode"):
        DogfightEnv(render_mode="human")
