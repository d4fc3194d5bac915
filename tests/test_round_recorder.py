"""The round recorder: re-flown sub-decision frames, clipped ends, events, health, ACMI rate."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from benchmark.cli import main
from envs.core import DogfightCore
from envs.round_recorder import RoundRecorder, refly_decision, steps_per_frame
from envs.scenario import apply_overrides, load_scenario
from envs.tacview import read_acmi, round_record_from_acmi, write_acmi

NORTH = 0.0


def aircraft(x: float, y: float, h: float, heading: float, speed: float = 300.0,
             gamma: float = 0.0) -> list[float]:
    return [x, y, h, speed, gamma, heading, 0.0]


def core_in(red: list[float], blue: list[float], backend: str = "numba", n_rounds: int = 1,
            **overrides: Any) -> DogfightCore:
    """A core on fig9a's rules (dotted ``overrides``) with the aircraft placed in every round."""
    scenario = apply_overrides(load_scenario("fig9a"), overrides)
    core = DogfightCore(scenario, n_rounds=n_rounds, backend=backend)
    core.reset(seeds=list(range(n_rounds)))
    core.set_state(np.array([red, blue]))
    return core


# Loops through the vertical, rolls, pushes, thrust and brake: every manoeuvre.
PLAN = [1, 1, 1, 1, 5, 1, 1, 0, 6, 6, 2, 3, 4, 1, 1, 1, 1, 5, 5, 0]
SENSOR_VARIANTS = {
    "plain": {},
    "latency+noise": {"sensors.latency.enabled": True, "sensors.latency.seconds": 0.05,
                      "sensors.noise.enabled": True, "sensors.noise.position_m": 5.0,
                      "sensors.noise.speed_mps": 1.0, "sensors.noise.angle_deg": 0.5},
}  # fmt: skip


@pytest.mark.parametrize(
    ("backend", "sensors"), [("numba", "plain"), ("numba", "latency+noise"), ("python", "plain")]
)
def test_reflown_decision_ends_on_the_core_state(backend: str, sensors: str) -> None:
    core = core_in(aircraft(0, 0, 8000, NORTH, 250.0), aircraft(6000, 6000, 8000, math.pi),
                   backend=backend, **SENSOR_VARIANTS[sensors])
    limits = core.limits.as_array()
    for k, red in enumerate(PLAN):
        blue = PLAN[-1 - k]
        start = core.state[0].copy()
        core.step(np.array([red]), np.array([blue]))
        assert not core.done[0]
        for side, action in ((0, red), (1, blue)):
            frames = refly_decision(start[side], action, 100, 10, limits, core.physics_dt_s)
            assert frames.shape == (10, 7)
            np.testing.assert_allclose(frames[-1], core.state[0, side], rtol=0, atol=1e-9)


def test_sub_frames_are_the_states_of_a_core_deciding_at_10_hz() -> None:
    red, blue = aircraft(0, 0, 8000, NORTH, 250.0), aircraft(6000, 6000, 8000, math.pi)
    coarse = core_in(red, blue)
    fine = core_in(red, blue, **{"timing.decision_period_s": 0.1})
    recorder = RoundRecorder(coarse)
    expected = [fine.state[0].copy()]
    for k, action in enumerate(PLAN[:8]):
        actions = (np.array([action]), np.array([PLAN[-1 - k]]))
        recorder.add(coarse.step(*actions), *actions)
        for _ in range(10):
            fine.step(*actions)
            expected.append(fine.state[0].copy())
    record = recorder.record()
    np.testing.assert_allclose(record.times, np.arange(81) * 0.1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(record.states, np.array(expected), rtol=0, atol=1e-6)
    np.testing.assert_array_equal(record.states[::10][-1], coarse.state[0])


def test_a_kill_mid_decision_ends_the_frames_at_the_killing_hit() -> None:
    # dwell 0.55 s, cooldown 0.3 s: hits at 0.55, 1.40 and 2.25 s, the last one kills.
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH),
                   **{"weapon_zone.variants.calibrated.dwell_s": 0.55,
                      "weapon_zone.variants.calibrated.cooldown_s": 0.3})  # fmt: skip
    recorder = RoundRecorder(core)
    steady = np.zeros(1, dtype=np.int64)
    while not core.done[0]:
        recorder.add(core.step(steady, steady), steady, steady)
    record = recorder.record()
    assert core.time_s[0] == pytest.approx(2.25)
    np.testing.assert_allclose(record.times, [*np.arange(23) * 0.1, 2.25], atol=1e-12)
    np.testing.assert_array_equal(record.states[-1], core.state[0])
    assert [(round(e.t, 9), e.kind, e.shooter, e.target) for e in record.events] == [
        (0.55, "hit", 0, 1),
        (1.4, "hit", 0, 1),
        (2.25, "hit", 0, 1),
        (2.25, "kill", 0, 1),
    ]
    blue_health = dict(zip(np.round(record.times, 9).tolist(), record.health[:, 1].tolist(),
                           strict=True))
    assert [blue_health[t] for t in (0.5, 0.6, 1.3, 1.4, 2.2, 2.25)] == [3, 2, 2, 1, 1, 0]
    assert record.health[:, 0].tolist() == [3] * len(record.times)


def test_a_crash_mid_decision_has_no_shooter_and_clips_the_frames() -> None:
    core = core_in(aircraft(0, 0, 533, NORTH, gamma=-0.2), aircraft(3000, 3000, 6000, NORTH))
    recorder = RoundRecorder(core)
    steady = np.zeros(1, dtype=np.int64)
    recorder.add(core.step(steady, steady), steady, steady)
    record = recorder.record()
    end = float(core.time_s[0])
    assert 0.5 < end < 0.6 and record.times[-1] == end
    np.testing.assert_allclose(record.times[:-1], np.arange(6) * 0.1, atol=1e-12)
    [event] = record.events
    assert (event.t, event.kind, event.shooter, event.target) == (end, "crash", -1, 0)


def test_steps_after_the_round_ended_are_ignored_in_a_batched_core() -> None:
    core = core_in(aircraft(0, 0, 533, NORTH, gamma=-0.2), aircraft(3000, 3000, 6000, NORTH),
                   n_rounds=2)
    core.state[1, 0, 2] = 6000.0  # round 1 flies on
    recorder = RoundRecorder(core, index=0)
    steady = np.zeros(2, dtype=np.int64)
    for _ in range(3):
        recorder.add(core.step(steady, steady), steady, steady)
    assert core.done.tolist() == [True, False]
    record = recorder.record()
    assert record.times[-1] == core.time_s[0] and len(record.events) == 1


def test_decision_rate_and_no_actions_keep_one_frame_per_decision() -> None:
    red, blue = aircraft(0, 0, 8000, NORTH, 250.0), aircraft(6000, 6000, 8000, math.pi)
    cores = [core_in(red, blue) for _ in range(3)]
    recorders = [RoundRecorder(cores[0], frame_rate_hz=1), RoundRecorder(cores[1]),
                 RoundRecorder(cores[2], frame_rate_hz=10)]
    for action in PLAN[:4]:
        actions = (np.array([action]), np.array([action]))
        recorders[0].add(cores[0].step(*actions), *actions)
        recorders[1].add(cores[1].step(*actions))  # actions unknown: nothing to re-fly
        recorders[2].add(cores[2].step(*actions), *actions)
    one_hz, unknown, ten_hz = (r.record() for r in recorders)
    assert one_hz.times.tolist() == unknown.times.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0]
    np.testing.assert_array_equal(one_hz.states, unknown.states)
    np.testing.assert_array_equal(ten_hz.states[::10], one_hz.states)


def test_frame_rates_must_split_a_decision_into_whole_steps() -> None:
    assert steps_per_frame(10.0, 0.01, 100) == 10
    assert steps_per_frame(1, 0.01, 100) == 100
    for bad in (3.0, 0.5, 0.0, -10.0, 200.0, math.nan):
        with pytest.raises(ValueError, match="allowed: 1, 2, 4, 5, 10, 20, 25, 50, 100"):
            steps_per_frame(bad, 0.01, 100)


def test_bench_play_acmi_has_10_frames_per_second(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "round.acmi"
    assert main(["play", "--scenario", "fig9a", "--blue", "straight", "--rounds", "1",
                 "--acmi", str(path)]) == 0
    record = round_record_from_acmi(read_acmi(path))
    assert record.times[-1] > 10.0
    steps = np.diff(record.times)
    np.testing.assert_allclose(steps[:-1], 0.1, atol=1e-9)
    assert 0.0 < steps[-1] <= 0.1 + 1e-9
    whole = int(record.times[-1])
    assert np.count_nonzero(record.times < whole) == 10 * whole
    assert main(["play", "--rounds", "1", "--acmi", str(path), "--acmi-rate", "3"]) == 2
    assert "--acmi-rate" in capsys.readouterr().err


def test_a_recorded_round_survives_the_acmi_round_trip(tmp_path: Path) -> None:
    core = core_in(aircraft(0, 0, 5000, NORTH), aircraft(500, 0, 5000, NORTH))
    recorder = RoundRecorder(core)
    pull = np.ones(1, dtype=np.int64)
    while not core.done[0]:
        recorder.add(core.step(pull * 0, pull), pull * 0, pull)
    record = recorder.record()
    back = round_record_from_acmi(read_acmi(write_acmi(tmp_path / "r.acmi", record)))
    np.testing.assert_allclose(back.times, record.times, atol=1e-3)
    np.testing.assert_allclose(back.states[..., :3], record.states[..., :3], atol=0.05)
    np.testing.assert_array_equal(back.health, record.health)
    assert [e[1:] for e in back.events] == [e[1:] for e in record.events]
