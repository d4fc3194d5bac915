"""Invariants of the game core under everything switched on at once.

Random red, the all-round expert as blue, sensor noise and latency on, initial postures
randomised: thousands of round-decisions must keep every state finite, health within
[0, 3], rounds that ended frozen, and outcome and end reason telling one consistent story.
"""

from __future__ import annotations

import numpy as np

from envs.core import DogfightCore
from envs.experts import make_opponent
from envs.outcomes import (
    BLUE_WIN,
    DRAW,
    REASON_BOTH_CRASHED,
    REASON_CRASH,
    REASON_DISENGAGED,
    REASON_KILL,
    REASON_MUTUAL_KILL,
    REASON_ONGOING,
    REASON_TIMEOUT,
    RED_WIN,
)
from envs.scenario import apply_overrides, load_scenario

ROUNDS = 64
DECISIONS = 400
EVERYTHING_ON = {
    "sensors.noise.enabled": True,
    "sensors.noise.position_m": 50.0,
    "sensors.noise.speed_mps": 20.0,
    "sensors.noise.angle_deg": 5.0,
    "sensors.latency.enabled": True,
    "sensors.latency.seconds": 0.3,
    "randomize.enabled": True,
    "randomize.position_m": 3000.0,
    "randomize.altitude_m": 2000.0,
    "randomize.heading_deg": 180.0,
    "randomize.speed_mps": 150.0,
}
WIN_REASONS = {REASON_KILL, REASON_CRASH}
DRAW_REASONS = {REASON_BOTH_CRASHED, REASON_MUTUAL_KILL, REASON_DISENGAGED, REASON_TIMEOUT}


def test_random_play_with_noise_latency_and_random_postures_keeps_the_invariants() -> None:
    scenario = apply_overrides(load_scenario("fig9c"), EVERYTHING_ON)
    core = DogfightCore(scenario, n_rounds=ROUNDS)
    core.reset(seeds=list(range(ROUNDS)))
    red = make_opponent("random", ROUNDS, seed=1, stream=0)
    blue = make_opponent("expert", ROUNDS, seed=2, stream=1)
    max_health = scenario.red.health
    seen_reasons: set[int] = set()
    frozen_checks = 0
    for decision in range(DECISIONS):
        before_time = core.time_s.copy()
        frozen = core.done.copy()
        frozen_state = core.state[frozen].copy()
        result = core.step(red.act(core, 0), blue.act(core, 1))

        assert np.isfinite(core.state).all()
        assert np.isfinite(result.reward).all()
        assert np.isfinite(core.observation(0)).all() and np.isfinite(core.observation(1)).all()
        assert ((core.health >= 0) & (core.health <= max_health)).all()
        np.testing.assert_array_equal(core.state[frozen], frozen_state)  # ended rounds frozen
        frozen_checks += int(frozen.sum())
        assert (core.time_s[~frozen] > before_time[~frozen]).all()
        assert not (result.terminated & result.truncated).any()

        ended = result.terminated | result.truncated
        for i in np.nonzero(ended)[0]:
            outcome, reason = int(result.outcome[i]), int(result.end_reason[i])
            seen_reasons.add(reason)
            if outcome in (RED_WIN, BLUE_WIN):
                assert reason in WIN_REASONS
                loser = 1 if outcome == RED_WIN else 0
                if reason == REASON_KILL:
                    assert core.health[i, loser] == 0 and core.health[i, 1 - loser] > 0
            else:
                assert outcome == DRAW and reason in DRAW_REASONS
            assert bool(result.truncated[i]) == (reason == REASON_TIMEOUT)
        assert (result.end_reason[~ended & ~frozen] == REASON_ONGOING).all()

        if decision % 50 == 49:  # ended rounds wait frozen until the next restart
            restart = core.done.copy()
            seeds = [ROUNDS * (decision + 1) + int(i) for i in np.nonzero(restart)[0]]
            core.reset(seeds=seeds, mask=restart)
            red.reset(mask=restart)
            blue.reset(mask=restart)
    # Random play from random postures reaches the common endings, and ended rounds waited.
    assert {REASON_KILL, REASON_CRASH} <= seen_reasons
    assert frozen_checks > 0
