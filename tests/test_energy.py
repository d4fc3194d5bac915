"""Lift limit and drag (``aircraft.energy``, docs/reading.md §2) against closed forms, on
the compiled control law and on its plain-Python reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs import dynamics_reference as reference
from envs.aircraft import load_aircraft
from envs.dynamics import DT, G, frame_from_angles
from envs.layout import NX_MAX, NX_MIN, NZ_MAX, STEADY
from envs.maneuvers import fly, frame_controls, isa_density, maneuver_controls

BASE = load_aircraft("default")
ENERGY = BASE.model_copy(update={"energy": BASE.energy.model_copy(update={"enabled": True})})
ON = ENERGY.as_array()
OFF = BASE.as_array()
E = ENERGY.energy


def state(h: float, v: float, gamma: float = 0.0, bank: float = 0.0) -> np.ndarray:
    return np.array([0.0, 0.0, h, v, gamma, 0.0, bank])


def dynamic_pressure(h: float, v: float) -> float:
    return 0.5 * isa_density(h) * v * v


def drag_over_weight(h: float, v: float, nz: float) -> float:
    q = dynamic_pressure(h, v)
    ws = E.wing_loading_n_m2
    return q * E.cd0 / ws + E.induced_drag_k * nz * nz * ws / q


def full_thrust(h: float) -> float:
    return E.thrust_to_weight_max * (isa_density(h) / 1.225) ** E.thrust_lapse


def test_isa_density_at_known_altitudes() -> None:
    assert isa_density(0.0) == pytest.approx(1.225)
    assert isa_density(5000.0) == pytest.approx(0.7364, rel=1e-3)
    assert isa_density(11000.0) == pytest.approx(0.3639, rel=1e-3)
    assert isa_density(15000.0) == pytest.approx(0.19367, rel=1e-3)  # geopotential table


@pytest.mark.parametrize("h, v", [(6000.0, 350.0), (2000.0, 250.0)])
def test_a_hard_pull_bleeds_speed_at_thrust_minus_drag(h: float, v: float) -> None:
    nx, nz, _ = maneuver_controls(NZ_MAX, state(h, v), ON)
    lift = dynamic_pressure(h, v) * E.cl_max / E.wing_loading_n_m2
    assert nz == pytest.approx(min(BASE.nz_max, lift))
    expected = min(full_thrust(h), drag_over_weight(h, v, nz)) - drag_over_weight(h, v, nz)
    assert nx == pytest.approx(expected)
    assert nx < 0.0  # a 9 g turn costs speed
    assert maneuver_controls(NZ_MAX, state(h, v), OFF)[:2] == (0.0, BASE.nz_max)


def test_the_wing_limits_the_pull_below_corner_speed() -> None:
    h, v = 6000.0, 150.0
    nz = maneuver_controls(NZ_MAX, state(h, v), ON)[1]
    assert nz == pytest.approx(dynamic_pressure(h, v) * E.cl_max / E.wing_loading_n_m2)
    assert nz < 3.0
    corner = math.sqrt(2 * BASE.nz_max * E.wing_loading_n_m2 / (isa_density(h) * E.cl_max))
    assert maneuver_controls(NZ_MAX, state(h, corner * 1.01), ON)[1] == BASE.nz_max


def test_throttle_actions_and_trim() -> None:
    h, v = 6000.0, 300.0
    drag_1g = drag_over_weight(h, v, 1.0)
    assert maneuver_controls(STEADY, state(h, v), ON)[0] == pytest.approx(0.0, abs=1e-12)
    assert maneuver_controls(NX_MAX, state(h, v), ON)[0] == pytest.approx(full_thrust(h) - drag_1g)
    brake = (E.thrust_to_weight_idle * (isa_density(h) / 1.225) ** E.thrust_lapse
             - dynamic_pressure(h, v) * E.speed_brake_cd / E.wing_loading_n_m2 - drag_1g)
    assert maneuver_controls(NX_MIN, state(h, v), ON)[0] == pytest.approx(brake)


def test_level_flight_holds_speed_a_sustained_turn_decays_to_where_thrust_meets_drag() -> None:
    cruise = fly(state(6000.0, 300.0), STEADY, 1000, DT, ON)
    assert cruise[3] == pytest.approx(300.0, abs=1e-6)
    turning = fly(state(6000.0, 350.0, bank=1.2), NZ_MAX, 6000, DT, ON)
    assert turning[3] < 300.0


@pytest.mark.parametrize("action", range(7))
def test_frame_law_and_reference_agree_with_the_angle_law(action: int) -> None:
    s = state(4000.0, 280.0, gamma=0.3, bank=0.6)
    frame = np.empty(9)
    frame_from_angles(s[4], s[5], s[6], frame)
    expected = maneuver_controls(action, s, ON, G)
    assert frame_controls(action, s[3], frame, ON, G, s[2]) == pytest.approx(expected)
    assert reference.maneuver_controls(action, tuple(s), list(ON), G) == pytest.approx(expected)
    flown = fly(s, action, 200, DT, ON)
    plain = reference.fly(list(s), action, 200, DT, list(ON))
    assert np.allclose(flown, plain, rtol=0, atol=1e-9)
