"""The 7 manoeuvres (docs/reading.md §3) and the aircraft limits they saturate (§2)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from envs import dynamics_reference as reference
from envs.aircraft import (
    LIM_HARD_DECK,
    LIM_NX_MAX,
    LIM_NX_MIN,
    LIM_NZ_MAX,
    LIM_NZ_MIN,
    LIM_P_MAX,
    LIM_V_MAX,
    LIM_V_MIN,
    N_LIMITS,
    AircraftConfigError,
    available_aircraft,
    load_aircraft,
)
from envs.dynamics import DT, GAMMA, MU, PSI, G, H, V, X, Y, wrap_angle
from envs.maneuvers import (
    MANEUVER_NAMES,
    N_MANEUVERS,
    NX_MAX,
    NX_MIN,
    NZ_MAX,
    NZ_MIN,
    ROLL_LEFT,
    ROLL_RIGHT,
    STEADY,
    bank_hold_rate,
    fly,
    maneuver_controls,
    maneuver_step,
    trim_controls,
)

LIMITS = load_aircraft("default")
LIM = LIMITS.as_array()
LITERAL = LIMITS.model_copy(update={"bank_hold": False}).as_array()  # p = 0 trim, literally


def state_at(v: float = 350.0, gamma: float = 0.0, psi: float = 0.0, mu: float = 0.0):
    """An aircraft at 6 km over the origin."""
    return np.array([0.0, 0.0, 6000.0, v, gamma, psi, mu])


def test_default_limits_and_array_layout():
    assert "default" in available_aircraft()
    assert (LIMITS.nz_min, LIMITS.nz_max, LIMITS.nx_min, LIMITS.nx_max) == (-3.0, 9.0, -1.0, 1.5)
    assert LIM.shape == (N_LIMITS,) and LIM.dtype == np.float64
    assert LIM[LIM_P_MAX] == pytest.approx(math.radians(LIMITS.roll_rate_max_deg_s))
    assert (LIM[LIM_V_MIN], LIM[LIM_V_MAX], LIM[LIM_HARD_DECK]) == (80.0, 450.0, 500.0)
    assert set(LIMITS.sources) <= set(type(LIMITS).model_fields)


def test_bad_aircraft_config_errors_name_file_field_and_allowed(tmp_path: Path):
    good = LIMITS.model_dump()
    cases = {
        "typo.yaml": ({**good, "nzmax": 9.0},
                      "field 'nzmax': unknown field; allowed here: bank_hold, energy, hard_deck_m"),
        "missing.yaml": ({k: v for k, v in good.items() if k != "v_max"},
                         "field 'v_max': required field is missing"),
        "range.yaml": ({**good, "v_min": 500.0}, "v_min (500.0) must be below v_max"),
        "type.yaml": ({**good, "nz_max": "lots"}, "field 'nz_max'"),
        "sign.yaml": ({**good, "nz_min": 2.0}, "field 'nz_min'"),
    }
    for filename, (data, message) in cases.items():
        path = tmp_path / filename
        path.write_text(yaml.safe_dump(data))
        with pytest.raises(AircraftConfigError) as info:
            load_aircraft(path)
        assert filename in str(info.value) and message in str(info.value)
    (tmp_path / "broken.yaml").write_text("nx_min: [1,\n")
    with pytest.raises(AircraftConfigError, match="broken.yaml: not valid YAML"):
        load_aircraft(tmp_path / "broken.yaml")
    with pytest.raises(AircraftConfigError, match="available: .*default"):
        load_aircraft("no_such_aircraft")


def test_names_cover_the_action_space():
    assert len(MANEUVER_NAMES) == N_MANEUVERS == 7  # the paper's Fig. 4
    assert tuple(range(7)) == (STEADY, NZ_MAX, NZ_MIN, NX_MAX, NX_MIN, ROLL_RIGHT, ROLL_LEFT)


def test_each_action_drives_only_its_channel():
    rng = np.random.default_rng(0)
    for _ in range(50):
        state = state_at(rng.uniform(80, 450), rng.uniform(-1.4, 1.4), 0.0, rng.uniform(-3, 3))
        trim_nx, trim_nz = trim_controls(state, LIM)
        for action in range(N_MANEUVERS):  # bank hold only adds to the roll channel
            with_hold = maneuver_controls(action, state, LIM)
            nx, nz, p = maneuver_controls(action, state, LITERAL)
            assert with_hold[:2] == (nx, nz)
            hold = bank_hold_rate(state, nz, G)
            assert with_hold[2] == pytest.approx(np.clip(p + hold, -LIM[LIM_P_MAX], LIM[LIM_P_MAX]))
        expected = {
            STEADY: (trim_nx, trim_nz, 0.0),
            NZ_MAX: (trim_nx, LIM[LIM_NZ_MAX], 0.0),
            NZ_MIN: (trim_nx, LIM[LIM_NZ_MIN], 0.0),
            NX_MAX: (LIM[LIM_NX_MAX], trim_nz, 0.0),
            NX_MIN: (LIM[LIM_NX_MIN], trim_nz, 0.0),
            ROLL_RIGHT: (trim_nx, trim_nz, LIM[LIM_P_MAX]),
            ROLL_LEFT: (trim_nx, trim_nz, -LIM[LIM_P_MAX]),
        }
        for action, controls in expected.items():
            assert maneuver_controls(action, state, LITERAL) == controls
            assert reference.maneuver_controls(action, tuple(state), LITERAL) == controls


def test_trim_values_and_their_clipping():
    nx, nz = trim_controls(state_at(gamma=0.3, mu=0.5), LIM)
    assert nx == pytest.approx(math.sin(0.3)) and nz == pytest.approx(math.cos(0.3) / math.cos(0.5))
    assert trim_controls(state_at(mu=math.pi), LIM)[1] == pytest.approx(-1.0)  # inverted: -1 g
    assert trim_controls(state_at(mu=math.pi / 2), LIM)[1] == LIM[LIM_NZ_MAX]  # knife edge
    assert trim_controls(state_at(mu=math.radians(89.0)), LIM)[1] == LIM[LIM_NZ_MAX]
    assert trim_controls(state_at(mu=math.radians(91.0)), LIM)[1] == LIM[LIM_NZ_MIN]


def test_steady_flight_holds_speed_and_flight_path_in_a_climbing_turn():
    """Action 0 from a 10 deg climb banked 30 deg: a steady helix, turn rate g tan(mu) / v."""
    gamma, mu, v = math.radians(10.0), math.radians(30.0), 300.0
    after = fly(state_at(v, gamma, 0.0, mu), STEADY, 1000, DT, LIM)
    t = 1000 * DT
    assert after[V] == v
    assert after[GAMMA] == pytest.approx(gamma, abs=1e-9)
    assert after[MU] == pytest.approx(mu, abs=1e-9)
    assert after[H] == pytest.approx(6000.0 + v * math.sin(gamma) * t, rel=1e-9)
    assert after[PSI] == pytest.approx(wrap_angle(G * math.tan(mu) / v * t), abs=1e-9)


def test_literal_zero_roll_rate_overbanks_in_a_climbing_turn():
    """Without bank hold, p = 0 about the velocity vector: mu' = g n_z sin(mu) tan(gamma) / v."""
    gamma, mu, v = math.radians(10.0), math.radians(30.0), 300.0
    start = state_at(v, gamma, 0.0, mu)
    after = fly(start, STEADY, 10, DT, LITERAL)
    nz = math.cos(gamma) / math.cos(mu)
    rate = G * nz * math.sin(mu) * math.tan(gamma) / v
    assert (after[MU] - mu) / (10 * DT) == pytest.approx(rate, rel=1e-2)
    descending = fly(state_at(v, -gamma, 0.0, mu), STEADY, 10, DT, LITERAL)
    assert descending[MU] < mu  # diving turns shallow the bank


def test_inverted_steady_flight_holds_altitude():
    after = fly(state_at(mu=-math.pi), STEADY, 500, DT, LIM)
    assert after[H] == pytest.approx(6000.0, abs=1e-6)
    assert abs(wrap_angle(after[MU] - math.pi)) < 1e-9


def test_nz_max_loop_closes_on_the_constant_speed_closed_forms():
    """Action 1 from level: speed held, pitch rate g (n - cos theta) / v round the loop.

    Closed forms: period 2 pi v / (g sqrt(n^2 - 1)), top height (v^2/g) ln((n+1)/(n-1)),
    forward drift (2 pi v^2 / g) (n / sqrt(n^2 - 1) - 1), back level on the start heading.
    """
    v, n = 350.0, LIM[LIM_NZ_MAX]
    state = state_at(v)
    top, passed_vertical, gammas, times = 0.0, False, [0.0], [0.0]
    for k in range(1, 3000):
        maneuver_step(state, NZ_MAX, LIM, DT, G)
        top = max(top, state[H])
        passed_vertical |= abs(state[PSI]) > 3.0  # re-expressed over the top
        assert state[V] == v
        if gammas[-1] < 0.0 <= state[GAMMA] and k > 100:
            break
        gammas.append(state[GAMMA])
        times.append(k * DT)
    fraction = -gammas[-1] / (state[GAMMA] - gammas[-1])
    period = times[-1] + fraction * DT
    assert passed_vertical
    assert period == pytest.approx(2 * math.pi * v / (G * math.sqrt(n * n - 1)), rel=1e-6)
    assert top - 6000.0 == pytest.approx(v * v / G * math.log((n + 1) / (n - 1)), rel=1e-3)
    drift = 2 * math.pi * v * v / G * (n / math.sqrt(n * n - 1) - 1)
    assert state[X] == pytest.approx(drift, abs=v * DT)
    assert state[H] == pytest.approx(6000.0, abs=2.0)
    assert abs(state[PSI]) < 1e-9 and abs(state[MU]) < 1e-9 and abs(state[Y]) < 1e-6


def test_nz_min_pushes_over():
    after = fly(state_at(), NZ_MIN, 10, DT, LIM)
    assert after[GAMMA] == pytest.approx(G * (LIM[LIM_NZ_MIN] - 1.0) / 350.0 * 0.1, rel=0.01)
    assert after[V] == 350.0


def test_nx_channels_accelerate_and_decelerate_to_the_speed_limits():
    one_second = fly(state_at(300.0), NX_MAX, 100, DT, LIM)
    assert one_second[V] == pytest.approx(300.0 + G * LIM[LIM_NX_MAX], rel=1e-9)
    assert one_second[GAMMA] == pytest.approx(0.0, abs=1e-12)
    assert fly(state_at(300.0), NX_MAX, 5000, DT, LIM)[V] == LIM[LIM_V_MAX]
    assert fly(state_at(300.0), NX_MIN, 100, DT, LIM)[V] == pytest.approx(300.0 - G, rel=1e-9)
    assert fly(state_at(300.0), NX_MIN, 5000, DT, LIM)[V] == LIM[LIM_V_MIN]


def test_roll_action_rate_holds_in_a_climb():
    """With bank hold the bank moves at the commanded rate whatever the flight path."""
    state = state_at(300.0, math.radians(30.0), 0.0, math.radians(20.0))
    after = fly(state, ROLL_RIGHT, 20, DT, LIM)
    assert (after[MU] - state[MU]) / (20 * DT) == pytest.approx(LIM[LIM_P_MAX], rel=1e-3)


@pytest.mark.parametrize(("action", "sign"), [(ROLL_RIGHT, 1.0), (ROLL_LEFT, -1.0)])
def test_roll_actions_step_the_bank_by_the_max_rate(action: int, sign: float):
    """One decision (1 s) of a roll action banks by roll_rate_max; the turn follows the bank."""
    rolled = fly(state_at(), action, 100, DT, LIM)
    assert rolled[MU] == pytest.approx(sign * LIM[LIM_P_MAX] * 1.0, abs=1e-5)
    assert rolled[H] == pytest.approx(6000.0, abs=0.1)  # trimmed n_z holds the flight path
    turned = fly(rolled, STEADY, 500, DT, LIM)
    assert np.sign(turned[PSI]) == sign and np.sign(turned[Y]) == sign


def test_rolling_through_inverted_wraps_the_bank():
    state = state_at()
    banks = []
    for _ in range(8):
        state = fly(state, ROLL_RIGHT, 100, DT, LIM)
        banks.append(state[MU])
    assert all(-math.pi <= b < math.pi for b in banks)
    assert min(banks) < -2.0 and max(banks) > 2.0  # went past 180 deg


def test_fly_is_pure_and_matches_the_reference():
    rng = np.random.default_rng(4)
    for _ in range(3):
        start = state_at(
            rng.uniform(100, 400), rng.uniform(-1, 1), rng.uniform(-3, 3), rng.uniform(-3, 3)
        )
        copy = start.copy()
        fast, slow = start, list(start)
        for action in rng.integers(0, N_MANEUVERS, 40):
            fast = fly(fast, int(action), 100, DT, LIM)
            slow = reference.fly(slow, int(action), 100, DT, LIM)
        np.testing.assert_array_equal(start, copy)
        np.testing.assert_allclose(fast, slow, rtol=0.0, atol=1e-9)


def test_invalid_action_is_rejected():
    with pytest.raises(ValueError, match="0..6"):
        maneuver_controls(7, state_at(), LIM)
    with pytest.raises(ValueError, match="0..6"):
        reference.maneuver_controls(-1, tuple(state_at()), LIM)


def test_limits_other_than_default_are_used(tmp_path: Path):
    """A faster roll gives a bigger bank step: the kernels read the limits they are given."""
    data = {**LIMITS.model_dump(), "name": "fast_roll", "roll_rate_max_deg_s": 90.0}
    (tmp_path / "fast.yaml").write_text(yaml.safe_dump(data))
    fast = load_aircraft(tmp_path / "fast.yaml").as_array()
    assert fly(state_at(), ROLL_RIGHT, 100, DT, fast)[MU] == pytest.approx(math.pi / 2, abs=1e-4)
    assert LIM[LIM_NX_MIN] == -1.0  # default untouched
