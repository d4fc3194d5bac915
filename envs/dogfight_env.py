"""``TZSG3D-v0``: the 1v1 dogfight as a single-agent Gymnasium environment (red learns)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, SupportsInt

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs.info import reset_info, step_info
from envs.layout import (
    BLUE,
    EGO_UNIT_ENTRIES,
    F_REWARD,
    N_ACTIONS,
    OBS_ANGLE_ENTRIES,
    OBS_SIZE,
    RED,
)

OBS_DIM = OBS_SIZE  # the observation size under the name this module has always exported
_ANGLE_ENTRIES = OBS_ANGLE_ENTRIES  # angles mapped from [0, pi] onto [-1, 1]
# Round seeds drawn when reset() is called without one; SeedSequence takes any such integer.
_ROUND_SEED_HIGH = 2**63 - 1


def draw_round_seed(np_random: np.random.Generator) -> int:
    """Seed of the next round when none is given: drawn from the env's own generator."""
    return int(np_random.integers(0, _ROUND_SEED_HIGH))


def resolve_scenario(scenario: Any) -> Any:
    """A ``Scenario`` as is; a name or a path loaded with ``envs.scenario.load_scenario``."""
    from envs.scenario import Scenario, load_scenario

    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str | Path):
        return load_scenario(scenario)
    raise TypeError(
        f"scenario must be a scenario name, a path to a scenario YAML file or a Scenario, "
        f"got {type(scenario).__name__}"
    )


def resolve_aircraft(aircraft: Any) -> Any:
    """``None`` (the scenario's own aircraft), ``AircraftLimits`` as is, a name or a path
    loaded with ``envs.aircraft.load_aircraft``, or a mapping of its fields."""
    from envs.aircraft import AircraftLimits, limits_from_dict, load_aircraft

    if aircraft is None or isinstance(aircraft, AircraftLimits):
        return aircraft
    if isinstance(aircraft, str | Path):
        return load_aircraft(aircraft)
    if isinstance(aircraft, Mapping):
        return limits_from_dict(dict(aircraft), source="aircraft")
    raise TypeError(f"aircraft must be None, an aircraft name, a path to an aircraft YAML "
                    f"file, a mapping of its fields or AircraftLimits, got "
                    f"{type(aircraft).__name__}")


def observation_space(kind: str = "paper") -> spaces.Box:
    """The 14-dim view of one side: the paper's angles (AA, ATA, HCA), or the egocentric
    view's sines, cosines and unit line of sight, lie in [-1, 1]; the rest is unbounded.

    Speeds and positions are only scaled to *about* [-1, 1] (positions drift without bound
    during a round), so their bounds stay infinite rather than pretend to a range.
    """
    if kind not in ("paper", "egocentric"):
        raise ValueError(f"observation kind: allowed 'paper', 'egocentric'; got {kind!r}")
    bounded = _ANGLE_ENTRIES if kind == "paper" else EGO_UNIT_ENTRIES
    low = np.full(OBS_DIM, -np.inf, dtype=np.float32)
    high = np.full(OBS_DIM, np.inf, dtype=np.float32)
    low[list(bounded)] = -1.0
    high[list(bounded)] = 1.0
    return spaces.Box(low, high, dtype=np.float32)


class DogfightEnv(gym.Env[np.ndarray, np.int64]):
    """
    ## Description

    A 1v1 air-combat pursuit in three dimensions (Lu, Ru et al., "Enhanced LSTM-DQN
    algorithm for a two-player zero-sum game in three-dimensional space"). Two identical
    3-DOF point-mass aircraft fly at 100 Hz; every second each side picks one of 7 basic
    manoeuvres. Red is the agent; blue is an opponent policy (a built-in expert state
    machine by default, or any callable). Each side scores a hit by holding the other in its
    weapon zone (range and cone) long enough; three hits win the round.

    ## Action Space

    ``Discrete(7)``, the manoeuvre red flies for the next decision (1 s):

    | Num | Manoeuvre                      |
    |-----|--------------------------------|
    | 0   | steady flight (all trim)       |
    | 1   | max normal load factor (pull)  |
    | 2   | min normal load factor (push)  |
    | 3   | max axial load factor (thrust) |
    | 4   | min axial load factor (brake)  |
    | 5   | roll right at max rate         |
    | 6   | roll left at max rate          |

    ## Observation Space

    ``Box((14,), float32)``, red's own view (``envs.observation``), each entry scaled to
    about [-1, 1]; the angles lie in [-1, 1] exactly (0 rad -> -1, pi -> 1), the other
    bounds are infinite:

    | Num | Observation                                    | Scaling                    |
    |-----|------------------------------------------------|----------------------------|
    | 0   | red speed v_r                                  | (v - 265) / 185            |
    | 1   | blue speed v_b (sensed)                        | (v - 265) / 185            |
    | 2-4 | red north, east, altitude x_r, y_r, h_r        | x / 10 km, (h - 6 km) / 6 km |
    | 5-7 | blue north, east, altitude (sensed)            | as red's                   |
    | 8   | AA_r: blue's aspect angle seen from red        | 2 a / pi - 1               |
    | 9   | AA_b: red's aspect angle seen from blue        | 2 a / pi - 1               |
    | 10  | ATA_r: red's antenna train angle on blue       | 2 a / pi - 1               |
    | 11  | ATA_b: blue's antenna train angle on red       | 2 a / pi - 1               |
    | 12  | altitude difference h_r - h_b                  | / 3 km                     |
    | 13  | heading crossing angle HCA                     | 2 a / pi - 1               |

    (default scales; each scenario's ``observation`` section sets them.)

    Blue's quantities come from red's latest sensor frame (frames at random 0.1-0.2 s
    intervals, with the scenario's latency and noise), and bank is not observed: the
    problem is partially observable.

    ## Rewards

    ``r = r_env + r_shape`` with ``r_shape = w_a r_a + w_d r_d + w_v r_v + r_blood``:
    ``r_env`` = +100 on a win, -100 on a loss (crash included), 0 otherwise; ``r_a``
    rewards pointing at the opponent's tail, ``r_d`` closure, ``r_v`` the speed ratio,
    ``r_blood`` the health difference. Every term is reported separately in ``info``.

    ## Starting State

    The scenario's posture (``fig9a``, ``fig9b``, ``fig9c`` are the paper's Table 4/5),
    health 3 each. ``reset(seed=s)`` fixes the round: sensor timing, noise and any random
    opponent; the same seed gives the same round. Without a seed the next round's seed is
    drawn from the env's generator (seeded by the last ``reset(seed=...)``).

    ## Episode End

    1. Termination: one side's health reaches 0 (kill), an aircraft goes below the hard
       deck (crash), both fall on the same step (draw), or the two separate beyond the
       escape range (draw, disengaged).
    2. Truncation: the round reaches the scenario's time limit (300 s) without a result.

    ## Info

    From ``reset`` and every ``step``: ``outcome`` (``"ongoing"`` until the last step, then
    ``"win"``, ``"loss"`` or ``"draw"``), ``end_reason``, ``health`` (red, blue), ``hits``
    (red, blue) this decision, ``opponent_action`` (blue's manoeuvre this decision, ``-1``
    at reset), ``range_m``, ``ata_deg``, ``aa_deg`` (red's), ``time_s`` and every reward
    term ``r_env``, ``r_a``, ``r_d``, ``r_v``, ``r_blood``, ``r_shape`` (0 at reset).

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import envs
    >>> env = gym.make("TZSG3D-v0", scenario="fig9c", opponent="expert")
    >>> obs, info = env.reset(seed=0)

    ```

    | Parameter  | Type                    | Default    | Description                       |
    |------------|-------------------------|------------|-----------------------------------|
    | `scenario` | str, path or `Scenario` | `"fig9c"`  | starting posture and game rules   |
    | `opponent` | str or callable         | `"expert"` | blue: an expert name (below) or a |
    |            |                         |            | callable `f(obs_14) -> action`    |
    | `backend`  | `"numba"` / `"python"`  | `"numba"`  | core (`python`: the reference)    |
    | `record`   | bool                    | `False`    | keep the round for `round_record` |
    | `record_rate_hz` | float             | `10.0`     | frames per second it keeps        |
    | `render_mode` | `None` / `"rgb_array"` | `None`   | `render()` draws the round so far |
    | `aircraft` | name, path, mapping or `AircraftLimits` | `None` | limits both sides fly   |
    |            |                         |            | with (`None`: the scenario's)     |

    Expert names: ``expert`` (all-round), ``pursuit``, ``evade``, ``straight``, ``random``.
    ``render_mode="rgb_array"`` records the round (as ``record=True``) and ``render()``
    returns it drawn in 3-D (``envs.render.render_round``); the drawing happens in
    ``render()`` only, so ``step`` pays for the recording alone.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(
        self,
        scenario: Any = "fig9c",
        opponent: Any = "expert",
        backend: str = "numba",
        record: bool = False,
        render_mode: str | None = None,
        record_rate_hz: float = 10.0,
        aircraft: Any = None,
    ) -> None:
        from envs.core import DogfightCore
        from envs.experts import make_opponent

        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode: allowed None or {self.metadata['render_modes']}, got "
                f"{render_mode!r}"
            )
        self.render_mode = render_mode
        self.scenario = resolve_scenario(scenario)
        self.core = DogfightCore(self.scenario, n_rounds=1,
                                 backend=backend, aircraft=resolve_aircraft(aircraft))
        self.opponent = make_opponent(opponent, 1, seed=0)
        self.record = record or render_mode == "rgb_array"
        self.record_rate_hz = record_rate_hz
        if self.record:
            from envs.round_recorder import steps_per_frame

            core = self.core  # a bad rate fails here, not at reset
            steps_per_frame(record_rate_hz, core.physics_dt_s, core.physics_steps_per_decision)
        self.observation_space = observation_space(self.scenario.observation.kind)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self._red_action = np.zeros(1, dtype=np.int64)
        self._round_seed: int | None = None
        self._recorder: Any = None  # an envs.round_recorder.RoundRecorder while recording

    # -- gymnasium API -------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        round_seed = seed if seed is not None else draw_round_seed(self.np_random)
        self._start_round(round_seed)
        return self._observe(), reset_info(self.core, 0, RED)

    def step(self, action: SupportsInt) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._round_seed is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        if self.core.done[0]:
            raise gym.error.ResetNeeded("the round is over: call reset() before step()")
        self._red_action[0] = int(action)
        blue_action = self.opponent.act(self.core, BLUE)
        result = self.core.step(self._red_action, blue_action)
        info = step_info(self.core, result, 0, int(blue_action[0]), RED)
        if self._recorder is not None:
            self._recorder.add(result, self._red_action, blue_action)
        terminated, truncated = result.flags[:, 0].tolist()
        return self._observe(), float(result.floats[F_REWARD, 0]), terminated, truncated, info

    # -- helpers -------------------------------------------------------------------------
    def _start_round(self, round_seed: int) -> None:
        """Reset the core and the opponent for one round seeded ``round_seed``."""
        self._round_seed = round_seed
        self.core.reset(seeds=[round_seed])
        self.opponent.reset(np.ones(1, dtype=bool), seeds=[round_seed])
        if self.record:
            from envs.round_recorder import RoundRecorder

            self._recorder = RoundRecorder(self.core, frame_rate_hz=self.record_rate_hz)

    def _observe(self) -> np.ndarray:
        return self.core.observation(RED)[0]

    def round_record(self) -> Any:
        """The round so far as a tacview ``RoundRecord`` (export with ``envs.tacview``)."""
        if self._recorder is None:
            raise RuntimeError(
                "round_record() needs the env built with record=True and reset at least once"
            )
        return self._recorder.record()

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The round so far drawn as an ``(H, W, 3)`` uint8 image (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        if self._recorder is None:
            raise gym.error.ResetNeeded("call reset() before render()")
        from envs.render import render_round

        return render_round(self._recorder.record())
