"""The point-mass model against closed forms, through the vertical, and against its oracle."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from scipy.linalg import expm

from envs import dynamics_reference as reference
from envs.dynamics import (
    DT,
    GAMMA,
    MU,
    PSI,
    STATE_SIZE,
    G,
    H,
    V,
    X,
    Y,
    euler_step,
    euler_step_limited,
    propagate,
    propagate_batch,
    wrap_angle,
)


def level_state(v: float = 300.0, psi: float = 0.0, mu: float = 0.0, h: float = 6000.0):
    """Wings-level (unless ``mu``), horizontal flight at the origin."""
    return np.array([0.0, 0.0, h, v, 0.0, psi, mu])


def velocity_direction(state: np.ndarray) -> np.ndarray:
    """Unit velocity in north-east-up axes."""
    cg = math.cos(state[GAMMA])
    return np.array([cg * math.cos(state[PSI]), cg * math.sin(state[PSI]), math.sin(state[GAMMA])])


def lift_direction(state: np.ndarray) -> np.ndarray:
    """Unit lift vector (the aircraft's 'up', tilted by the bank) in north-east-up axes."""
    gamma, psi, mu = state[GAMMA], state[PSI], state[MU]
    up_in_plane = np.array(
        [-math.sin(gamma) * math.cos(psi), -math.sin(gamma) * math.sin(psi), math.cos(gamma)]
    )
    right = np.array([-math.sin(psi), math.cos(psi), 0.0])
    return math.cos(mu) * up_in_plane + math.sin(mu) * right


def specific_energy(state: np.ndarray) -> float:
    """Energy height h + v^2 / (2 g), m."""
    return state[H] + state[V] ** 2 / (2.0 * G)


def _skew(w: Sequence[float]) -> np.ndarray:
    """Cross-product matrix [w]x."""
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def frame(state: np.ndarray) -> np.ndarray:
    """Velocity frame (columns: forward, right wing, belly) in north-east-down axes."""
    gamma, psi, mu = state[GAMMA], state[PSI], state[MU]
    yaw = np.array(
        [[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]
    )
    pitch = np.array(
        [[math.cos(gamma), 0, math.sin(gamma)], [0, 1, 0], [-math.sin(gamma), 0, math.cos(gamma)]]
    )
    roll = np.array([[1, 0, 0], [0, math.cos(mu), -math.sin(mu)], [0, math.sin(mu), math.cos(mu)]])
    return yaw @ pitch @ roll


def test_straight_level_flight_is_uniform_motion():
    psi0 = math.radians(30.0)
    state = propagate(level_state(v=250.0, psi=psi0), [0.0, 1.0, 0.0], 1000)
    t = 1000 * DT
    np.testing.assert_allclose(state[X], 250.0 * t * math.cos(psi0), rtol=1e-12)
    np.testing.assert_allclose(state[Y], 250.0 * t * math.sin(psi0), rtol=1e-12)
    np.testing.assert_allclose(state[H:], [6000.0, 250.0, 0.0, psi0, 0.0], atol=1e-12)


def test_steady_level_turn_rate_and_polygon_closure():
    """Bank acos(1/n) at n_z = n: turn rate g sqrt(n^2 - 1) / v, altitude and bank held.

    With forward-Euler positions the track is a regular polygon, so a turn of exactly
    ``steps`` steps returns to its start and half of it spans v dt / sin(w dt / 2).
    """
    n, steps = 3.0, 2000
    omega = 2.0 * math.pi / (steps * DT)
    v = G * math.sqrt(n * n - 1.0) / omega
    start = level_state(v=v, mu=math.acos(1.0 / n))
    controls = [0.0, n, 0.0]
    half = propagate(start, controls, steps // 2)
    full = propagate(start, controls, steps)
    quarter = propagate(start, controls, steps // 4)
    assert quarter[PSI] == pytest.approx(math.pi / 2.0, abs=1e-9)
    assert abs(wrap_angle(half[PSI] - math.pi)) < 1e-9
    chord = v * DT / math.sin(omega * DT / 2.0)
    assert math.hypot(half[X], half[Y]) == pytest.approx(chord, rel=1e-9)
    assert half[Y] > 0.0  # a right bank turns right (east from north)
    np.testing.assert_allclose(full[[X, Y]], [0.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(
        full[[H, V, GAMMA, MU]], [6000.0, v, 0.0, math.acos(1.0 / n)], atol=1e-9
    )


def test_energy_step_identity_and_zoom_climb():
    """d/dt (h + v^2/2g) = v n_x; one Euler step adds exactly g (n_x - sin gamma)^2 dt^2 / 2."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        state = np.array(
            [
                0.0,
                0.0,
                5000.0,
                rng.uniform(100, 400),
                *rng.uniform(-1.5, 1.5, 1),
                *rng.uniform(-math.pi, math.pi, 2),
            ]
        )
        nx, nz, p = rng.uniform(-1, 1.5), rng.uniform(-3, 9), rng.uniform(-1, 1)
        after = propagate(state, [nx, nz, p], 1)
        expected = state[V] * nx * DT + G * (nx - math.sin(state[GAMMA])) ** 2 * DT**2 / 2.0
        assert specific_energy(after) - specific_energy(state) == pytest.approx(
            expected, rel=1e-6, abs=1e-9
        )
    # Zoom climb, thrust balancing drag (n_x = 0): energy height held to Euler accuracy.
    start = level_state(v=400.0)
    climb = propagate(start, [0.0, 4.0, 0.0], 1500)
    assert climb[H] > start[H] + 2500.0 and climb[V] < 330.0
    drift = specific_energy(climb) - specific_energy(start)
    assert 0.0 <= drift <= 1500 * G * DT**2 / 2.0


def test_roll_rate_integrates_bank_and_wraps():
    """Without gravity or lift, roll is the only rotation: mu advances p dt a step, wrapped."""
    state = level_state(mu=0.3)
    for k in range(1, 1001):
        euler_step(state, 0.0, 0.0, 1.0, DT, 0.0)
        assert -math.pi <= state[MU] < math.pi
        if k % 100 == 0:
            assert state[MU] == pytest.approx(wrap_angle(0.3 + k * DT * 1.0), abs=1e-9)
    np.testing.assert_allclose(state[[H, V, GAMMA, PSI]], [6000.0, 300.0, 0.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("angle", [-7.0, -math.pi, -1.0, 0.0, 1.0, math.pi, 3.5, 100.0])
def test_wrap_angle_range_and_equivalence(angle: float):
    wrapped = wrap_angle(angle)
    assert -math.pi <= wrapped < math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-12)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-12)


def test_loop_passes_vertical_without_clipping_and_comes_back_round():
    """Pull 9 g from level with n_x = 0: over the top and back to level flight, heading north."""
    state = level_state(v=350.0)
    max_gamma, saw_inverted, steps = 0.0, False, 0
    previous_gamma = 0.0
    while True:
        previous = state.copy()
        euler_step(state, 0.0, 9.0, 0.0, DT, G)
        steps += 1
        max_gamma = max(max_gamma, state[GAMMA])
        saw_inverted |= abs(state[PSI]) > 3.0 and abs(state[MU]) > 3.0
        # Physical continuity through the re-expression of the attitude.
        assert np.linalg.norm(velocity_direction(state) - velocity_direction(previous)) < 0.01
        assert np.linalg.norm(lift_direction(state) - lift_direction(previous)) < 0.01
        if previous_gamma < 0.0 <= state[GAMMA] and steps > 100:
            break
        previous_gamma = state[GAMMA]
        assert steps < 10_000
    assert max_gamma > math.pi / 2.0 - 0.01
    assert saw_inverted
    assert abs(state[PSI]) < 1e-9 and abs(state[MU]) < 1e-9
    assert abs(state[Y]) < 1e-6
    assert state[V] == pytest.approx(350.0, abs=0.5)
    assert state[H] == pytest.approx(6000.0, abs=5.0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_exactly_vertical_roll_keeps_heading(sign: float):
    """At gamma = ±90 deg heading and bank are one angle: a roll goes into the bank."""
    state = np.array([0.0, 0.0, 6000.0, 300.0, sign * math.pi / 2.0, 0.4, 0.1])
    after = propagate(state, [0.0, 0.0, 1.0], 10, g=0.0)
    assert after[PSI] == pytest.approx(0.4, abs=1e-12)
    assert after[MU] == pytest.approx(0.2, abs=1e-9)
    assert after[GAMMA] == pytest.approx(sign * math.pi / 2.0, abs=1e-12)
    assert after[H] == pytest.approx(6000.0 + sign * 300.0 * 10 * DT, abs=1e-9)
    np.testing.assert_allclose(
        frame(after), frame(state) @ expm(_skew([0.1, 0.0, 0.0])), atol=1e-12
    )


@pytest.mark.parametrize("past", [1e-6, 1e-8])
def test_step_landing_just_past_the_vertical_is_re_expressed(past: float):
    """A pitch step ending ``past`` rad beyond the vertical: heading and bank flip by pi."""
    before, v = 1e-3, 300.0
    gamma = math.pi / 2.0 - before
    nz = (before + past) / DT * v / G + math.cos(gamma)  # q dt = before + past
    after = propagate(np.array([0.0, 0.0, 6000.0, v, gamma, 0.7, 0.0]), [0.0, nz, 0.0], 1)
    assert after[GAMMA] == pytest.approx(math.pi / 2.0 - past, abs=1e-12)
    assert abs(wrap_angle(after[PSI] - 0.7 - math.pi)) < 1e-6
    assert abs(wrap_angle(after[MU] - math.pi)) < 1e-6
    expected = frame(np.array([0, 0, 0, v, gamma, 0.7, 0.0])) @ expm(_skew([0.0, before + past, 0]))
    np.testing.assert_allclose(frame(after), expected, atol=1e-12)


def test_near_vertical_heading_singularity_stays_finite():
    """psi' = g n_z sin(mu) / (v cos gamma) is unbounded near vertical; the step is not."""
    for gamma in [math.pi / 2.0 - 1e-7, math.pi / 2.0, -math.pi / 2.0 + 1e-12]:
        state = np.array([0.0, 0.0, 6000.0, 200.0, gamma, 1.0, 0.7])
        before = state.copy()
        euler_step(state, 0.0, 9.0, 0.5, DT, G)
        assert np.all(np.isfinite(state))
        turn = np.linalg.norm(velocity_direction(state) - velocity_direction(before))
        assert turn < 9.0 * G / 200.0 * DT * 1.01


def test_attitude_step_is_the_exact_frame_rotation_even_at_the_vertical():
    """One step rotates the velocity frame by expm([w]x dt), w = (p, q, r) of the module doc."""
    rng = np.random.default_rng(5)
    offsets = [0.3, 1e-2, 1e-4, 1e-6, 1e-8, 0.0]
    for k in range(60):
        sign = 1.0 if k % 2 else -1.0
        gamma = sign * (math.pi / 2 - offsets[k % len(offsets)]) if k < 36 else rng.uniform(-1, 1)
        state = np.array(
            [
                0.0,
                0.0,
                6000.0,
                rng.uniform(80, 450),
                gamma,
                rng.uniform(-math.pi, math.pi),
                rng.uniform(-math.pi, math.pi),
            ]
        )
        nz, p = rng.uniform(-3, 9), rng.uniform(-1, 1)
        cg, v = math.cos(gamma), state[V]
        w = np.array([p, G * (nz - cg * math.cos(state[MU])) / v, G * cg * math.sin(state[MU]) / v])
        expected = frame(state) @ expm(_skew(w * DT))
        after = propagate(state, [0.0, nz, p], 1)
        np.testing.assert_allclose(frame(after)[:, [0, 2]], expected[:, [0, 2]], atol=1e-12)
        assert -math.pi / 2 <= after[GAMMA] <= math.pi / 2


def test_speed_limits_saturate():
    fast = propagate(level_state(v=440.0), [1.5, 1.0, 0.0], 200, speed_range=(80.0, 450.0))
    slow = propagate(level_state(v=90.0), [-1.0, 1.0, 0.0], 200, speed_range=(80.0, 450.0))
    assert fast[V] == 450.0 and slow[V] == 80.0
    state = level_state(v=449.99)
    euler_step_limited(state, 1.5, 1.0, 0.0, DT, G, 80.0, 450.0)
    assert state[V] == 450.0
    unlimited = propagate(level_state(v=440.0), [1.5, 1.0, 0.0], 200)
    assert unlimited[V] == pytest.approx(440.0 + 1.5 * G * 2.0, rel=1e-12)


def test_propagate_is_pure_and_checks_shapes():
    start = level_state()
    copy = start.copy()
    out = propagate(start, np.array([0.5, 2.0, 0.1]), 50)
    np.testing.assert_array_equal(start, copy)
    assert out is not start and out.shape == (STATE_SIZE,)
    with pytest.raises(ValueError, match="shape"):
        propagate(start[:6], [0.0, 1.0, 0.0], 1)
    with pytest.raises(ValueError, match="steps"):
        propagate(start, [0.0, 1.0, 0.0], -1)
    with pytest.raises(ValueError, match="speed_range"):
        propagate(start, [0.0, 1.0, 0.0], 1, speed_range=(400.0, 100.0))


def test_propagate_batch_equals_rows():
    rng = np.random.default_rng(2)
    states = np.column_stack(
        [rng.normal(0, 1000, (5, 3)), rng.uniform(100, 400, 5), rng.uniform(-1, 1, (5, 3))]
    )
    controls = np.column_stack(
        [rng.uniform(-1, 1.5, 5), rng.uniform(-3, 9, 5), rng.uniform(-1, 1, 5)]
    )
    before = states.copy()
    batched = propagate_batch(states, controls, 300, speed_range=(80.0, 450.0))
    np.testing.assert_array_equal(states, before)
    for i in range(5):
        np.testing.assert_array_equal(
            batched[i], propagate(states[i], controls[i], 300, speed_range=(80.0, 450.0))
        )
    shared = propagate_batch(states, controls[0], 10)
    np.testing.assert_array_equal(shared[3], propagate(states[3], controls[0], 10))
    with pytest.raises(ValueError, match="controls"):
        propagate_batch(states, controls[:2], 10)


def random_state(rng: np.random.Generator) -> np.ndarray:
    """A state anywhere in the envelope, including steep and inverted attitudes."""
    return np.array(
        [
            *rng.normal(0.0, 2000.0, 2),
            rng.uniform(1000, 9000),
            rng.uniform(80, 450),
            rng.uniform(-math.pi / 2, math.pi / 2),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-math.pi, math.pi),
        ]
    )


def test_kernel_matches_plain_python_reference():
    """Thousands of steps, through the vertical and inverted: kernel == oracle to 1e-9."""
    rng = np.random.default_rng(3)
    for trial in range(12):
        state = random_state(rng)
        if trial < 4:  # pull through the vertical
            controls = [rng.uniform(-1, 1.5), 9.0, rng.uniform(-0.8, 0.8)]
        else:
            controls = [rng.uniform(-1, 1.5), rng.uniform(-3, 9), rng.uniform(-0.8, 0.8)]
        fast = propagate(state, controls, 2000, speed_range=(80.0, 450.0))
        slow = reference.propagate(state, controls, 2000, speed_range=(80.0, 450.0))
        np.testing.assert_allclose(fast, slow, rtol=0.0, atol=1e-9)
    # In-place steps with changing controls, the list form of the reference.
    state = random_state(rng)
    mirror = list(state)
    for _ in range(3000):
        nx, nz, p = rng.uniform(-1, 1.5), rng.uniform(-3, 9), rng.uniform(-1, 1)
        euler_step_limited(state, nx, nz, p, DT, G, 80.0, 450.0)
        reference.euler_step_limited(mirror, nx, nz, p, DT, G, 80.0, 450.0)
    np.testing.assert_allclose(state, mirror, rtol=0.0, atol=1e-9)


def test_seeded_runs_are_reproducible():
    rng_a, rng_b = np.random.default_rng(7), np.random.default_rng(7)
    a = propagate(random_state(rng_a), [0.3, 5.0, 0.4], 500)
    b = propagate(random_state(rng_b), [0.3, 5.0, 0.4], 500)
    np.testing.assert_array_equal(a, b)
