"""The dogfight as a PettingZoo ``ParallelEnv``: both sides learn (self-play, minimax).

Agents ``"red"`` and ``"blue"`` act at once, each with ``Discrete(7)`` and its own 14-dim
view (own quantities first, the opponent from its own sensor frames). Rewards are
zero-sum: blue gets red's reward negated. Each agent's info is the single env's info from
its own point of view (``envs.info``): ``health`` and ``hits`` are (own, opponent),
``outcome`` is its own win or loss, the reward terms are its own (blue's = red's negated),
and ``opponent_action`` is the action the other agent took this step (``-1`` at reset),
which minimax learners store.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from envs.dogfight_env import (
    draw_round_seed,
    observation_space,
    resolve_aircraft,
    resolve_scenario,
)
from envs.info import reset_info, step_info
from envs.layout import BLUE, N_ACTIONS, RED

AGENTS: tuple[str, str] = ("red", "blue")
_SIDES: dict[str, int] = {"red": RED, "blue": BLUE}


class DogfightParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """Red and blue act together; ``scenario``, ``aircraft`` and ``backend`` as ``TZSG3D-v0``."""

    metadata: dict[str, Any] = {"name": "tzsg3d_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(
        self, scenario: Any = "fig9c", backend: str = "numba", render_mode: str | None = None,
        aircraft: Any = None,
    ) -> None:
        from envs.core import DogfightCore

        if render_mode is not None:
            raise ValueError(f"render_mode: no rendering is implemented (allowed: None), got "
                             f"{render_mode!r}")
        self.render_mode = render_mode
        self.scenario = resolve_scenario(scenario)
        self.core = DogfightCore(self.scenario, n_rounds=1, backend=backend,
                                 aircraft=resolve_aircraft(aircraft))
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._observation_space = observation_space(self.scenario.observation.kind)
        self._action_space = spaces.Discrete(N_ACTIONS)
        self._np_random: np.random.Generator | None = None
        self._actions = (np.zeros(1, np.int64), np.zeros(1, np.int64))

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_space

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
        round_seed = seed if seed is not None else draw_round_seed(self._np_random)
        self.core.reset(seeds=[round_seed])
        self.agents = list(AGENTS)
        observations = {agent: self._observe(agent) for agent in self.agents}
        infos = {agent: reset_info(self.core, 0, _SIDES[agent]) for agent in self.agents}
        return observations, infos

    def step(self, actions: dict[str, Any]) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        if not self.agents:
            raise RuntimeError("the round is over: call reset() before step()")
        missing = set(self.agents) - set(actions)
        if missing:
            raise ValueError(f"actions: missing an action for {sorted(missing)}")
        red_action, blue_action = self._actions
        red_action[0] = int(actions["red"])
        blue_action[0] = int(actions["blue"])
        result = self.core.step(red_action, blue_action)
        red_reward = float(result.reward[0])
        terminated = bool(result.terminated[0])
        truncated = bool(result.truncated[0])
        agents = self.agents
        observations = {agent: self._observe(agent) for agent in agents}
        rewards = {"red": red_reward, "blue": -red_reward}
        terminations = dict.fromkeys(agents, terminated)
        truncations = dict.fromkeys(agents, truncated)
        infos = {
            "red": step_info(self.core, result, 0, int(blue_action[0]), RED),
            "blue": step_info(self.core, result, 0, int(red_action[0]), BLUE),
        }
        if terminated or truncated:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def _observe(self, agent: str) -> np.ndarray:
        return self.core.observation(_SIDES[agent])[0]

    def state(self) -> np.ndarray:
        """The true states of both aircraft, ``(2, 7)`` (red first)."""
        return self.core.state[0].copy()

    def close(self) -> None:
        pass
