"""Game rules of DogfightCore in constructed situations: hits, end conditions, reward."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from envs.core import DogfightCore
from envs.geometry import relative_geometry
from envs.outcomes import END_REASONS
from envs.reward import normalise_episode_return, speed_reward
from envs.round_recorder import RoundRecorder
from envs.scenario import apply_overrides, load_scenario

NORTH, EAST, SOUTH = 0.0, math.pi / 2, math.pi
STEADY = 0


def aircraft(
    x: float, y: float, h: float, heading: float, speed: float = 300.0, gamma: float = 0.0
) -> list[float]:
    return [x, y, h, speed, gamma, heading, 0.0]


def core_in(
    red: list[float], blue: list[float], backend: str = "numba", **overrides: Any
) -> DogfightCore:
    """A one-round core (fig9a rules, dotted ``overrides``) with the aircraft placed."""
    scenario = apply_overrides(load_scenario("fig9a"), overrides)
    core = DogfightCore(scenario, n_rounds=1, backend=backend)
    core.reset(seeds=[0])
    core.set_state(np.array([red, blue]))
    return core


def fly_steady(core: DogfightCore, decisions: int) -> list[Any]:
    steady = np.zeros(core.n_rounds, dtype=np.int64)
    return [core.step(steady, steady) for _ in range(decisions)]


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_holding_the_target_kills_it_with_three_hits(backend: str) -> None:
    # Red 500 m behind blue, same heading and speed: ATA 0 all along, blue's ATA 180 deg.
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH), backend)
    results = fly_steady(core, 5)
    assert [r.hits[0].tolist() for r in results] == [[1, 0], [0, 0], [1, 0], [0, 0], [1, 0]]
    last = results[-1]
    assert core.health[0].tolist() == [3, 0]
    assert last.outcome[0] == 1 and END_REASONS[last.end_reason[0]] == "kill"
    assert last.terminated[0] and not last.truncated[0]
    assert last.terms["r_env"][0] == 100.0
    assert core.last_hit_time_s[0, 0] == pytest.approx(5.0)
    assert not any(r.terminated[0] for r in results[:-1])


def test_blue_scores_by_the_same_rules() -> None:
    core = core_in(aircraft(500, 0, 5000, NORTH), aircraft(0, 0, 5000, NORTH))
    results = fly_steady(core, 5)
    assert [int(r.hits[0, 1]) for r in results] == [1, 0, 1, 0, 1]
    assert results[-1].outcome[0] == 2 and results[-1].terms["r_env"][0] == -100.0
    assert results[-1].terms["r_blood"][0] == -3.0


def test_dwell_and_cooldown_timing() -> None:
    """Hits at dwell, then every cooldown + dwell; leaving the zone restarts the dwell."""
    core = core_in(
        aircraft(0, 0, 5000, NORTH),
        aircraft(500, 0, 5000, NORTH),
        **{
            "timing.decision_period_s": 0.01,
            "weapon_zone.variants.calibrated.dwell_s": 0.25,
            "weapon_zone.variants.calibrated.cooldown_s": 0.4,
        },
    )
    hit_steps = [k + 1 for k, r in enumerate(fly_steady(core, 160)) if r.hits[0, 0]]
    assert hit_steps == [25, 90, 155]
    assert core.done[0] and core.time_s[0] == pytest.approx(1.55)

    core = core_in(
        aircraft(0, 0, 5000, NORTH),
        aircraft(500, 0, 5000, NORTH),
        **{"timing.decision_period_s": 0.01, "weapon_zone.variants.calibrated.dwell_s": 0.25},
    )
    fly_steady(core, 20)
    behind, ahead = core.state[0, 0].copy(), core.state[0, 1].copy()
    core.set_state(np.array([behind, ahead + [0, 2000, 0, 0, 0, 0, 0]]))  # target off the nose
    assert fly_steady(core, 1)[0].hits[0, 0] == 0
    core.set_state(np.array([core.state[0, 0], core.state[0, 1] - [0, 2000, 0, 0, 0, 0, 0]]))
    hit_steps = [k + 1 for k, r in enumerate(fly_steady(core, 30)) if r.hits[0, 0]]
    assert hit_steps == [25]


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_going_below_the_hard_deck_loses(backend: str) -> None:
    red, blue = aircraft(0, 0, 505, NORTH, gamma=-0.2), aircraft(3000, 3000, 6000, EAST)
    core = core_in(red, blue, backend)
    result = fly_steady(core, 1)[0]
    assert result.outcome[0] == 2 and END_REASONS[result.end_reason[0]] == "crash"
    assert result.terminated[0] and result.terms["r_env"][0] == -100.0
    assert core.state[0, 0, 2] < 500.0 < core.state[0, 1, 2]
    assert core.time_s[0] < 1.0  # the round stops on the physics step of the crash


def test_both_below_the_deck_on_the_same_step_is_a_draw() -> None:
    core = core_in(
        aircraft(0, 0, 505, NORTH, gamma=-0.2), aircraft(0, 3000, 505, NORTH, gamma=-0.2)
    )
    result = fly_steady(core, 1)[0]
    assert result.outcome[0] == 3 and END_REASONS[result.end_reason[0]] == "both_crashed"
    assert result.terminated[0] and result.terms["r_env"][0] == 0.0


def test_last_hits_on_the_same_step_are_a_draw() -> None:
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(900, 0, 5000, SOUTH))  # head-on
    core.health[:] = 1
    result = fly_steady(core, 1)[0]
    assert result.hits[0].tolist() == [1, 1]
    assert result.outcome[0] == 3 and END_REASONS[result.end_reason[0]] == "mutual_kill"


def test_separating_beyond_the_escape_range_disengages() -> None:
    core = core_in(aircraft(0, 0, 5000, SOUTH), aircraft(9990, 0, 5000, NORTH))
    result = fly_steady(core, 1)[0]
    assert result.outcome[0] == 3 and END_REASONS[result.end_reason[0]] == "disengaged"
    assert result.terminated[0] and not result.truncated[0]
    assert result.range_m[0] > 10000.0


def test_300_seconds_truncate_the_round() -> None:
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(0, 3000, 5000, NORTH))  # formation
    results = fly_steady(core, 300)
    assert not any(r.terminated[0] or r.truncated[0] for r in results[:-1])
    last = results[-1]
    assert last.truncated[0] and not last.terminated[0]
    assert last.outcome[0] == 3 and END_REASONS[last.end_reason[0]] == "timeout"
    assert core.time_s[0] == pytest.approx(300.0)


def test_finished_rounds_stop_advancing() -> None:
    core = core_in(aircraft(0, 0, 5000, SOUTH), aircraft(9990, 0, 5000, NORTH))
    fly_steady(core, 1)
    frozen = core.state.copy(), core.time_s.copy()
    again = fly_steady(core, 1)[0]
    np.testing.assert_array_equal(core.state, frozen[0])
    np.testing.assert_array_equal(core.time_s, frozen[1])
    assert again.reward[0] == 0.0 and not again.terminated[0] and not again.truncated[0]
    assert END_REASONS[again.end_reason[0]] == "disengaged"


@pytest.mark.parametrize(
    ("blue", "speed_ratio", "weights"),
    [
        (aircraft(1500, 400, 5200, math.radians(45), 250), "own_over_opponent", (0.5, 0.25, 0.25)),
        (aircraft(5000, -900, 4000, SOUTH, speed=380), "own_over_opponent", (0.3, 0.4, 0.3)),
        (aircraft(1500, 400, 5200, math.radians(45), 250), "literal", (0.5, 0.25, 0.25)),
    ],
)  # fmt: skip
def test_reward_terms_match_hand_computation(
    blue: list[float], speed_ratio: str, weights: tuple[float, float, float]
) -> None:
    red = aircraft(0, 0, 5000, NORTH, speed=300)
    core = core_in(red, blue, **{"reward.speed_ratio": speed_ratio})
    core.health[0] = [3, 2]
    range_before = relative_geometry(np.array(red), np.array(blue))[0]
    result = fly_steady(core, 1)[0]
    own, other = core.state[0]
    range_after, ata, aa, _ = relative_geometry(own, other)
    ratio = own[3] / other[3] if speed_ratio == "own_over_opponent" else other[3] / own[3]
    expected = {
        "r_env": 0.0,
        "r_a": 1.0 - (ata + aa) / (2 * math.pi),
        "r_d": (range_before - range_after) / (300.0 * 1.0),
        "r_v": min(1.0, ratio - 0.5) if ratio >= 0.6 else 0.1,
        "r_blood": 1.0,
    }
    w_a, w_d, w_v = weights
    expected["r_shape"] = (
        w_a * expected["r_a"] + w_d * expected["r_d"] + w_v * expected["r_v"] + 1.0
    )
    for name, value in expected.items():
        assert result.terms[name][0] == pytest.approx(value, abs=1e-12), name
    assert result.reward[0] == pytest.approx(expected["r_shape"], abs=1e-12)
    assert result.range_m[0] == pytest.approx(range_after)
    assert result.ata_deg[0, 0] == pytest.approx(math.degrees(ata))
    assert result.aa_deg[0, 0] == pytest.approx(math.degrees(aa))


@pytest.mark.parametrize(
    ("ratio", "expected"), [(0.3, 0.1), (0.6, 0.1), (1.0, 0.5), (1.5, 1.0), (2.0, 1.0)]
)
def test_speed_reward_is_eq_14(ratio: float, expected: float) -> None:
    assert speed_reward(ratio) == pytest.approx(expected)


def test_recorder_keeps_frames_hits_and_the_kill() -> None:
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH))
    recorder = RoundRecorder(core)
    steady = np.zeros(1, dtype=np.int64)
    while not core.done[0]:
        recorder.add(core.step(steady, steady))
    record = recorder.record()
    assert record.times.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert record.health[-1].tolist() == [3, 0] and record.states.shape == (6, 2, 7)
    assert [(e.t, e.kind, e.shooter, e.target) for e in record.events] == [
        (1.0, "hit", 0, 1),
        (3.0, "hit", 0, 1),
        (5.0, "hit", 0, 1),
        (5.0, "kill", 0, 1),
    ]


def test_recorder_marks_a_crash_without_shooter() -> None:
    core = core_in(aircraft(0, 0, 505, NORTH, gamma=-0.2), aircraft(3000, 3000, 6000, EAST))
    recorder = RoundRecorder(core)
    steady = np.zeros(1, dtype=np.int64)
    recorder.add(core.step(steady, steady))
    [event] = recorder.record().events
    assert (event.kind, event.shooter, event.target) == ("crash", -1, 0)


@pytest.mark.parametrize(
    ("variant", "offset_deg", "hit_step"), [("literal", 1.0, 1), ("literal", 3.0, None),
                                            ("calibrated", 3.0, 100)]
)  # fmt: skip
def test_weapon_zone_variants_separate_by_cone(
    variant: str, offset_deg: float, hit_step: int | None
) -> None:
    """Eq. (11)'s 2 degree cone fires on the first step; 3 degrees needs the calibrated cone."""
    heading = math.radians(offset_deg)
    core = core_in(
        aircraft(0, 0, 5000, heading),
        aircraft(600, 0, 5000, heading),
        **{"timing.decision_period_s": 0.01, "weapon_zone.active": variant},
    )
    hits = [k + 1 for k, r in enumerate(fly_steady(core, 100)) if r.hits[0, 0]]
    assert hits[:1] == ([] if hit_step is None else [hit_step])


def test_episode_returns_normalise_with_the_config_bounds() -> None:
    bounds = load_scenario("fig9a").reward.episode_return_bounds
    normalised = normalise_episode_return(
        np.array([bounds[0], 0.0, bounds[1], 2 * bounds[1]]), bounds
    )
    np.testing.assert_allclose(normalised, [0.0, 0.5, 1.0, 1.5])  # outside stays outside


@pytest.mark.parametrize("reading", ["closure", "printed"])
def test_distance_reward_reads_eq13_as_configured(reading: str) -> None:
    red = aircraft(0, 0, 5000, NORTH, speed=300)
    blue = aircraft(1500, 400, 5200, math.radians(45), 250)
    core = core_in(red, blue, **{"reward.distance_reading": reading})
    range_before = relative_geometry(np.array(red), np.array(blue))[0]
    result = fly_steady(core, 1)[0]
    range_after = relative_geometry(*core.state[0])[0]
    closure, covered = range_before - range_after, 300.0 * 1.0
    expected = closure / covered if reading == "closure" else covered / closure
    assert result.terms["r_d"][0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("backend", ["numba", "python"])
def test_a_target_in_the_cone_outside_the_range_interval_is_not_hit(backend: str) -> None:
    # ATA 0 throughout (same heading and speed), held for 5 dwell periods.
    beyond = core_in(aircraft(0, 0, 5000, NORTH), aircraft(1100, 0, 5000, NORTH), backend)
    assert not any(r.hits[0].any() for r in fly_steady(beyond, 5))
    inside = core_in(aircraft(0, 0, 5000, NORTH), aircraft(990, 0, 5000, NORTH), backend)
    assert fly_steady(inside, 1)[0].hits[0].tolist() == [1, 0]
    too_close = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH), backend,
                        **{"weapon_zone.variants.calibrated.min_range_m": 600.0})
    assert not any(r.hits[0].any() for r in fly_steady(too_close, 5))
