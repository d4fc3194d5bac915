"""The 7 basic manoeuvres of the paper's Fig. 4 as a control law (docs/reading.md §3).

An action names at most one control channel and drives it to its limit; the channels it does
not name take their trim value, recomputed from the current state at every physics step:

- ``n_x = sin(gamma)`` holds the speed (v' = 0),
- ``n_z = cos(gamma) / cos(mu)`` holds the flight path (gamma' = 0),
- ``p = 0`` holds the bank (the bank equation mu' = p, docs/reading.md §2),

each clipped to the aircraft's limits (so a steep bank cannot hold the flight path with
finite g, and the aircraft sinks). The dynamics roll about the velocity vector, where a
zero roll rate holds the bank only in level flight; with the limit ``LIM_BANK_HOLD`` set (the
default config) the roll channel adds the rate ``-g n_z sin(mu) tan(gamma) / v`` that keeps
mu' equal to the commanded rate, the total held within the roll-rate limit, so that away from
the vertical the manoeuvres fly docs/reading.md §2's equations exactly.

A second form of the same law, :func:`frame_law_step`, reads it off a carried velocity frame
(:mod:`envs.dynamics`) with the action's setpoints taken once per decision
(:func:`maneuver_setpoints`): the game core's 100 Hz loop.

Limits come as the ``float64`` vector of :meth:`envs.aircraft.AircraftLimits.as_array`, so
that the game core can call these kernels inside its 100 Hz loop without allocating.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from envs import aircraft, dynamics, layout
from envs.aircraft import (
    LIM_BANK_HOLD,
    LIM_CD0,
    LIM_CD_BRAKE,
    LIM_CL_MAX,
    LIM_ENERGY,
    LIM_INDUCED_K,
    LIM_NX_MAX,
    LIM_NX_MIN,
    LIM_NZ_MAX,
    LIM_NZ_MIN,
    LIM_P_MAX,
    LIM_THRUST_LAPSE,
    LIM_TW_IDLE,
    LIM_TW_MAX,
    LIM_V_MAX,
    LIM_V_MIN,
    LIM_WING_LOADING,
)
from envs.dynamics import DT, V_FLOOR, G, euler_step_limited, frame_step
from envs.kernel_cache import refresh_stale_caches

# The manoeuvres (action indices and names) are envs.layout's (read as envs.maneuvers.* too).
from envs.layout import (
    GAMMA,
    MANEUVER_NAMES,  # noqa: F401
    MU,
    N_ACTIONS,
    NX_MAX,
    NX_MIN,
    NZ_MAX,
    NZ_MIN,
    ROLL_LEFT,
    ROLL_RIGHT,
    STATE_SIZE,
    STEADY,
    H,
    V,
)

COS_GAMMA_FLOOR = 1e-12  # keeps tan(gamma) finite at the vertical; the roll limit bounds it
COS_GAMMA_FLOOR_SQ = COS_GAMMA_FLOOR * COS_GAMMA_FLOOR
SEA_LEVEL_DENSITY = 1.225  # ISA, kg/m^3

N_MANEUVERS = N_ACTIONS  # the name this module has always given the action count
_BAD_ACTION = f"maneuver action must be in 0..{N_ACTIONS - 1}"


@njit(cache=True, fastmath=False)
def _clip(value: float, low: float, high: float) -> float:
    """``value`` limited to ``[low, high]``."""
    if value < low:
        return low
    if value > high:
        return high
    return value


@njit(cache=True, inline="always")
def isa_density(altitude: float) -> float:
    """ISA air density (kg/m^3): troposphere lapse to 11 km, isothermal above."""
    if altitude < 11000.0:
        return SEA_LEVEL_DENSITY * (1.0 - 2.25577e-5 * altitude) ** 4.25588
    return 0.36392 * math.exp(-(altitude - 11000.0) / 6341.62)


@njit(cache=True, inline="always")
def energy_controls(
    nx_set: float, nx: float, nz: float, sin_gamma: float, h: float, v: float,
    limits: np.ndarray,
) -> tuple[float, float]:
    """``(n_x, n_z)`` under the lift limit and drag (``envs.aircraft.Energy``); unchanged
    when the limits have it off. ``nx_set`` is the action's setpoint (NaN: trimmed)."""
    if limits[LIM_ENERGY] == 0.0:
        return nx, nz
    wing_loading = limits[LIM_WING_LOADING]
    rho = isa_density(h)
    q = 0.5 * rho * v * v
    if q < 1e-9:
        q = 1e-9
    lift = q * limits[LIM_CL_MAX] / wing_loading
    nz = _clip(nz, -lift, lift)
    drag = q * limits[LIM_CD0] / wing_loading + limits[LIM_INDUCED_K] * nz * nz * wing_loading / q
    lapse = (rho / SEA_LEVEL_DENSITY) ** limits[LIM_THRUST_LAPSE]
    full = limits[LIM_TW_MAX] * lapse
    idle = limits[LIM_TW_IDLE] * lapse
    if math.isnan(nx_set):
        thrust = _clip(sin_gamma + drag, idle, full)
    elif nx_set > 0.0:
        thrust = full
    else:
        thrust = idle - q * limits[LIM_CD_BRAKE] / wing_loading
    return thrust - drag, nz


@njit(cache=True, fastmath=False)
def trim_controls(state: np.ndarray, limits: np.ndarray) -> tuple[float, float]:
    """``(n_x, n_z)`` that hold speed and flight path at ``state``, clipped to ``limits``."""
    sg = math.sin(state[GAMMA])
    cg = math.cos(state[GAMMA])
    cm = math.cos(state[MU])
    nx = _clip(sg, limits[LIM_NX_MIN], limits[LIM_NX_MAX])
    if cm == 0.0:  # knife edge: no finite g holds the flight path
        nz = limits[LIM_NZ_MAX] if cg >= 0.0 else limits[LIM_NZ_MIN]
    else:
        nz = _clip(cg / cm, limits[LIM_NZ_MIN], limits[LIM_NZ_MAX])
    return nx, nz


@njit(cache=True, fastmath=False)
def bank_hold_rate(state: np.ndarray, nz: float, g: float) -> float:
    """Roll rate about the velocity vector that holds the bank at ``state`` under ``nz``."""
    cg = math.cos(state[GAMMA])
    if abs(cg) < COS_GAMMA_FLOOR:
        cg = COS_GAMMA_FLOOR
    v = state[V] if state[V] > V_FLOOR else V_FLOOR
    return -g * nz * math.sin(state[MU]) * math.sin(state[GAMMA]) / (cg * v)


@njit(cache=True, fastmath=False)
def maneuver_controls(
    action: int, state: np.ndarray, limits: np.ndarray, g: float = G
) -> tuple[float, float, float]:
    """``(n_x, n_z, p)`` of manoeuvre ``action`` (0..6) at ``state``."""
    nx_set, nz_set, p = maneuver_setpoints(action, limits)
    nx, nz = trim_controls(state, limits)
    if not math.isnan(nx_set):
        nx = nx_set
    if not math.isnan(nz_set):
        nz = nz_set
    nx, nz = energy_controls(nx_set, nx, nz, math.sin(state[GAMMA]), state[H], state[V], limits)
    if limits[LIM_BANK_HOLD] != 0.0:
        p = _clip(p + bank_hold_rate(state, nz, g), -limits[LIM_P_MAX], limits[LIM_P_MAX])
    return nx, nz, p


@njit(cache=True, fastmath=False)
def maneuver_step(
    state: np.ndarray, action: int, limits: np.ndarray, dt: float = DT, g: float = G
) -> None:
    """One physics step of manoeuvre ``action``, in place, speed held within the limits."""
    nx, nz, p = maneuver_controls(action, state, limits, g)
    euler_step_limited(state, nx, nz, p, dt, g, limits[LIM_V_MIN], limits[LIM_V_MAX])


@njit(cache=True, inline="always")
def maneuver_setpoints(action: int, limits: np.ndarray) -> tuple[float, float, float]:
    """``(n_x, n_z, p)`` that manoeuvre ``action`` commands; NaN marks a trimmed channel.

    ``p`` is the commanded roll rate before the bank-hold term. Computed once per decision,
    so that the per-step law (:func:`frame_law_controls`) carries no branch on the action.
    """
    nx = math.nan
    nz = math.nan
    p = 0.0
    if action == STEADY:
        pass
    elif action == NZ_MAX:
        nz = limits[LIM_NZ_MAX]
    elif action == NZ_MIN:
        nz = limits[LIM_NZ_MIN]
    elif action == NX_MAX:
        nx = limits[LIM_NX_MAX]
    elif action == NX_MIN:
        nx = limits[LIM_NX_MIN]
    elif action == ROLL_RIGHT:
        p = limits[LIM_P_MAX]
    elif action == ROLL_LEFT:
        p = -limits[LIM_P_MAX]
    else:
        raise ValueError(_BAD_ACTION)
    return nx, nz, p


@njit(cache=True, inline="always")
def frame_law_controls(
    nx_set: float,
    nz_set: float,
    p_set: float,
    v: float,
    frame: np.ndarray,
    limits: np.ndarray,
    g: float,
    h: float = 0.0,
) -> tuple[float, float, float]:
    """The manoeuvre law of :func:`maneuver_controls` read off a carried velocity frame
    (``h``: the altitude, read only by the energy terms).

    ``(nx_set, nz_set, p_set)`` come from :func:`maneuver_setpoints`. With ``C`` the frame
    (:func:`envs.dynamics.frame_from_angles`): sin(gamma) = -C20, cos(gamma)^2 = C00^2 +
    C10^2, cos(gamma) cos(mu) = C22 and cos(gamma) sin(mu) = C21, so the trim
    n_z = cos(gamma) / cos(mu) = cos(gamma)^2 / C22 and the bank-hold rate
    -g n_z sin(mu) tan(gamma) / v = -g n_z C21 sin(gamma) / (cos(gamma)^2 v): the same law,
    equal to :func:`maneuver_controls` up to rounding, with no trigonometry.
    """
    # Written without branches on the frame (selects only): one step waits on the last.
    sg = -frame[6]
    nx = _clip(sg, limits[LIM_NX_MIN], limits[LIM_NX_MAX]) if math.isnan(nx_set) else nx_set
    cg_sq = frame[0] * frame[0] + frame[3] * frame[3]
    c22 = frame[8]
    # C22 = 0: knife edge, no finite g holds the flight path (or exactly vertical: ratio 0)
    edge = limits[LIM_NZ_MAX] if cg_sq > 0.0 else 0.0
    ratio = cg_sq / c22 if c22 != 0.0 else edge
    nz = _clip(ratio, limits[LIM_NZ_MIN], limits[LIM_NZ_MAX]) if math.isnan(nz_set) else nz_set
    nx, nz = energy_controls(nx_set, nx, nz, sg, h, v, limits)
    # bank hold: -nz * (C21 sin(gamma) / cos(gamma)^2) * (g / v), the bracket ahead of nz
    cg_hold = cg_sq if cg_sq > COS_GAMMA_FLOOR_SQ else COS_GAMMA_FLOOR_SQ
    v_hold = v if v > V_FLOOR else V_FLOOR
    tilt = frame[7] * sg / cg_hold * (g / v_hold)
    hold = nz * tilt if limits[LIM_BANK_HOLD] != 0.0 else 0.0
    p = _clip(p_set - hold, -limits[LIM_P_MAX], limits[LIM_P_MAX])
    return nx, nz, p


@njit(cache=True, inline="always")
def frame_controls(
    action: int, v: float, frame: np.ndarray, limits: np.ndarray, g: float = G, h: float = 0.0
) -> tuple[float, float, float]:
    """``(n_x, n_z, p)`` of manoeuvre ``action`` read off a carried velocity frame."""
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    return frame_law_controls(nx_set, nz_set, p_set, v, frame, limits, g, h)


@njit(cache=True, inline="always")
def frame_law_step(
    state: np.ndarray,
    frame: np.ndarray,
    nx_set: float,
    nz_set: float,
    p_set: float,
    limits: np.ndarray,
    dt: float,
    g: float,
) -> None:
    """One physics step of the manoeuvre with setpoints :func:`maneuver_setpoints`.

    Position and speed in ``state`` (speed held within the limits), attitude in ``frame``
    (:func:`envs.dynamics.frame_step`); ``state``'s angles are not touched.
    """
    nx, nz, p = frame_law_controls(nx_set, nz_set, p_set, state[V], frame, limits, g, state[H])
    frame_step(state, frame, nx, nz, p, dt, g, limits[LIM_V_MIN], limits[LIM_V_MAX])


@njit(cache=True, inline="always")
def maneuver_frame_step(
    state: np.ndarray, frame: np.ndarray, action: int, limits: np.ndarray, dt: float, g: float
) -> None:
    """One physics step of manoeuvre ``action`` on a carried velocity frame, in place."""
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    frame_law_step(state, frame, nx_set, nz_set, p_set, limits, dt, g)


@njit(cache=True, fastmath=False)
def fly(
    state: np.ndarray,
    action: int,
    steps: int,
    dt: float,
    limits: np.ndarray,
    g: float = G,
) -> np.ndarray:
    """New state after flying manoeuvre ``action`` for ``steps`` physics steps (input untouched)."""
    out = np.empty(STATE_SIZE)
    for k in range(STATE_SIZE):
        out[k] = state[k]
    for _ in range(steps):
        maneuver_step(out, action, limits, dt, g)
    return out


# The kernels read envs.layout's indices as compile-time constants and inline the dynamics;
# numba checks only this file: drop their cached machine code when a source they are built
# from changed (see envs.kernel_cache).
_THIS = sys.modules[__name__]
refresh_stale_caches("maneuvers", (_THIS,), (_THIS, dynamics, aircraft, layout))
