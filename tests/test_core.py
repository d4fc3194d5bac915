"""DogfightCore as an API: backends agree, batches equal single rounds, bad input is refused."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from envs.core import DogfightCore
from envs.outcomes import END_REASONS
from envs.scenario import apply_overrides, load_scenario

# Everything random switched on, so the cross-checks cover every draw from the streams.
NOISY = {
    "sensors.latency.enabled": True,
    "sensors.latency.seconds": 0.05,
    "sensors.noise.enabled": True,
    "sensors.noise.position_m": 15.0,
    "sensors.noise.speed_mps": 2.0,
    "sensors.noise.angle_deg": 0.5,
    "randomize.enabled": True,
    "randomize.position_m": 300.0,
    "randomize.heading_deg": 10.0,
}


def play(core: DogfightCore, actions: np.ndarray) -> list[dict[str, Any]]:
    """Step through ``actions`` (T, N, 2) and keep everything the core reports."""
    trace = []
    for red, blue in zip(actions[..., 0], actions[..., 1], strict=True):
        result = core.step(red, blue)
        trace.append(
            {
                "state": core.state.copy(),
                "sensed": np.stack([core.sensed(0), core.sensed(1)], axis=1),
                "observation": np.stack([core.observation(0), core.observation(1)], axis=1),
                "health": core.health.copy(),
                "floats": result.floats.copy(),
                "ints": result.ints.copy(),
                "flags": result.flags.copy(),
            }
        )
    return trace


def random_actions(decisions: int, n_rounds: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 7, size=(decisions, n_rounds, 2))


def test_numba_backend_equals_python_backend() -> None:
    scenario = apply_overrides(load_scenario("fig9a"), NOISY)
    actions = random_actions(6, 2)
    traces = []
    for backend in ("numba", "python"):
        core = DogfightCore(scenario, n_rounds=2, backend=backend)
        core.reset(seeds=[11, 12])
        traces.append(play(core, actions))
    for step_numba, step_python in zip(*traces, strict=True):
        for key, value in step_numba.items():
            np.testing.assert_allclose(value, step_python[key], rtol=0, atol=1e-9, err_msg=key)


def test_round_i_of_a_batch_equals_a_single_round_seeded_the_same() -> None:
    scenario = apply_overrides(load_scenario("fig9c"), NOISY)
    actions = random_actions(40, 3, seed=1)
    batch = DogfightCore(scenario, n_rounds=3)
    batch.reset(seeds=[20, 21, 22])
    batch_trace = play(batch, actions)
    single = DogfightCore(scenario, n_rounds=1)
    single.reset(seeds=[21])
    single_trace = play(single, actions[:, 1:2])
    for in_batch, alone in zip(batch_trace, single_trace, strict=True):
        for key, value in in_batch.items():
            column = value[..., 1:2] if key in ("floats", "ints", "flags") else value[1:2]
            np.testing.assert_array_equal(column, alone[key], err_msg=key)


def test_partial_reset_leaves_other_rounds_alone() -> None:
    core = DogfightCore("fig9a", n_rounds=3)
    core.reset(seeds=0)
    steady = np.zeros(3, dtype=np.int64)
    core.step(steady, steady)
    before = core.state.copy()
    core.reset(seeds=[5], mask=np.array([False, True, False]))
    np.testing.assert_array_equal(core.state[[0, 2]], before[[0, 2]])
    assert core.time_s.tolist() == [1.0, 0.0, 1.0]
    np.testing.assert_array_equal(core.state[1], load_scenario("fig9a").initial_states())


def test_int_seed_numbers_rounds_consecutively() -> None:
    batch = DogfightCore("fig9a", n_rounds=2)
    batch.reset(seeds=40)
    pair = DogfightCore("fig9a", n_rounds=2)
    pair.reset(seeds=[40, 41])
    np.testing.assert_array_equal(batch._rng, pair._rng)


def test_step_result_shapes() -> None:
    core = DogfightCore("fig9b", n_rounds=4)
    steady = np.zeros(4, dtype=np.int64)
    result = core.step(steady, steady)
    assert result.reward.shape == result.range_m.shape == (4,)
    assert result.hits.shape == result.ata_deg.shape == result.aa_deg.shape == (4, 2)
    assert set(result.terms) == {"r_env", "r_a", "r_d", "r_v", "r_blood", "r_shape"}
    assert result.terminated.dtype == np.bool_ and result.outcome.dtype == np.int64
    assert core.END_REASONS == END_REASONS and END_REASONS[0] == "ongoing"
    assert core.state.shape == (4, 2, 7) and core.sensed(1).shape == (4, 7)


@pytest.mark.parametrize(
    ("red", "blue", "message"),
    [
        ([7], [0], "manoeuvres 0..6"),
        ([0], [-1], "manoeuvres 0..6"),
        ([0.5], [0], "integers"),
        ([0, 1], [0], "shape"),
    ],
)
def test_bad_actions_are_refused_before_anything_moves(
    red: list[Any], blue: list[Any], message: str
) -> None:
    core = DogfightCore("fig9a")
    before = core.state.copy()
    with pytest.raises(ValueError, match=message):
        core.step(np.array(red), np.array(blue))
    np.testing.assert_array_equal(core.state, before)


def test_bad_constructor_arguments() -> None:
    with pytest.raises(ValueError, match=r"backend must be one of \['numba', 'python'\]"):
        DogfightCore("fig9a", backend="gpu")
    with pytest.raises(ValueError, match="n_rounds"):
        DogfightCore("fig9a", n_rounds=0)


def test_rng_streams_are_uniform_and_identical_in_plain_python() -> None:
    from envs import rng
    from envs.pure_python import plain_functions

    states = rng.seed_states([3, 3, 4])
    draws = np.array([[rng.next_uniform(states, i) for i in range(3)] for _ in range(4000)])
    assert np.all((draws >= 0.0) & (draws < 1.0))
    assert draws[:, 0].mean() == pytest.approx(0.5, abs=0.02)
    np.testing.assert_array_equal(draws[:, 0], draws[:, 1])
    assert not np.array_equal(draws[:, 0], draws[:, 2])
    plain = plain_functions(rng, ["next_uint64", "next_uniform", "next_normal"])
    jitted_states, plain_states = rng.seed_states([9]), rng.seed_states([9])
    with np.errstate(over="ignore"):
        for _ in range(50):
            assert plain["next_normal"](plain_states, 0) == rng.next_normal(jitted_states, 0)
    with pytest.raises(ValueError, match="non-negative"):
        rng.seed_states([-1])


def test_python_backend_calls_no_compiled_code() -> None:
    """Every function the plain kernels reach is interpreted Python (the honest baseline)."""
    from numba.core.registry import CPUDispatcher

    from envs.core_kernels import build_kernels

    kernels = build_kernels(jit=False)
    seen: set[str] = set()
    pending = [kernels.decision_step, kernels.reset_rounds, kernels.observe_batch]
    while pending:
        function = pending.pop()
        if function.__name__ in seen:
            continue
        seen.add(function.__name__)
        for name in function.__code__.co_names:
            target = function.__globals__.get(name)
            assert not isinstance(target, CPUDispatcher), f"{function.__name__} -> {name}"
            if callable(target) and hasattr(target, "__code__") and not isinstance(target, type):
                pending.append(target)
    assert {"advance_round", "sense", "red_reward", "relative_geometry", "next_uint64"} <= seen
