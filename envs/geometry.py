"""Relative geometry of two aircraft: range, ATA, AA, HCA (docs/reading.md §4).

States follow the project layout ``[x, y, h, v, gamma, psi, mu]`` (north, east, altitude
up; heading 0 = north, clockwise positive). All angles are radians in [0, pi]:

- ATA (antenna train angle, the paper's theta): own velocity vs. the line of sight to
  the opponent; 0 when pointing straight at it.
- AA (aspect angle, the paper's phi / "OTA"): the opponent's velocity vs. that same line
  of sight; 0 when directly behind the opponent.
- HCA (heading crossing angle, beta): between the two velocity vectors.

Scalar functions are numba kernels (callable from Python too); ``*_batch`` versions take
``(N, 7)`` arrays. Angles use ``atan2(|a x b|, a . b)``, which stays accurate near 0 and pi
where ``acos`` of a dot product loses precision.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def angle_between(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> float:
    """Angle in [0, pi] between two 3-vectors; 0 when either is zero."""
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz)


@numba.njit(cache=True)
def relative_geometry(own: np.ndarray, other: np.ndarray) -> tuple[float, float, float, float]:
    """``(range_m, ata, aa, hca)`` of ``own`` looking at ``other``."""
    los_x = other[0] - own[0]
    los_y = other[1] - own[1]
    los_z = other[2] - own[2]
    cos_g = math.cos(own[4])
    own_vx = cos_g * math.cos(own[5])
    own_vy = cos_g * math.sin(own[5])
    own_vz = math.sin(own[4])
    cos_g = math.cos(other[4])
    other_vx = cos_g * math.cos(other[5])
    other_vy = cos_g * math.sin(other[5])
    other_vz = math.sin(other[4])
    distance = math.sqrt(los_x * los_x + los_y * los_y + los_z * los_z)
    ata = angle_between(own_vx, own_vy, own_vz, los_x, los_y, los_z)
    aa = angle_between(other_vx, other_vy, other_vz, los_x, los_y, los_z)
    hca = angle_between(own_vx, own_vy, own_vz, other_vx, other_vy, other_vz)
    return distance, ata, aa, hca


@numba.njit(cache=True)
def along_velocity(own: np.ndarray, dx: float, dy: float, dz: float) -> float:
    """Component of the vector ``(dx, dy, dz)`` along ``own``'s direction of flight.

    ``ATA <= cone`` is ``along_velocity(own, *los) >= cos(cone) * |los|``: a weapon-zone test
    without the three arc tangents of :func:`relative_geometry`.
    """
    cos_g = math.cos(own[4])
    return cos_g * (math.cos(own[5]) * dx + math.sin(own[5]) * dy) + math.sin(own[4]) * dz


@numba.njit(cache=True)
def range_m(own: np.ndarray, other: np.ndarray) -> float:
    """Distance between the two aircraft (m)."""
    dx = other[0] - own[0]
    dy = other[1] - own[1]
    dz = other[2] - own[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@numba.njit(cache=True)
def ata(own: np.ndarray, other: np.ndarray) -> float:
    """Antenna train angle of ``own`` on ``other`` (rad)."""
    return relative_geometry(own, other)[1]


@numba.njit(cache=True)
def aa(own: np.ndarray, other: np.ndarray) -> float:
    """Aspect angle of ``other`` seen from ``own`` (rad); 0 when ``own`` sits on its tail."""
    return relative_geometry(own, other)[2]


@numba.njit(cache=True)
def hca(own: np.ndarray, other: np.ndarray) -> float:
    """Heading crossing angle between the two velocity vectors (rad)."""
    return relative_geometry(own, other)[3]


@numba.njit(cache=True)
def relative_geometry_batch(
    own: np.ndarray, other: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Row-wise :func:`relative_geometry` of two ``(N, 7)`` arrays -> four ``(N,)`` arrays."""
    n = own.shape[0]
    distance = np.empty(n)
    ata_out = np.empty(n)
    aa_out = np.empty(n)
    hca_out = np.empty(n)
    for i in range(n):
        distance[i], ata_out[i], aa_out[i], hca_out[i] = relative_geometry(own[i], other[i])
    return distance, ata_out, aa_out, hca_out
