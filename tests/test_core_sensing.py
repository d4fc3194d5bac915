"""Sensor frames: random 0.1-0.2 s intervals, latency, noise, and the observation built on them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from envs.core import DogfightCore
from envs.observation import OBS_NAMES
from envs.scenario import apply_overrides, load_scenario

ONE_STEP = {"timing.decision_period_s": 0.01}  # one physics step per decision


def make_core(n_rounds: int = 1, name: str = "fig9a", **overrides: Any) -> DogfightCore:
    return DogfightCore(apply_overrides(load_scenario(name), overrides), n_rounds=n_rounds)


def record(core: DogfightCore, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """True states and red's sensed frames after each of ``steps`` one-step decisions."""
    steady = np.zeros(core.n_rounds, dtype=np.int64)
    states, frames = [], []
    for _ in range(steps):
        core.step(steady, steady)
        states.append(core.state.copy())
        frames.append(core.sensed(0).copy())
    return np.array(states), np.array(frames)


def test_frames_arrive_every_0_1_to_0_2_seconds() -> None:
    core = make_core(**ONE_STEP, escape_range_m=1e9)
    core.reset(seeds=[5])
    states, frames = record(core, 3000)
    arrivals = np.flatnonzero(np.any(frames[1:, 0] != frames[:-1, 0], axis=1)) + 1
    # Each frame is the opponent's true state at its arrival, held until the next one.
    np.testing.assert_array_equal(frames[arrivals, 0], states[arrivals, 0, 1])
    gaps = np.diff(arrivals)
    assert gaps.min() >= 9 and gaps.max() <= 20  # U(0.1, 0.2) s on a 0.01 s grid
    assert np.mean(gaps) * 0.01 == pytest.approx(0.15, abs=0.005)


def test_latency_reports_the_opponent_as_it_was() -> None:
    core = make_core(
        **ONE_STEP,
        **{"sensors.frames.enabled": False, "sensors.latency.enabled": True},
        **{"sensors.latency.seconds": 0.05},
    )
    states, frames = record(core, 40)
    np.testing.assert_array_equal(frames[10:, 0], states[5:-5, 0, 1])


def test_noise_has_the_configured_spread() -> None:
    core = make_core(
        **ONE_STEP,
        **{"sensors.frames.enabled": False, "sensors.noise.enabled": True},
        **{"sensors.noise.position_m": 20.0, "sensors.noise.angle_deg": 1.0},
    )
    states, frames = record(core, 2000)
    error = frames[:, 0] - states[:, 0, 1]
    assert np.std(error[:, :3]) == pytest.approx(20.0, rel=0.05)
    assert np.std(error[:, 4:]) == pytest.approx(math.radians(1.0), rel=0.05)
    assert np.all(error[:, 3] == 0.0)  # speed noise left at 0


def test_same_seed_same_round_other_seed_other_round() -> None:
    runs = []
    for seed in (7, 7, 8):
        core = make_core(**ONE_STEP)
        core.reset(seeds=[seed])
        runs.append(record(core, 200)[1])
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_initial_randomisation_is_seeded_and_bounded() -> None:
    core = make_core(n_rounds=3, **{"randomize.enabled": True, "randomize.position_m": 200.0})
    core.reset(seeds=[1, 2, 1])
    nominal = load_scenario("fig9a").initial_states()
    offsets = core.state - nominal
    np.testing.assert_array_equal(core.state[0], core.state[2])
    assert not np.array_equal(core.state[0], core.state[1])
    assert np.all(np.abs(offsets[:, :, :2]) <= 200.0) and np.all(offsets[:, :, 2:] == 0.0)


def test_observation_is_scaled_and_named() -> None:
    core = make_core()
    obs = core.observation(0)[0]
    assert obs.dtype == np.float32 and obs.shape == (len(OBS_NAMES),) == (14,)
    assert np.all(np.abs(obs) <= 1.0)
    values = dict(zip(OBS_NAMES, obs.tolist(), strict=True))
    assert values["v_r"] == pytest.approx((350 - 265) / 185, rel=1e-6)
    assert values["dh"] == pytest.approx(-1000 / 3000, rel=1e-6)
    assert values["hca"] == pytest.approx(0.0, abs=1e-6)  # crossing at right angles


def test_blue_sees_the_mirror_of_what_red_sees() -> None:
    core = make_core(**{"sensors.frames.enabled": False})
    swapped = make_core(**{"sensors.frames.enabled": False})
    swapped.set_state(core.state[:, ::-1])
    np.testing.assert_array_equal(core.observation(0), swapped.observation(1))
    np.testing.assert_array_equal(core.observation(1), swapped.observation(0))
    obs = core.observation(0)[0]
    assert obs[8] == pytest.approx(-obs[11], abs=1e-6)  # AA_r = pi - ATA_b
    assert obs[9] == pytest.approx(-obs[10], abs=1e-6)  # AA_b = pi - ATA_r


def test_observation_uses_the_stale_frame_not_the_truth() -> None:
    core = make_core()
    core.reset(seeds=[3])
    steady = np.zeros(1, dtype=np.int64)
    core.step(steady, steady)
    obs = core.observation(0)[0]
    scale = load_scenario("fig9a").observation.position_scale_m
    assert obs[5] == pytest.approx(core.sensed(0)[0, 0] / scale, rel=1e-6)
    assert core.sensed(0)[0, 1] != core.state[0, 1, 1]  # blue moved since the last frame
