"""Vector geometry the experts reason with beyond `envs.geometry`: velocity and lift.

State layout `[x, y, h, v, gamma, psi, mu]` (north, east, up; heading clockwise from
north). The formulas stay valid when the dynamics re-express the attitude as gamma passes
±90° (psi and mu both jump by pi, the velocity and lift directions do not).
"""

from __future__ import annotations

import math

import numba as nb

_EPS = 1e-9


@nb.njit(cache=True, inline="always")
def velocity_unit(gamma: float, psi: float) -> tuple[float, float, float]:
    """Unit velocity vector (north, east, up)."""
    cg = math.cos(gamma)
    return cg * math.cos(psi), cg * math.sin(psi), math.sin(gamma)


@nb.njit(cache=True, inline="always")
def lift_unit(gamma: float, psi: float, mu: float) -> tuple[float, float, float]:
    """Unit lift direction: the way a positive n_z pulls the velocity vector."""
    sg, cg = math.sin(gamma), math.cos(gamma)
    sp, cp = math.sin(psi), math.cos(psi)
    cm, sm = math.cos(mu), math.sin(mu)
    # "up" perpendicular to the velocity at zero bank, and the right wing direction
    ux, uy, uh = -sg * cp, -sg * sp, cg
    rx, ry = -sp, cp
    return cm * ux + sm * rx, cm * uy + sm * ry, cm * uh


@nb.njit(cache=True, inline="always")
def perpendicular_alignment(
    lx: float, ly: float, lh: float,
    ex: float, ey: float, eh: float,
    dx: float, dy: float, dh: float,
) -> float:
    """Cosine between the lift direction `l` and the part of `d` normal to velocity `e`.

    +1 means a pull (n_z > 0) turns the nose straight toward `d`; 0 when `d` lies along
    the velocity (nothing to turn toward).
    """
    along = dx * ex + dy * ey + dh * eh
    px, py, ph = dx - along * ex, dy - along * ey, dh - along * eh
    n = math.sqrt(px * px + py * py + ph * ph)
    if n < _EPS:
        return 0.0
    return (lx * px + ly * py + lh * ph) / n
