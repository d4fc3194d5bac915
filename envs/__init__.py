"""The 3-D two-player zero-sum dogfight game and its public APIs.

Importing this package registers the Gymnasium ids ``TZSG3D-v0`` (red learns, blue is an
opponent policy) and ``TZSG3D-Goal-v0`` (the goal-conditioned twin for HER), both with a
native vector entry point::

    import gymnasium as gym
    import envs

    env = gym.make("TZSG3D-v0", scenario="fig9c", opponent="expert")
    vec = gym.make_vec("TZSG3D-v0", num_envs=256, vectorization_mode="vector_entry_point")
    pz = envs.parallel_env(scenario="fig9c")   # PettingZoo ParallelEnv, red and blue

Registration only stores entry-point strings, so ``import envs`` stays cheap: the numba
kernels compile when an environment is first built.
"""

from __future__ import annotations

import importlib
from typing import Any

from gymnasium.envs.registration import register, registry

# Imported first so that the function ``parallel_env`` below, not this submodule, is what
# ``envs.parallel_env`` names (a submodule imported later would replace the function).
from envs.parallel_env import DogfightParallelEnv

ENV_ID = "TZSG3D-v0"
GOAL_ENV_ID = "TZSG3D-Goal-v0"

_REGISTRATIONS: dict[str, tuple[str, str]] = {
    ENV_ID: ("envs.dogfight_env:DogfightEnv", "envs.vector_env:DogfightVectorEnv"),
    GOAL_ENV_ID: ("envs.goal_env:DogfightGoalEnv", "envs.vector_env:DogfightGoalVectorEnv"),
}

for _env_id, (_entry_point, _vector_entry_point) in _REGISTRATIONS.items():
    if _env_id not in registry:
        # No max_episode_steps: the game itself truncates at its time limit (300 s).
        register(id=_env_id, entry_point=_entry_point, vector_entry_point=_vector_entry_point)

# Public names resolved on first access, so that importing the package compiles nothing.
_LAZY_ATTRIBUTES: dict[str, str] = {
    "DogfightEnv": "envs.dogfight_env",
    "DogfightGoalEnv": "envs.goal_env",
    "DogfightVectorEnv": "envs.vector_env",
    "DogfightGoalVectorEnv": "envs.vector_env",
}

__all__ = ["ENV_ID", "GOAL_ENV_ID", "DogfightParallelEnv", "parallel_env", *_LAZY_ATTRIBUTES]


def parallel_env(**kwargs: Any) -> DogfightParallelEnv:
    """Build the PettingZoo ParallelEnv (agents ``"red"`` and ``"blue"``); kwargs as its class."""
    return DogfightParallelEnv(**kwargs)


def __getattr__(name: str) -> Any:
    if name in _LAZY_ATTRIBUTES:
        return getattr(importlib.import_module(_LAZY_ATTRIBUTES[name]), name)
    raise AttributeError(f"module 'envs' has no attribute {name!r}")
