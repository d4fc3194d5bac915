"""The candidate readings of the game (docs/reading.md §4-§6) in constructed situations:
the egocentric observation against closed forms, the reward readings against hand
computation, and the weapon zone's aspect term, on both backends."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from envs.core import DogfightCore
from envs.dogfight_env import observation_space
from envs.layout import (
    EGO_CLOSURE,
    EGO_COS_BANK,
    EGO_COS_GAMMA,
    EGO_HEIGHT,
    EGO_LOS_D,
    EGO_LOS_F,
    EGO_LOS_R,
    EGO_NAMES,
    EGO_RANGE,
    EGO_SIN_BANK,
    EGO_SIN_GAMMA,
    EGO_V,
    EGO_VOPP_F,
    EGO_VOPP_R,
    OBS_SIZE,
)
from envs.scenario import apply_overrides, load_scenario

NORTH, EAST, SOUTH, WEST = 0.0, math.pi / 2, math.pi, 3 * math.pi / 2
BACKENDS = ["numba", "python"]


def aircraft(x: float, y: float, h: float, heading: float, speed: float = 300.0,
             gamma: float = 0.0, bank: float = 0.0) -> list[float]:
    return [x, y, h, speed, gamma, heading, bank]


def core_in(red: list[float], blue: list[float], backend: str = "numba",
            **overrides: Any) -> DogfightCore:
    """A one-round fig9a core with the aircraft placed (sensor frames exact after set_state)."""
    scenario = apply_overrides(load_scenario("fig9a"), overrides)
    core = DogfightCore(scenario, n_rounds=1, backend=backend)
    core.reset(seeds=[0])
    core.set_state(np.array([red, blue]))
    return core


def egocentric(red: list[float], blue: list[float], backend: str = "numba") -> np.ndarray:
    core = core_in(red, blue, backend, **{"observation.kind": "egocentric"})
    return core.observation(0)[0].astype(np.float64)


# ---- egocentric observation -------------------------------------------------------------
def test_egocentric_view_has_the_size_and_bounds_of_the_space() -> None:
    assert len(EGO_NAMES) == OBS_SIZE
    space = observation_space("egocentric")
    assert space.shape == (OBS_SIZE,)
    bounded = np.isfinite(space.low)
    assert bounded.tolist() == [name.startswith(("sin", "cos", "los")) for name in EGO_NAMES]
    with pytest.raises(ValueError, match="egocentric"):
        observation_space("allocentric")


@pytest.mark.parametrize("backend", BACKENDS)
def test_target_dead_ahead_closing(backend: str) -> None:
    # Red at 5 km flying north at 300 m/s; blue 2 km ahead flying south at 200 m/s.
    obs = egocentric(aircraft(0, 0, 5000, NORTH, 300), aircraft(2000, 0, 5000, SOUTH, 200),
                     backend)
    assert obs[EGO_LOS_F] == pytest.approx(1.0)
    assert obs[EGO_LOS_R] == pytest.approx(0.0, abs=1e-7)
    assert obs[EGO_LOS_D] == pytest.approx(0.0, abs=1e-7)
    scale = 265.0 + 185.0
    assert obs[EGO_VOPP_F] == pytest.approx(-200.0 / scale, rel=1e-6)
    assert obs[EGO_CLOSURE] == pytest.approx(500.0 / scale, rel=1e-6)
    assert obs[EGO_RANGE] == pytest.approx(0.2, rel=1e-6)
    assert obs[EGO_HEIGHT] == pytest.approx((5000.0 - 500.0) / 6000.0, rel=1e-6)
    assert obs[EGO_V] == pytest.approx((300.0 - 265.0) / 185.0, rel=1e-6)
    assert (obs[EGO_SIN_GAMMA], obs[EGO_COS_GAMMA]) == pytest.approx((0.0, 1.0), abs=1e-7)


@pytest.mark.parametrize("backend", BACKENDS)
def test_left_and_right_differ_where_the_paper_view_cannot_tell(backend: str) -> None:
    """A target 30 deg left and 30 deg right: identical 14-dim paper vectors, opposite
    lateral line of sight in the egocentric view."""
    red = aircraft(0, 0, 5000, NORTH)
    d = 2000.0
    right = aircraft(d * math.cos(math.radians(30)), d * math.sin(math.radians(30)), 5000, NORTH)
    left = aircraft(d * math.cos(math.radians(30)), -d * math.sin(math.radians(30)), 5000, NORTH)
    paper_right = core_in(red, right, backend).observation(0)[0]
    paper_left = core_in(red, left, backend).observation(0)[0]
    # the paper's view differs only in blue's absolute y; the angles agree exactly
    assert np.allclose(np.delete(paper_right, 6), np.delete(paper_left, 6), atol=1e-6)
    ego_right = egocentric(red, right, backend)
    ego_left = egocentric(red, left, backend)
    assert ego_right[EGO_LOS_R] == pytest.approx(0.5, abs=1e-6)
    assert ego_left[EGO_LOS_R] == pytest.approx(-0.5, abs=1e-6)
    assert ego_right[EGO_LOS_F] == pytest.approx(math.sqrt(3) / 2, abs=1e-6)


@pytest.mark.parametrize("backend", BACKENDS)
def test_inverted_flips_the_vertical_and_lateral_axes(backend: str) -> None:
    """Blue above and to the right: upright red sees it up-right, inverted red down-left."""
    blue = aircraft(1000, 500, 6000, NORTH)
    upright = egocentric(aircraft(0, 0, 5000, NORTH), blue, backend)
    inverted = egocentric(aircraft(0, 0, 5000, NORTH, bank=math.pi), blue, backend)
    norm = math.sqrt(1000**2 + 500**2 + 1000**2)
    assert upright[EGO_LOS_D] == pytest.approx(-1000 / norm, abs=1e-6)  # up = negative down
    assert upright[EGO_LOS_R] == pytest.approx(500 / norm, abs=1e-6)
    assert inverted[EGO_LOS_D] == pytest.approx(1000 / norm, abs=1e-6)
    assert inverted[EGO_LOS_R] == pytest.approx(-500 / norm, abs=1e-6)
    assert (inverted[EGO_SIN_BANK], inverted[EGO_COS_BANK]) == pytest.approx((0.0, -1.0),
                                                                            abs=1e-7)
    assert inverted[EGO_LOS_F] == pytest.approx(upright[EGO_LOS_F], abs=1e-7)


def test_opponent_crossing_left_to_right() -> None:
    obs = egocentric(aircraft(0, 0, 5000, NORTH), aircraft(3000, 0, 5000, EAST, 300))
    assert obs[EGO_VOPP_R] == pytest.approx(300.0 / 450.0, rel=1e-6)
    assert obs[EGO_VOPP_F] == pytest.approx(0.0, abs=1e-7)
    assert obs[EGO_CLOSURE] == pytest.approx(300.0 / 450.0, rel=1e-6)  # red's own speed


def test_egocentric_views_agree_between_backends_through_a_round() -> None:
    scenario = apply_overrides(load_scenario("fig9c"), {"observation.kind": "egocentric"})
    cores = [DogfightCore(scenario, n_rounds=3, backend=b, seed=1) for b in BACKENDS]
    rng = np.random.default_rng(0)
    for core in cores:
        core.reset(seeds=7)
    for _ in range(15):
        red, blue = rng.integers(0, 7, 3), rng.integers(0, 7, 3)
        for core in cores:
            core.step(red, blue)
        for side in (0, 1):
            assert np.array_equal(cores[0].observation(side), cores[1].observation(side))


# ---- reward readings --------------------------------------------------------------------
def steady(core: DogfightCore, decisions: int) -> list[Any]:
    zero = np.zeros(1, dtype=np.int64)
    return [core.step(zero, zero) for _ in range(decisions)]


@pytest.mark.parametrize("backend", BACKENDS)
def test_per_hit_pays_r0_for_every_hit(backend: str) -> None:
    """Red 500 m behind blue: hits at decisions 1, 3, 5 (the kill), each worth r0."""
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH), backend,
                   **{"reward.env_reading": "per_hit"})
    r_env = [float(r.terms["r_env"][0]) for r in steady(core, 5)]
    assert r_env == [100.0, 0.0, 100.0, 0.0, 100.0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_per_hit_charges_hits_taken_and_a_crash(backend: str) -> None:
    core = core_in(aircraft(500, 0, 5000, NORTH), aircraft(0, 0, 5000, NORTH), backend,
                   **{"reward.env_reading": "per_hit"})
    assert float(steady(core, 1)[0].terms["r_env"][0]) == -100.0
    diving = core_in(aircraft(0, 0, 520, NORTH, gamma=-0.5), aircraft(5000, 0, 5000, NORTH),
                     backend, **{"reward.env_reading": "per_hit"})
    last = steady(diving, 1)[0]
    assert last.outcome[0] == 2 and float(last.terms["r_env"][0]) == -100.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_blood_change_pays_the_change_of_the_health_difference(backend: str) -> None:
    overrides = {"reward.blood_reading": "change"}
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH), backend,
                   **overrides)
    assert [float(r.terms["r_blood"][0]) for r in steady(core, 5)] == [1, 0, 1, 0, 1]
    level = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH), backend)
    assert [float(r.terms["r_blood"][0]) for r in steady(level, 5)] == [1, 1, 2, 2, 3]


def test_shaping_scale_multiplies_the_weighted_terms_only() -> None:
    placed = (aircraft(0, 0, 5000, NORTH), aircraft(4000, 300, 5200, EAST, 250))
    full = steady(core_in(*placed), 1)[0].terms
    tenth = steady(core_in(*placed, **{"reward.shaping_scale": 0.1}), 1)[0].terms
    for term in ("r_a", "r_d", "r_v", "r_blood"):
        assert tenth[term][0] == pytest.approx(full[term][0])
    weighted = full["r_shape"][0] - full["r_blood"][0]
    assert tenth["r_shape"][0] == pytest.approx(0.1 * weighted + full["r_blood"][0])


# ---- the zone's aspect term -------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_aspect_term_keeps_head_on_passes_from_scoring(backend: str) -> None:
    """Head on at 900 m: both sides score without the aspect term, neither with it; on the
    tail (HCA 0) the hit still counts."""
    head_on = (aircraft(0, 0, 5000, NORTH, 100), aircraft(900, 0, 5000, SOUTH, 100))
    aspect = {"weapon_zone.variants.calibrated.aspect_max_deg": 30.0}
    assert steady(core_in(*head_on, backend), 1)[0].hits[0].tolist() == [1, 1]
    assert steady(core_in(*head_on, backend, **aspect), 1)[0].hits[0].tolist() == [0, 0]
    tail = (aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH))
    assert steady(core_in(*tail, backend, **aspect), 1)[0].hits[0].tolist() == [1, 0]
