"""Vector geometry the experts reason with beyond `envs.geometry`: velocity and pull alignment.

State layout `[x, y, h, v, gamma, psi, mu]` (north, east, up; heading clockwise from
north). The formulas stay valid when the dynamics re-express the attitude as gamma passes
±90° (psi and mu both jump by pi, the velocity direction does not).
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
