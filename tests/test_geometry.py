"""Relative geometry against constructed postures whose angles are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from envs.geometry import (
    aa,
    along_velocity,
    ata,
    hca,
    range_m,
    relative_geometry,
    relative_geometry_batch,
)

NORTH, EAST, SOUTH, WEST = 0.0, math.pi / 2, math.pi, 3 * math.pi / 2


def aircraft(x: float, y: float, h: float, heading: float, gamma: float = 0.0) -> np.ndarray:
    return np.array([x, y, h, 300.0, gamma, heading, 0.0])


@pytest.mark.parametrize(
    ("name", "own", "other", "expected"),
    [
        # (range, ATA, AA, HCA)
        ("tail chase", aircraft(0, 0, 5000, NORTH), aircraft(800, 0, 5000, NORTH),
         (800.0, 0.0, 0.0, 0.0)),
        ("head-on", aircraft(0, 0, 5000, NORTH), aircraft(800, 0, 5000, SOUTH),
         (800.0, 0.0, math.pi, math.pi)),
        ("target on the beam", aircraft(0, 0, 5000, NORTH), aircraft(0, 600, 5000, NORTH),
         (600.0, math.pi / 2, math.pi / 2, 0.0)),
        ("crossing ahead", aircraft(0, 0, 5000, EAST), aircraft(1000, 0, 5000, NORTH),
         (1000.0, math.pi / 2, 0.0, math.pi / 2)),
        ("being chased", aircraft(0, 0, 5000, NORTH), aircraft(-500, 0, 5000, NORTH),
         (500.0, math.pi, math.pi, 0.0)),
        ("climbing at the target", aircraft(0, 0, 5000, NORTH, gamma=math.pi / 4),
         aircraft(1000, 0, 6000, WEST), (1000 * math.sqrt(2), 0.0, math.pi / 2, math.pi / 2)),
    ],
)  # fmt: skip
def test_closed_forms(
    name: str, own: np.ndarray, other: np.ndarray, expected: tuple[float, ...]
) -> None:
    got = relative_geometry(own, other)
    np.testing.assert_allclose(got, expected, atol=1e-12, err_msg=name)
    assert (range_m(own, other), ata(own, other), aa(own, other), hca(own, other)) == got


def test_small_angles_keep_their_precision() -> None:
    """atan2 of cross and dot resolves micro-radians where acos of a dot product cannot."""
    own = aircraft(0, 0, 5000, NORTH)
    other = aircraft(1000, 1e-3, 5000, NORTH)
    assert ata(own, other) == pytest.approx(1e-6, rel=1e-9)


def test_the_other_side_sees_the_supplement() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        own = aircraft(*rng.uniform(-3000, 3000, 2), 5000, rng.uniform(0, 2 * math.pi),
                       rng.uniform(-1, 1))  # fmt: skip
        other = aircraft(*rng.uniform(-3000, 3000, 2), 6000, rng.uniform(0, 2 * math.pi),
                         rng.uniform(-1, 1))  # fmt: skip
        d, own_ata, own_aa, beta = relative_geometry(own, other)
        d_b, other_ata, other_aa, beta_b = relative_geometry(other, own)
        assert d_b == pytest.approx(d)
        assert other_ata == pytest.approx(math.pi - own_aa, abs=1e-12)
        assert other_aa == pytest.approx(math.pi - own_ata, abs=1e-12)
        assert beta_b == pytest.approx(beta, abs=1e-12)


def test_batch_matches_scalar_and_plain_python() -> None:
    rng = np.random.default_rng(1)
    own = np.column_stack([rng.uniform(-1e3, 1e3, (8, 3)), np.full(8, 250.0),
                           rng.uniform(-1, 1, (8, 3))])  # fmt: skip
    other = own[::-1].copy()
    batch = relative_geometry_batch(own, other)
    for i in range(8):
        scalar = relative_geometry(own[i], other[i])
        assert tuple(column[i] for column in batch) == scalar
        assert relative_geometry.py_func(own[i], other[i]) == pytest.approx(scalar, abs=1e-12)


def test_along_velocity_is_range_times_cos_ata() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        own = aircraft(0, 0, 5000, rng.uniform(0, 2 * math.pi), rng.uniform(-1.5, 1.5))
        other = aircraft(*rng.uniform(-2000, 2000, 2), rng.uniform(3000, 7000), 0.0)
        d, own_ata, _, _ = relative_geometry(own, other)
        los = other[:3] - own[:3]
        assert along_velocity(own, *los) == pytest.approx(d * math.cos(own_ata), abs=1e-9)
