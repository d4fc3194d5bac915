"""``TZSG3D-Goal-v0``: the dogfight as a goal-conditioned env for hindsight relabelling (HER).

The goal is a relative posture of red on blue: ``(range / range_scale_m, ATA / 180°,
AA / 180°)`` from the true states. The default desired goal is the weapon-zone posture
of the scenario's active weapon zone: range in the middle of the zone's range interval,
ATA 0, AA 0, reached within the zone's half-width in range (so anywhere in the zone's
range), the zone's cone in ATA, and ``aa_tolerance_deg`` in AA (60°: well aft of blue's
wing line, not abeam). The paper says nothing of the goal's tolerances or of a goal reward
(docs/reading.md §8): the AA tolerance and the bonus are interpretations; their values live
in the scenario's ``goal`` section (``paper_configs/scenarios/_game_rules.yaml``), and a
``goal=`` argument (a ``GoalConfig`` or a dict of some of its fields) overrides them.

Reward contract (docs/architecture.md): ``compute_reward(achieved, desired, info)`` is
``info["reward_base"]`` (the goal-independent game reward, 0 when absent) plus ``bonus``
where the achieved posture is within tolerance of the desired one; the step reward equals
it exactly, and ``info["is_success"]`` says whether the goal was reached.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pydantic import ValidationError

from envs.dogfight_env import DogfightEnv, observation_space
from envs.scenario import GoalConfig

GOAL_DIM = 3


def goal_observation_space(kind: str = "paper") -> spaces.Dict:
    """``observation`` (14, of the given kind) plus ``achieved_goal`` and ``desired_goal``
    (3 each)."""
    goal_box = spaces.Box(
        low=np.zeros(GOAL_DIM, np.float32),
        high=np.array([np.inf, 1.0, 1.0], np.float32),
        dtype=np.float32,
    )
    return spaces.Dict({"observation": observation_space(kind), "achieved_goal": goal_box,
                        "desired_goal": goal_box})


def weapon_zone(scenario: Any) -> tuple[float, float, float]:
    """``(min_range_m, range_m, cone_deg)`` of the scenario's active weapon zone."""
    zone = scenario.weapon_zone.zone
    return float(zone.min_range_m), float(zone.range_m), float(zone.cone_deg)


def reward_base(info: Any) -> Any:
    """``info["reward_base"]`` for a dict, a batch of dicts (any shape) or None (0)."""
    if info is None:
        return 0.0
    if isinstance(info, Mapping):
        return np.asarray(info.get("reward_base", 0.0), dtype=np.float64)
    batch = np.asarray(info, dtype=object)
    flat = [0.0 if item is None else item.get("reward_base", 0.0) for item in batch.ravel()]
    return np.asarray(flat, dtype=np.float64).reshape(batch.shape)


class GoalReward:
    """The goal arithmetic shared by the single and the vector goal env."""

    def __init__(
        self, config: GoalConfig, zone: tuple[float, float, float], range_scale_m: float
    ) -> None:
        min_range_m, max_range_m, cone_deg = zone
        self.config = config
        self.range_scale_m = float(range_scale_m)
        middle, half_width = (min_range_m + max_range_m) / 2.0, (max_range_m - min_range_m) / 2.0
        desired_range = config.range_m if config.range_m is not None else middle
        range_tol = config.range_tolerance_m if config.range_tolerance_m is not None else half_width
        ata_tol = config.ata_tolerance_deg if config.ata_tolerance_deg is not None else cone_deg
        self.desired_goal = self.achieved_goal(
            np.float64(desired_range), np.float64(config.ata_deg), np.float64(config.aa_deg)
        )
        self.tolerance = np.array(
            [range_tol / self.range_scale_m, ata_tol / 180.0, config.aa_tolerance_deg / 180.0]
        )
        self.bonus = float(config.bonus)

    @classmethod
    def for_scenario(cls, scenario: Any, goal: GoalConfig | Mapping[str, Any] | None) -> GoalReward:
        """Build from the scenario's weapon zone and a ``GoalConfig`` (or its fields as a dict)."""
        if goal is None:
            config = scenario.goal
        elif isinstance(goal, GoalConfig):
            config = goal
        elif isinstance(goal, Mapping):
            try:
                config = GoalConfig(**{**scenario.goal.model_dump(), **goal})
            except ValidationError as error:
                raise ValueError(f"goal: invalid goal configuration:\n{error}") from None
        else:
            raise TypeError(f"goal must be a GoalConfig, a dict or None, got {type(goal).__name__}")
        range_scale_m = config.range_scale_m or scenario.observation.position_scale_m
        return cls(config, weapon_zone(scenario), range_scale_m)

    def achieved_goal(self, range_m: Any, ata_deg: Any, aa_deg: Any) -> np.ndarray:
        """Scaled posture ``(range, ATA, AA)`` (float32, trailing axis of 3)."""
        return np.stack(
            [
                np.asarray(range_m, np.float64) / self.range_scale_m,
                np.asarray(ata_deg, np.float64) / 180.0,
                np.asarray(aa_deg, np.float64) / 180.0,
            ],
            axis=-1,
        ).astype(np.float32)

    def desired_goal_from(self, options: Mapping[str, Any] | None) -> np.ndarray:
        """``options["desired_goal"]`` (scaled, 3 values) when given, else the configured goal."""
        if not options or options.get("desired_goal") is None:
            return self.desired_goal.copy()
        goal = np.asarray(options["desired_goal"], dtype=np.float32)
        if goal.shape != (GOAL_DIM,):
            raise ValueError(
                f"options['desired_goal'] must hold {GOAL_DIM} scaled values (range, ATA, AA), "
                f"got shape {goal.shape}"
            )
        return goal

    def is_success(self, achieved_goal: Any, desired_goal: Any) -> np.ndarray:
        """Whether each achieved posture is within tolerance of its desired one."""
        gap = np.abs(np.asarray(achieved_goal, np.float64) - np.asarray(desired_goal, np.float64))
        return np.all(gap <= self.tolerance, axis=-1)

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """``reward_base(info) + bonus * is_success``, over any leading axes."""
        return reward_base(info) + self.bonus * self.is_success(achieved_goal, desired_goal)


class DogfightGoalEnv(DogfightEnv):
    """
    ``TZSG3D-v0`` with a ``Dict`` observation for goal-conditioned learning.

    ## Observation Space

    ``Dict(observation=Box(14,), achieved_goal=Box(3,), desired_goal=Box(3,))``, float32.
    Goals are ``(range / range_scale_m, ATA / 180°, AA / 180°)`` of red on blue.

    ## Rewards

    ``compute_reward(achieved_goal, desired_goal, info)`` = ``info["reward_base"]`` (the
    ``TZSG3D-v0`` reward) + ``goal.bonus`` when the achieved posture is within tolerance of
    the desired one (``info["is_success"]``). At reset ``reward_base`` is 0.

    ## Arguments

    As ``TZSG3D-v0`` plus ``goal``: a ``GoalConfig`` or a dict of its fields (desired
    posture, tolerances, bonus, range scale). ``reset(options={"desired_goal": g})`` sets
    the desired goal (scaled, 3 values) of one round.
    """

    def __init__(self, *args: Any, goal: GoalConfig | Mapping[str, Any] | None = None,
                 **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.goal_reward = GoalReward.for_scenario(self.scenario, goal)
        self.observation_space = goal_observation_space(self.scenario.observation.kind)
        self._desired_goal = self.goal_reward.desired_goal.copy()

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """Vectorised goal reward: ``info["reward_base"]`` + bonus where the goal is reached."""
        return self.goal_reward.compute_reward(achieved_goal, desired_goal, info)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        self._desired_goal = self.goal_reward.desired_goal_from(options)
        vector, info = super().reset(seed=seed, options=options)
        observation = self._goal_observation(vector, info)
        info["reward_base"] = 0.0
        info["is_success"] = bool(
            self.goal_reward.is_success(observation["achieved_goal"], observation["desired_goal"])
        )
        return observation, info

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        vector, base, terminated, truncated, info = super().step(action)
        observation = self._goal_observation(vector, info)
        achieved, desired = observation["achieved_goal"], observation["desired_goal"]
        info["reward_base"] = base
        info["is_success"] = bool(self.goal_reward.is_success(achieved, desired))
        reward = float(self.compute_reward(achieved, desired, info))
        return observation, reward, terminated, truncated, info

    def _goal_observation(self, vector: np.ndarray, info: Mapping[str, Any]) -> dict[str, Any]:
        return {
            "observation": vector,
            "achieved_goal": self.goal_reward.achieved_goal(
                info["range_m"], info["ata_deg"], info["aa_deg"]
            ),
            "desired_goal": self._desired_goal.copy(),
        }
