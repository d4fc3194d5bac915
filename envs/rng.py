"""Per-round counter-based random numbers (splitmix64) usable inside numba kernels.

Every round owns one ``uint64`` state, so the draws of round ``i`` depend only on its own
seed and on how many numbers it has drawn: round ``i`` of a batched run equals a single
run seeded the same way, whatever the batch size. Seeds go through
``numpy.random.SeedSequence`` so that nearby integers give unrelated streams.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

GOLDEN_GAMMA = np.uint64(0x9E3779B97F4A7C15)
MIX_1 = np.uint64(0xBF58476D1CE4E5B9)
MIX_2 = np.uint64(0x94D049BB133111EB)
SHIFT_30 = np.uint64(30)
SHIFT_27 = np.uint64(27)
SHIFT_31 = np.uint64(31)
SHIFT_11 = np.uint64(11)
INV_2_POW_53 = 1.0 / 9007199254740992.0


def seed_states(
    seeds: int | Sequence[int] | np.ndarray, spawn_key: tuple[int, ...] = ()
) -> np.ndarray:
    """One ``uint64`` generator state per seed (``SeedSequence`` decorrelates nearby seeds).

    ``spawn_key`` selects an independent stream for the same seeds (the opponents' draws
    stay apart from the core's sensor stream).
    """
    seed_list = [seeds] if np.isscalar(seeds) else list(np.asarray(seeds, dtype=object).ravel())
    states = np.empty(len(seed_list), dtype=np.uint64)
    for i, seed in enumerate(seed_list):
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seeds must be non-negative integers, got {seed!r}")
        sequence = np.random.SeedSequence(int(seed), spawn_key=spawn_key)
        states[i] = sequence.generate_state(1, dtype=np.uint64)[0]
    return states


@numba.njit(cache=True)
def next_uint64(states: np.ndarray, i: int) -> np.uint64:
    """Advance round ``i``'s state and return its next 64 random bits (splitmix64)."""
    z = states[i] + GOLDEN_GAMMA
    states[i] = z
    z = (z ^ (z >> SHIFT_30)) * MIX_1
    z = (z ^ (z >> SHIFT_27)) * MIX_2
    return z ^ (z >> SHIFT_31)


@numba.njit(cache=True)
def next_uniform(states: np.ndarray, i: int) -> float:
    """Uniform float in [0, 1) with 53 random bits from round ``i``'s stream."""
    return float(next_uint64(states, i) >> SHIFT_11) * INV_2_POW_53


@numba.njit(cache=True)
def next_normal(states: np.ndarray, i: int) -> float:
    """Standard normal draw from round ``i``'s stream (Box-Muller, one value per two draws)."""
    u1 = 1.0 - next_uniform(states, i)  # in (0, 1], so the log is finite
    u2 = next_uniform(states, i)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@numba.njit(cache=True)
def next_in_range(states: np.ndarray, i: int, low: float, high: float) -> float:
    """Uniform float in [low, high) from round ``i``'s stream."""
    return low + (high - low) * next_uniform(states, i)
