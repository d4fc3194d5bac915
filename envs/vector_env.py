"""Natively batched ``TZSG3D-v0``: N rounds stepped by one ``DogfightCore`` call.

Round ``i`` behaves exactly like a ``TZSG3D-v0`` env reset with round ``i``'s seed and
stepped with the same actions, including across autoresets: each round keeps its own seed
generator, so the seed of its next round is drawn as the single env would draw it.
Autoreset follows Gymnasium's ``NEXT_STEP`` mode: the step after a round ends returns that
round's reset observation and info, reward 0, not terminated, not truncated, and ignores
its action. With ``autoreset_mode=AutoresetMode.DISABLED`` a round that ends stays ended
(its physics no longer runs; each step repeats its final observation with reward 0, not
terminated, not truncated) until ``reset()``, or ``reset(options={"reset_mask": mask})``
for some rounds only: playing every round exactly once costs the rounds still flying, not
the longest round times all of them. Infos are dicts of arrays (leading axis = round) with
Gymnasium's ``_key`` masks (all true: every round reports every key at every step).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs.dogfight_env import (
    draw_round_seed,
    observation_space,
    resolve_aircraft,
    resolve_scenario,
)
from envs.goal_env import GoalReward, goal_observation_space
from envs.info import batch_reset_info, batch_step_info, overwrite_rows
from envs.layout import BLUE, N_ACTIONS, RED


def per_round_seeds(seed: int | Sequence[int] | None, n: int) -> list[int | None]:
    """Gymnasium's convention: an int ``s`` seeds round ``i`` with ``s + i``; a list as is."""
    if seed is None:
        return [None] * n
    if isinstance(seed, int | np.integer):
        return [int(seed) + i for i in range(n)]
    seeds = [int(s) for s in seed]
    if len(seeds) != n:
        raise ValueError(f"seed: expected an int or {n} seeds (one per round), got {len(seeds)}")
    return seeds


class DogfightVectorEnv(VectorEnv):
    """``num_envs`` rounds of ``TZSG3D-v0`` stepped together; arguments as ``DogfightEnv``."""

    metadata: dict[str, Any] = {
        "render_modes": [],
        "render_fps": 1,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        scenario: Any = "fig9c",
        opponent: Any = "expert",
        backend: str = "numba",
        render_mode: str | None = None,
        aircraft: Any = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ) -> None:
        from envs.core import DogfightCore
        from envs.experts import make_opponent

        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: no rendering is implemented (allowed: None), got "
                             f"{render_mode!r}")
        modes = (AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED)
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in modes:
            raise ValueError(f"autoreset_mode: allowed {[m.value for m in modes]}, "
                             f"got {autoreset_mode!r}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.scenario = resolve_scenario(scenario)
        self.core = DogfightCore(self.scenario, n_rounds=self.num_envs,
                                 backend=backend, aircraft=resolve_aircraft(aircraft))
        self.opponent = make_opponent(opponent, self.num_envs, seed=0)
        self.single_observation_space = observation_space(self.scenario.observation.kind)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.single_action_space = spaces.Discrete(N_ACTIONS)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._all_rounds = np.ones(self.num_envs, dtype=bool)
        self._prev_done = np.zeros(self.num_envs, dtype=bool)
        self._round_rngs: list[np.random.Generator] = []

    def reset(
        self,
        *,
        seed: int | Sequence[int] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[Any, dict[str, Any]]:
        mask = self._reset_mask(options)
        if mask is not None:
            return self._reset_some(mask, seed, options)
        super().reset(seed=seed if isinstance(seed, int | np.integer) else None)
        seeds = per_round_seeds(seed, self.num_envs)
        self._round_rngs = [seeding.np_random(s)[0] for s in seeds]
        round_seeds = [
            s if s is not None else draw_round_seed(rng)
            for s, rng in zip(seeds, self._round_rngs, strict=True)
        ]
        self._start_rounds(self._all_rounds, round_seeds, options)
        self._prev_done[:] = False
        info = batch_reset_info(self.core, RED)
        return self._observe(info), _with_masks(info, self.num_envs)

    def _reset_mask(self, options: dict[str, Any] | None) -> np.ndarray | None:
        """``options["reset_mask"]`` as a bool array of one entry per round, or None."""
        if not options or options.get("reset_mask") is None:
            return None
        mask = np.asarray(options["reset_mask"])
        if mask.dtype != bool or mask.shape != (self.num_envs,):
            raise ValueError(f"reset_mask: expected {self.num_envs} booleans (one per round), "
                             f"got {mask.dtype} of shape {mask.shape}")
        if not self._round_rngs:
            raise RuntimeError("call reset() for every round before resetting some of them")
        return mask

    def _reset_some(
        self, mask: np.ndarray, seed: int | Sequence[int] | None, options: dict[str, Any]
    ) -> tuple[Any, dict[str, Any]]:
        """Restart the masked rounds (seeded as ``reset`` would seed them, else from their
        own generators, as an autoreset draws them); the other rounds are left as they are."""
        seeds = per_round_seeds(seed, self.num_envs)
        rows = np.flatnonzero(mask)
        round_seeds = [seeds[i] if seeds[i] is not None else draw_round_seed(self._round_rngs[i])
                       for i in rows]
        self._start_rounds(mask, round_seeds, options)
        self._prev_done[mask] = False
        info = batch_reset_info(self.core, RED)
        return self._observe(info), _with_masks(info, self.num_envs)

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._round_rngs:
            raise RuntimeError("call reset() before step()")
        red_action = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)
        blue_action = self.opponent.act(self.core, BLUE)
        result = self.core.step(red_action, blue_action)
        reward = np.array(result.reward, dtype=np.float64)
        terminated = np.array(result.terminated, dtype=bool)
        truncated = np.array(result.truncated, dtype=bool)
        info = batch_step_info(self.core, result, blue_action, RED)
        restarted = self._prev_done
        if self.metadata["autoreset_mode"] == AutoresetMode.DISABLED:
            restarted = np.zeros(self.num_envs, dtype=bool)  # ended rounds stay ended
        if restarted.any():
            rows = np.flatnonzero(restarted)
            round_seeds = [draw_round_seed(self._round_rngs[i]) for i in rows]
            self._start_rounds(restarted, round_seeds, None)
            overwrite_rows(info, restarted, batch_reset_info(self.core, RED))
            reward[restarted] = 0.0
            terminated[restarted] = False
            truncated[restarted] = False
        if self.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP:
            self._prev_done = terminated | truncated
        else:
            self._prev_done |= terminated | truncated
        observation = self._observe(info)
        reward = self._reward(reward, observation, info)
        reward[restarted] = 0.0  # a restarted round reports its reset, not a step
        return observation, reward, terminated, truncated, _with_masks(info, self.num_envs)

    # -- hooks for the goal-conditioned twin ---------------------------------------------
    def _start_rounds(
        self, mask: np.ndarray, round_seeds: list[int], options: dict[str, Any] | None
    ) -> None:
        self.core.reset(seeds=round_seeds, mask=mask)
        self.opponent.reset(mask, seeds=round_seeds)

    def _observe(self, info: dict[str, np.ndarray]) -> Any:
        return self.core.observation(RED)

    def _reward(self, reward: np.ndarray, observation: Any, info: dict[str, Any]) -> np.ndarray:
        return reward


class DogfightGoalVectorEnv(DogfightVectorEnv):
    """``num_envs`` rounds of ``TZSG3D-Goal-v0``; ``goal`` as ``DogfightGoalEnv``."""

    def __init__(self, num_envs: int = 1, goal: Any = None, **kwargs: Any) -> None:
        super().__init__(num_envs=num_envs, **kwargs)
        self.goal_reward = GoalReward.for_scenario(self.scenario, goal)
        self.single_observation_space = goal_observation_space(self.scenario.observation.kind)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._desired_goal = np.tile(self.goal_reward.desired_goal, (self.num_envs, 1))

    def compute_reward(
        self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any
    ) -> np.ndarray:
        """Vectorised goal reward (see ``GoalReward.compute_reward``)."""
        return self.goal_reward.compute_reward(achieved_goal, desired_goal, info)

    def reset(
        self,
        *,
        seed: int | Sequence[int] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        observation, info = super().reset(seed=seed, options=options)
        self._reward(np.zeros(self.num_envs), observation, info)
        return observation, _with_masks(info, self.num_envs)

    def _start_rounds(
        self, mask: np.ndarray, round_seeds: list[int], options: dict[str, Any] | None
    ) -> None:
        super()._start_rounds(mask, round_seeds, options)
        self._desired_goal[mask] = self.goal_reward.desired_goal_from(options)

    def _observe(self, info: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {
            "observation": self.core.observation(RED),
            "achieved_goal": self.goal_reward.achieved_goal(
                info["range_m"], info["ata_deg"], info["aa_deg"]
            ),
            "desired_goal": self._desired_goal.copy(),
        }

    def _reward(
        self, reward: np.ndarray, observation: dict[str, np.ndarray], info: dict[str, Any]
    ) -> np.ndarray:
        info["reward_base"] = reward
        info["is_success"] = self.goal_reward.is_success(
            observation["achieved_goal"], observation["desired_goal"]
        )
        return self.compute_reward(observation["achieved_goal"], observation["desired_goal"], info)


def _with_masks(info: dict[str, Any], n: int) -> dict[str, Any]:
    """Add Gymnasium's ``_key`` masks (every round reports every key)."""
    present = np.ones(n, dtype=bool)
    for key in [key for key in info if not key.startswith("_")]:
        info["_" + key] = present
    return info
