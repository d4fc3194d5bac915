"""The carried velocity frame and the fused manoeuvre step against the per-step angle path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs import dynamics_reference as reference
from envs.aircraft import LIM_V_MAX, LIM_V_MIN, load_aircraft
from envs.dynamics import (
    DT,
    FRAME_SIZE,
    GAMMA,
    MU,
    PSI,
    G,
    angles_from_frame,
    euler_step_limited,
    frame_from_angles,
    frame_step,
    rotation_coefficients,
)
from envs.maneuvers import (
    N_MANEUVERS,
    frame_controls,
    maneuver_controls,
    maneuver_frame_step,
    maneuver_step,
)

LIM = load_aircraft("default").as_array()


def random_states(count: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    states = np.empty((count, 7))
    states[:, :3] = rng.uniform(-5000.0, 5000.0, size=(count, 3)) + [0, 0, 8000]
    states[:, 3] = rng.uniform(80.0, 450.0, size=count)
    states[:, GAMMA] = rng.uniform(-math.pi / 2, math.pi / 2, size=count)
    states[:, PSI] = rng.uniform(-math.pi, math.pi, size=count)
    states[:, MU] = rng.uniform(-math.pi, math.pi, size=count)
    states[:4, GAMMA] = [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-12, 0.0]  # vertical too
    return states


def frame_of(state: np.ndarray) -> np.ndarray:
    frame = np.empty(FRAME_SIZE)
    frame_from_angles(state[GAMMA], state[PSI], state[MU], frame)
    return frame


@pytest.mark.parametrize("theta", [0.0, 1e-6, 0.01, 0.0316, 0.0317, 0.3, 2.0])
def test_rotation_coefficients_equal_the_closed_forms(theta: float) -> None:
    a, b = rotation_coefficients(theta * theta)
    if theta == 0.0:
        assert (a, b) == (1.0, 0.5)
        return
    assert a == pytest.approx(math.sin(theta) / theta, rel=1e-15, abs=0)
    assert b == pytest.approx(2.0 * math.sin(0.5 * theta) ** 2 / theta**2, rel=1e-15, abs=0)
    assert (a, b) == reference.rotation_coefficients(theta * theta)


def test_one_frame_step_is_the_angle_step_operation_for_operation() -> None:
    rng = np.random.default_rng(1)
    for state in random_states(200):
        nx, nz, p = rng.uniform(-1, 1.5), rng.uniform(-3, 9), rng.uniform(-0.8, 0.8)
        angle_path = state.copy()
        euler_step_limited(angle_path, nx, nz, p, DT, G, 80.0, 450.0)
        frame_path = state.copy()
        frame = frame_of(frame_path)
        frame_step(frame_path, frame, nx, nz, p, DT, G, 80.0, 450.0)
        angles_from_frame(frame, frame_path)
        np.testing.assert_array_equal(frame_path, angle_path)


def test_maneuver_step_is_the_law_then_the_limited_step_and_the_reference_mirrors_it() -> None:
    for k, state in enumerate(random_states(200, seed=2)):
        action = k % N_MANEUVERS
        pair = state.copy()
        nx, nz, p = maneuver_controls(action, pair, LIM, G)
        euler_step_limited(pair, nx, nz, p, DT, G, LIM[LIM_V_MIN], LIM[LIM_V_MAX])
        stepped = state.copy()
        maneuver_step(stepped, action, LIM, DT, G)
        np.testing.assert_array_equal(stepped, pair)
        mirror = state.copy()
        reference.maneuver_step(mirror, action, LIM, DT, G)
        np.testing.assert_allclose(mirror, stepped, rtol=0, atol=1e-9)


def test_frame_control_law_equals_the_angle_law_up_to_rounding() -> None:
    for k, state in enumerate(random_states(200, seed=3)[4:]):
        action = k % N_MANEUVERS
        expected = maneuver_controls(action, state, LIM, G)
        got = frame_controls(action, state[3], frame_of(state), LIM, G)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
        plain = reference.frame_controls(action, state[3], list(frame_of(state)), LIM, G)
        np.testing.assert_allclose(plain, got, rtol=0, atol=1e-12)


def test_a_decision_on_the_carried_frame_follows_the_angle_path() -> None:
    """100 steps of each manoeuvre: the two paths differ only by rounding."""
    for k, state in enumerate(random_states(60, seed=4)[4:]):
        action = k % N_MANEUVERS
        angle_path = state.copy()
        for _ in range(100):
            maneuver_step(angle_path, action, LIM, DT, G)
        frame_path = state.copy()
        frame = frame_of(frame_path)
        plain_state, plain_frame = list(state), list(frame)
        for _ in range(100):
            maneuver_frame_step(frame_path, frame, action, LIM, DT, G)
            reference.maneuver_frame_step(plain_state, plain_frame, action, LIM, DT, G)
        np.testing.assert_allclose(plain_frame, frame, rtol=0, atol=1e-12)
        angles_from_frame(frame, frame_path)
        reference.angles_from_frame(plain_frame, plain_state)
        np.testing.assert_allclose(plain_state, frame_path, rtol=0, atol=1e-9)
        np.testing.assert_allclose(frame_path[:4], angle_path[:4], rtol=1e-11, atol=1e-9)
        wrapped = np.angle(np.exp(1j * (frame_path[4:] - angle_path[4:])))
        np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)
        matrix = frame.reshape(3, 3)
        np.testing.assert_allclose(matrix @ matrix.T, np.eye(3), atol=1e-13)


def test_core_flies_the_angle_path_and_its_backends_agree_without_latency() -> None:
    """The game carries the frame across a decision; its states are the per-step law's."""
    from envs.core import DogfightCore
    from envs.maneuvers import fly

    actions = np.random.default_rng(5).integers(0, 7, size=(8, 2))
    cores = [DogfightCore("fig9a", n_rounds=1, backend=b) for b in ("numba", "python")]
    for core in cores:
        core.reset(seeds=[3])
    limits = cores[0].limits.as_array()
    for red, blue in actions:
        start = cores[0].state[0].copy()
        for core in cores:
            core.step(np.array([red]), np.array([blue]))
        np.testing.assert_allclose(cores[1].state, cores[0].state, rtol=0, atol=1e-9)
        np.testing.assert_allclose(cores[1].sensed(0), cores[0].sensed(0), rtol=0, atol=1e-9)
        expected = np.stack(
            [fly(start[side], a, 100, DT, limits) for side, a in enumerate((red, blue))]
        )
        got = cores[0].state[0]
        np.testing.assert_allclose(got[:, :4], expected[:, :4], rtol=1e-10, atol=1e-7)
        wrapped = np.angle(np.exp(1j * (got[:, 4:] - expected[:, 4:])))
        np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)
