"""Expert opponents: valid, reproducible, sensor-limited, sane on constructed geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.aircraft import load_aircraft
from envs.core import DogfightCore
from envs.dynamics import GAMMA, MU, PSI
from envs.experts import EXPERT_NAMES, ExpertOpponent, make_opponent
from envs.experts import tuning as tn
from envs.experts.policies import recovery_altitude
from envs.layout import BLUE, RED


def _state(x: float, y: float, h: float, heading_deg: float, v: float = 300.0,
           gamma_deg: float = 0.0, bank_deg: float = 0.0) -> list[float]:
    return [x, y, h, v, math.radians(gamma_deg), math.radians(heading_deg),
            math.radians(bank_deg)]


class FrozenCore:
    """The two things an expert may read: its own true state and its sensor frame."""

    def __init__(self, own: np.ndarray, sensed: np.ndarray, opponent_true: np.ndarray) -> None:
        self.limits = load_aircraft("default")
        self.state = np.stack([own, opponent_true], axis=1)  # (N, 2, 7), red = own
        self._sensed = sensed

    def sensed(self, side: int) -> np.ndarray:
        assert side == RED
        return self._sensed


def _play(core: DogfightCore, red: object, blue: object, decisions: int) -> np.ndarray:
    actions = []
    for _ in range(decisions):
        a_red, a_blue = red.act(core, RED), blue.act(core, BLUE)
        actions.append(np.stack([a_red, a_blue], axis=1))
        core.step(a_red, a_blue)
    return np.stack(actions)  # (T, N, 2)


@pytest.mark.parametrize("name", EXPERT_NAMES)
def test_actions_are_valid_manoeuvres(name: str) -> None:
    core = DogfightCore("fig9a", n_rounds=6)
    core.reset(seeds=0)
    red, blue = make_opponent(name, 6, seed=0), make_opponent("expert", 6, seed=0, stream=1)
    actions = _play(core, red, blue, 40)
    assert actions.dtype == np.int64
    assert actions.min() >= 0 and actions.max() <= 6


@pytest.mark.parametrize("name", ["expert", "pursuit", "evade", "random"])
def test_same_seed_same_actions(name: str) -> None:
    runs = []
    for _ in range(2):
        core = DogfightCore("fig9c", n_rounds=4)
        core.reset(seeds=7)
        red = make_opponent(name, 4, seed=7)
        red.reset(seeds=7 + np.arange(4))
        runs.append(_play(core, red, make_opponent("pursuit", 4, seed=7, stream=1), 60))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_random_differs_between_seeds_and_sides() -> None:
    core = FrozenCore(np.zeros((64, 7)), np.zeros((64, 7)), np.zeros((64, 7)))
    a = make_opponent("random", 64, seed=0).act(core, RED)
    b = make_opponent("random", 64, seed=1).act(core, RED)
    c = make_opponent("random", 64, seed=0, stream=1).act(core, RED)
    assert not np.array_equal(a, b) and not np.array_equal(a, c)
    counts = np.bincount(np.concatenate([a, b, c]), minlength=7)
    assert counts.min() > 0  # every manoeuvre drawn from 192 draws


def test_batched_round_equals_single_round() -> None:
    """Round 2 of a batch seeded 10.. equals a single round seeded 12."""
    batch = DogfightCore("fig9b", n_rounds=4)
    batch.reset(seeds=10)
    red_b, blue_b = make_opponent("random", 4, 10), make_opponent("expert", 4, 10, stream=1)
    red_b.reset(seeds=10), blue_b.reset(seeds=10)
    single = DogfightCore("fig9b", n_rounds=1)
    single.reset(seeds=[12])
    red_s, blue_s = make_opponent("random", 1, 12), make_opponent("expert", 1, 12, stream=1)
    red_s.reset(seeds=[12]), blue_s.reset(seeds=[12])
    np.testing.assert_array_equal(_play(batch, red_b, blue_b, 50)[:, 2],
                                  _play(single, red_s, blue_s, 50)[:, 0])


@pytest.mark.parametrize("name", ["expert", "pursuit", "evade"])
def test_decision_ignores_opponent_truth_and_bank(name: str) -> None:
    """Only the sensor frame matters: the true opponent state and the frame's bank do not."""
    rng = np.random.default_rng(3)
    n = 32
    own = np.array([_state(0, 0, rng.uniform(2000, 9000), rng.uniform(0, 360),
                           rng.uniform(150, 420), rng.uniform(-40, 40), rng.uniform(-180, 180))
                    for _ in range(n)])
    sensed = np.array([_state(rng.uniform(-4000, 4000), rng.uniform(-4000, 4000),
                              rng.uniform(2000, 9000), rng.uniform(0, 360), 300.0)
                       for _ in range(n)])
    truth = sensed + rng.normal(0, 500, size=sensed.shape)
    base = make_opponent(name, n).act(FrozenCore(own, sensed, truth), RED)
    other_truth = make_opponent(name, n).act(FrozenCore(own, sensed, np.full_like(truth, np.nan)),
                                             RED)
    rebanked = sensed.copy()
    rebanked[:, MU] = rng.uniform(-math.pi, math.pi, size=n)
    other_bank = make_opponent(name, n).act(FrozenCore(own, rebanked, truth), RED)
    np.testing.assert_array_equal(base, other_truth)
    np.testing.assert_array_equal(base, other_bank)
    # ...while a different sensor frame does change some decisions
    moved = sensed.copy()
    moved[:, 1] = -moved[:, 1]
    assert not np.array_equal(base, make_opponent(name, n).act(FrozenCore(own, moved, truth), RED))


def test_core_truth_behind_the_last_frame_is_invisible() -> None:
    """In the real core: rewriting blue's true state (bank included) keeps red's decision."""
    core = DogfightCore("fig9a", n_rounds=8)
    core.reset(seeds=3)
    pursuit, expert = make_opponent("pursuit", 8, stream=1), make_opponent("expert", 8)
    for _ in range(5):
        core.step(expert.act(core, RED), pursuit.act(core, BLUE))
    modes = expert.modes.copy()
    before = expert.act(core, RED)
    core.state[:, BLUE, MU] += 1.0
    core.state[:, BLUE, :3] += 700.0
    expert.modes[:] = modes
    np.testing.assert_array_equal(expert.act(core, RED), before)


@pytest.mark.parametrize(
    ("own", "other", "mode"),
    [
        (_state(0, 0, 6000, 0), _state(1500, 100, 6000, 0), tn.OFFENSIVE),  # target ahead
        (_state(0, 0, 6000, 0), _state(-1200, 0, 6000, 0), tn.DEFENSIVE),  # nose-on threat behind
        # a climbing threat 1.3 km behind and below, nose on: defensive, unless fast enough
        # for a specific-energy surplus beyond the margin
        (_state(0, 0, 6600, 0), _state(-1200, 0, 6000, 0, gamma_deg=26.57), tn.DEFENSIVE),
        (_state(0, 0, 6600, 0, v=420), _state(-1200, 0, 6000, 0, gamma_deg=26.57), tn.NEUTRAL),
        (_state(0, 0, 6000, 0), _state(0, 6000, 6000, 180), tn.NEUTRAL),  # abeam, far
    ],
)
def test_expert_state_machine_transitions(own: list[float], other: list[float],
                                          mode: int) -> None:
    opponent = ExpertOpponent("expert", 1)
    core = FrozenCore(np.array([own]), np.array([other]), np.array([other]))
    opponent.act(core, RED)
    assert tn.MODE_NAMES[opponent.modes[0]] == tn.MODE_NAMES[mode]


def _fly_constructed(name: str, red: list[float], blue: list[float], decisions: int,
                     blue_policy: str = "straight") -> np.ndarray:
    core = DogfightCore("fig9c", n_rounds=1)
    core.reset(seeds=[0])
    core.set_state(np.array([red, blue]))
    player = make_opponent(name, 1)
    other = make_opponent(blue_policy, 1, stream=1)
    states = [core.state[0, RED].copy()]
    for _ in range(decisions):
        core.step(player.act(core, RED), other.act(core, BLUE))
        states.append(core.state[0, RED].copy())
    return np.array(states)


def _heading_change_deg(states: np.ndarray) -> float:
    return math.degrees(math.atan2(math.sin(states[-1, PSI] - states[0, PSI]),
                                   math.cos(states[-1, PSI] - states[0, PSI])))


@pytest.mark.parametrize("name", ["pursuit", "expert"])
def test_pursuer_turns_toward_target_on_its_right(name: str) -> None:
    # flying north, target 3 km due east at the same altitude, flying east
    states = _fly_constructed(name, _state(0, 0, 6000, 0), _state(0, 3000, 6000, 90), 6)
    assert states[1, MU] > 0.0  # first decision rolls right
    assert _heading_change_deg(states) > 20.0


def test_evader_breaks_away_from_the_threat_nose() -> None:
    # flying north; the threat 1.5 km behind, aiming just left of us: break right
    threat = _state(-1500, -100, 6000, math.degrees(math.atan2(-200 + 100, 1500)))
    states = _fly_constructed("evade", _state(0, 0, 6000, 0), threat, 6, blue_policy="straight")
    assert _heading_change_deg(states) > 10.0
    # mirrored: the threat aims just right of us: break left
    threat = _state(-1500, 100, 6000, math.degrees(math.atan2(200 - 100, 1500)))
    states = _fly_constructed("evade", _state(0, 0, 6000, 0), threat, 6, blue_policy="straight")
    assert _heading_change_deg(states) < -10.0


@pytest.mark.parametrize("name", ["expert", "pursuit", "evade"])
@pytest.mark.parametrize("bank_deg", [0.0, 170.0])
def test_floor_recovery_pulls_up_when_low_and_descending(name: str, bank_deg: float) -> None:
    # 1.6 km above a 500 m deck, diving 30 deg (upright or nearly inverted); target far above
    own = _state(0, 0, 2100, 0, v=300, gamma_deg=-30, bank_deg=bank_deg)
    states = _fly_constructed(name, own, _state(4000, 0, 8000, 0), 12)
    assert states[:, 2].min() > 500.0
    assert states[-1, GAMMA] > 0.0
    if bank_deg == 0.0:
        assert states[1, GAMMA] > states[0, GAMMA]  # upright: pulls at once


def test_expert_enters_floor_mode_low_and_descending() -> None:
    own = np.array([_state(0, 0, 1500, 0, v=350, gamma_deg=-25)])
    sensed = np.array([_state(3000, 0, 1500, 0)])
    opponent = ExpertOpponent("expert", 1)
    assert opponent.act(FrozenCore(own, sensed, sensed), RED)[0] == 1  # pull
    assert opponent.modes[0] == tn.FLOOR


def test_recovery_altitude_closed_forms() -> None:
    limits = load_aircraft("default").as_array()  # 9 g, 45 deg/s
    climbing = np.array(_state(0, 0, 3000, 0, v=300, gamma_deg=10))
    assert recovery_altitude(climbing, limits, 1.0) == 3000.0
    diving = np.array(_state(0, 0, 3000, 0, v=300, gamma_deg=-30, bank_deg=90))
    radius = 300.0**2 / (9.80665 * 8.0)
    expected = 3000.0 - 300.0 * 0.5 * (1.0 + 2.0) - radius * (1.0 - math.cos(math.radians(30)))
    assert recovery_altitude(diving, limits, 1.0) == pytest.approx(expected)


def test_expert_beats_straight_from_fig9c() -> None:
    core = DogfightCore("fig9c", n_rounds=20)
    core.reset(seeds=0)
    red, blue = make_opponent("expert", 20), make_opponent("straight", 20, stream=1)
    while not core.done.all():
        core.step(red.act(core, RED), blue.act(core, BLUE))
    assert np.sum(core.outcome == 1) >= 15
    assert np.sum(core.outcome == 2) == 0


def test_callable_opponent_gets_observation() -> None:
    seen = []

    def policy(obs: np.ndarray) -> int:
        seen.append(obs.copy())
        return 3

    core = DogfightCore("fig9c", n_rounds=2)
    opponent = make_opponent(policy, 2)
    np.testing.assert_array_equal(opponent.act(core, BLUE), [3, 3])
    np.testing.assert_array_equal(np.stack(seen), core.observation(BLUE))
    with pytest.raises(ValueError, match=r"returned action 9; allowed: 0\.\.6"):
        make_opponent(lambda obs: 9, 2).act(core, BLUE)


def test_bad_arguments_name_the_allowed_values() -> None:
    with pytest.raises(ValueError, match="allowed: expert, pursuit, evade, straight, random"):
        make_opponent("ace", 1)
    with pytest.raises(ValueError, match="one per round"):
        make_opponent("random", 3).reset(seeds=[1, 2])
    with pytest.raises(TypeError):
        make_opponent(42, 1)  # type: ignore[arg-type]
