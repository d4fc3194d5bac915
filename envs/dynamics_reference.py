"""Plain-Python twin of :mod:`envs.dynamics` and :mod:`envs.maneuvers` (``math`` and tuples).

The same equations, integration method and order of floating-point operations as the numba
kernels, written as ordinary Python: the oracle the tests compare the kernels with, and the
baseline of ``bench perf env``. See :mod:`envs.dynamics` for the model and the method.
States are 7-tuples ``(x, y, h, v, gamma, psi, mu)`` internally; the public functions accept
any sequence of 7 numbers and return what their numba twins return. The carried-frame path of
the game core (:func:`frame_from_angles`, :func:`frame_law_step`, :func:`angles_from_frame`)
has its twins here too, so that the ``"python"`` core follows the numba one step for step.
"""

from __future__ import annotations

import math
from collections.abc import MutableSequence, Sequence

import numpy as np

from envs import maneuvers
from envs.aircraft import (
    LIM_BANK_HOLD,
    LIM_NX_MAX,
    LIM_NX_MIN,
    LIM_NZ_MAX,
    LIM_NZ_MIN,
    LIM_P_MAX,
    LIM_V_MAX,
    LIM_V_MIN,
)
from envs.dynamics import (
    DT,
    GIMBAL_EPS,
    ROTATION_SERIES_MAX,
    SERIES_A1,
    SERIES_A2,
    SERIES_A3,
    SERIES_B1,
    SERIES_B2,
    SERIES_B3,
    TWO_PI,
    V_FLOOR,
    G,
)
from envs.layout import (
    GAMMA,
    MU,
    N_ACTIONS,
    NX_MAX,
    NX_MIN,
    NZ_MAX,
    NZ_MIN,
    PSI,
    ROLL_LEFT,
    ROLL_RIGHT,
    STEADY,
    H,
    V,
    X,
    Y,
)
from envs.maneuvers import COS_GAMMA_FLOOR, COS_GAMMA_FLOOR_SQ
from envs.pure_python import plain_functions

# The lift limit and drag (off in the default aircraft), the same source run as Python.
energy_controls = plain_functions(maneuvers, ["_clip", "isa_density", "energy_controls"])[
    "energy_controls"
]

State = tuple[float, float, float, float, float, float, float]


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to [-pi, pi)."""
    wrapped = angle - TWO_PI * math.floor((angle + math.pi) / TWO_PI)
    if wrapped >= math.pi:
        wrapped -= TWO_PI
    return wrapped


def rotation_coefficients(theta_sq: float) -> tuple[float, float]:
    """``(sin t / t, (1 - cos t) / t^2)``; as :func:`envs.dynamics.rotation_coefficients`."""
    if theta_sq < ROTATION_SERIES_MAX:
        a = 1.0 + theta_sq * (SERIES_A1 + theta_sq * (SERIES_A2 + theta_sq * SERIES_A3))
        b = 0.5 + theta_sq * (SERIES_B1 + theta_sq * (SERIES_B2 + theta_sq * SERIES_B3))
        return a, b
    theta = math.sqrt(theta_sq)
    half_sin = math.sin(0.5 * theta)
    return math.sin(theta) / theta, 2.0 * half_sin * half_sin / theta_sq


def step(state: State, nx: float, nz: float, p: float, dt: float, g: float) -> State:
    """The state one step of length ``dt`` later (pure; see :func:`envs.dynamics.euler_step`)."""
    x, y, h, v, gamma, psi, mu = state
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    cp = math.cos(psi)
    sp = math.sin(psi)
    cm = math.cos(mu)
    sm = math.sin(mu)
    v_rate = v if v > V_FLOOR else V_FLOOR

    c00 = cp * cg
    c01 = cp * sg * sm - sp * cm
    c02 = cp * sg * cm + sp * sm
    c10 = sp * cg
    c11 = sp * sg * sm + cp * cm
    c12 = sp * sg * cm - cp * sm
    c20 = -sg
    c21 = cg * sm
    c22 = cg * cm

    x_new = x + v * c00 * dt
    y_new = y + v * c10 * dt
    h_new = h + v * sg * dt
    v_new = v + g * (nx - sg) * dt

    wx = p * dt
    rate_scale = g / v_rate * dt  # off the frame's chain of dependent operations
    wy = (nz - c22) * rate_scale
    wz = c21 * rate_scale
    a, b = rotation_coefficients(wx * wx + wy * wy + wz * wz)
    r00 = 1.0 - b * (wy * wy + wz * wz)
    r10 = a * wz + b * wx * wy
    r20 = -a * wy + b * wx * wz
    r01 = -a * wz + b * wx * wy
    r11 = 1.0 - b * (wx * wx + wz * wz)
    r21 = a * wx + b * wy * wz
    r02 = a * wy + b * wx * wz
    r12 = -a * wx + b * wy * wz
    r22 = 1.0 - b * (wx * wx + wy * wy)

    n00 = c00 * r00 + c01 * r10 + c02 * r20
    n10 = c10 * r00 + c11 * r10 + c12 * r20
    n20 = c20 * r00 + c21 * r10 + c22 * r20
    n21 = c20 * r01 + c21 * r11 + c22 * r21
    n22 = c20 * r02 + c21 * r12 + c22 * r22

    horizontal = math.sqrt(n00 * n00 + n10 * n10)
    gamma_new = math.atan2(-n20, horizontal)
    if horizontal > GIMBAL_EPS:
        psi_new = wrap_angle(math.atan2(n10, n00))
        mu_new = wrap_angle(math.atan2(n21, n22))
    else:
        n01 = c00 * r01 + c01 * r11 + c02 * r21
        n11 = c10 * r01 + c11 * r11 + c12 * r21
        psi_new = wrap_angle(psi)
        if n20 < 0.0:
            mu_new = wrap_angle(math.atan2(n01, n11) + psi)
        else:
            mu_new = wrap_angle(math.atan2(-n01, n11) - psi)
    return (x_new, y_new, h_new, v_new, gamma_new, psi_new, mu_new)


def clamp_speed(state: State, v_min: float, v_max: float) -> State:
    """``state`` with its speed held inside ``[v_min, v_max]``."""
    v = state[V]
    if v < v_min:
        return (*state[:V], v_min, *state[V + 1 :])
    if v > v_max:
        return (*state[:V], v_max, *state[V + 1 :])
    return state


def euler_step(
    state: MutableSequence[float], nx: float, nz: float, p: float, dt: float, g: float
) -> None:
    """Advance ``state`` (a list or array of 7) in place, as :func:`envs.dynamics.euler_step`."""
    state[:] = step(_as_tuple(state), nx, nz, p, dt, g)


def euler_step_limited(
    state: MutableSequence[float],
    nx: float,
    nz: float,
    p: float,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """:func:`euler_step`, then the speed saturated to ``[v_min, v_max]``."""
    state[:] = clamp_speed(step(_as_tuple(state), nx, nz, p, dt, g), v_min, v_max)


def propagate(
    state: Sequence[float],
    controls: Sequence[float],
    steps: int,
    dt: float = DT,
    *,
    g: float = G,
    speed_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """State after ``steps`` steps with fixed controls; as :func:`envs.dynamics.propagate`."""
    v_min, v_max = (-math.inf, math.inf) if speed_range is None else speed_range
    nx, nz, p = (float(c) for c in controls)
    current = _as_tuple(state)
    for _ in range(steps):
        current = clamp_speed(step(current, nx, nz, p, dt, g), v_min, v_max)
    return np.array(current, dtype=np.float64)


def trim_controls(state: State, limits: Sequence[float]) -> tuple[float, float]:
    """``(n_x, n_z)`` holding speed and flight path; as :func:`envs.maneuvers.trim_controls`."""
    sg = math.sin(state[GAMMA])
    cg = math.cos(state[GAMMA])
    cm = math.cos(state[MU])
    nx = min(max(sg, limits[LIM_NX_MIN]), limits[LIM_NX_MAX])
    if cm == 0.0:
        nz = limits[LIM_NZ_MAX] if cg >= 0.0 else limits[LIM_NZ_MIN]
    else:
        nz = min(max(cg / cm, limits[LIM_NZ_MIN]), limits[LIM_NZ_MAX])
    return nx, nz


def bank_hold_rate(state: State, nz: float, g: float) -> float:
    """Roll rate holding the bank; as :func:`envs.maneuvers.bank_hold_rate`."""
    cg = math.cos(state[GAMMA])
    if abs(cg) < COS_GAMMA_FLOOR:
        cg = COS_GAMMA_FLOOR
    v = state[V] if state[V] > V_FLOOR else V_FLOOR
    return -g * nz * math.sin(state[MU]) * math.sin(state[GAMMA]) / (cg * v)


def maneuver_controls(
    action: int, state: State, limits: Sequence[float], g: float = G
) -> tuple[float, float, float]:
    """``(n_x, n_z, p)`` of manoeuvre ``action``; as :func:`envs.maneuvers.maneuver_controls`."""
    nx_set, nz_set, p = maneuver_setpoints(action, limits)
    nx, nz = trim_controls(state, limits)
    if not math.isnan(nx_set):
        nx = nx_set
    if not math.isnan(nz_set):
        nz = nz_set
    nx, nz = energy_controls(nx_set, nx, nz, math.sin(state[GAMMA]), state[H], state[V], limits)
    if limits[LIM_BANK_HOLD] != 0.0:
        p_max = limits[LIM_P_MAX]
        p = min(max(p + bank_hold_rate(state, nz, g), -p_max), p_max)
    return nx, nz, p


def fly(
    state: Sequence[float],
    action: int,
    steps: int,
    dt: float,
    limits: Sequence[float],
    g: float = G,
) -> np.ndarray:
    """State after ``steps`` steps of manoeuvre ``action``; as :func:`envs.maneuvers.fly`."""
    lim = [float(value) for value in limits]
    v_min, v_max = lim[LIM_V_MIN], lim[LIM_V_MAX]
    current = _as_tuple(state)
    for _ in range(steps):
        nx, nz, p = maneuver_controls(action, current, lim, g)
        current = clamp_speed(step(current, nx, nz, p, dt, g), v_min, v_max)
    return np.array(current, dtype=np.float64)


def maneuver_step(
    state: MutableSequence[float],
    action: int,
    limits: Sequence[float],
    dt: float = DT,
    g: float = G,
) -> None:
    """One step of manoeuvre ``action`` in place; as :func:`envs.maneuvers.maneuver_step`."""
    current = _as_tuple(state)
    nx, nz, p = maneuver_controls(action, current, limits, g)
    state[:] = clamp_speed(step(current, nx, nz, p, dt, g), limits[LIM_V_MIN], limits[LIM_V_MAX])


# The velocity frame carried across steps (see envs.dynamics): 9 floats, row-major.


def frame_from_angles(gamma: float, psi: float, mu: float, frame: MutableSequence[float]) -> None:
    """Write the velocity frame of the angles into ``frame``; as in :mod:`envs.dynamics`."""
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    cp = math.cos(psi)
    sp = math.sin(psi)
    cm = math.cos(mu)
    sm = math.sin(mu)
    frame[:] = (
        cp * cg,
        cp * sg * sm - sp * cm,
        cp * sg * cm + sp * sm,
        sp * cg,
        sp * sg * sm + cp * cm,
        sp * sg * cm - cp * sm,
        -sg,
        cg * sm,
        cg * cm,
    )


def angles_from_frame(frame: Sequence[float], state: MutableSequence[float]) -> None:
    """Write ``frame``'s angles into ``state``; as :func:`envs.dynamics.angles_from_frame`."""
    n00, n01, _, n10, n11, _, n20, n21, n22 = (float(value) for value in frame)
    horizontal = math.sqrt(n00 * n00 + n10 * n10)
    gamma = math.atan2(-n20, horizontal)
    if horizontal > GIMBAL_EPS:
        psi = wrap_angle(math.atan2(n10, n00))
        mu = wrap_angle(math.atan2(n21, n22))
    else:
        kept = float(state[PSI])
        psi = wrap_angle(kept)
        if n20 < 0.0:
            mu = wrap_angle(math.atan2(n01, n11) + kept)
        else:
            mu = wrap_angle(math.atan2(-n01, n11) - kept)
    state[GAMMA] = gamma
    state[PSI] = psi
    state[MU] = mu


def frame_step(
    state: MutableSequence[float],
    frame: MutableSequence[float],
    nx: float,
    nz: float,
    p: float,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """Position, speed and velocity frame one step on; as :func:`envs.dynamics.frame_step`."""
    x, y, h, v = (float(value) for value in state[: V + 1])
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = (float(value) for value in frame)
    v_rate = v if v > V_FLOOR else V_FLOOR
    sg = -c20
    state[X] = x + v * c00 * dt
    state[Y] = y + v * c10 * dt
    state[H] = h + v * sg * dt
    state[V] = min(max(v + g * (nx - sg) * dt, v_min), v_max)

    wx = p * dt
    rate_scale = g / v_rate * dt  # off the frame's chain of dependent operations
    wy = (nz - c22) * rate_scale
    wz = c21 * rate_scale
    a, b = rotation_coefficients(wx * wx + wy * wy + wz * wz)
    r00 = 1.0 - b * (wy * wy + wz * wz)
    r10 = a * wz + b * wx * wy
    r20 = -a * wy + b * wx * wz
    r01 = -a * wz + b * wx * wy
    r11 = 1.0 - b * (wx * wx + wz * wz)
    r21 = a * wx + b * wy * wz
    r02 = a * wy + b * wx * wz
    r12 = -a * wx + b * wy * wz
    r22 = 1.0 - b * (wx * wx + wy * wy)
    frame[:] = (
        c00 * r00 + c01 * r10 + c02 * r20,
        c00 * r01 + c01 * r11 + c02 * r21,
        c00 * r02 + c01 * r12 + c02 * r22,
        c10 * r00 + c11 * r10 + c12 * r20,
        c10 * r01 + c11 * r11 + c12 * r21,
        c10 * r02 + c11 * r12 + c12 * r22,
        c20 * r00 + c21 * r10 + c22 * r20,
        c20 * r01 + c21 * r11 + c22 * r21,
        c20 * r02 + c21 * r12 + c22 * r22,
    )


def maneuver_setpoints(action: int, limits: Sequence[float]) -> tuple[float, float, float]:
    """Commanded ``(n_x, n_z, p)``, NaN = trimmed; as :func:`envs.maneuvers.maneuver_setpoints`."""
    nx = nz = math.nan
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
        raise ValueError(f"maneuver action must be in 0..{N_ACTIONS - 1}, got {action}")
    return nx, nz, p


def frame_law_controls(
    nx_set: float,
    nz_set: float,
    p_set: float,
    v: float,
    frame: Sequence[float],
    limits: Sequence[float],
    g: float,
    h: float = 0.0,
) -> tuple[float, float, float]:
    """The law read off a frame; as :func:`envs.maneuvers.frame_law_controls`."""
    sg = -float(frame[6])
    cg_sq = float(frame[0]) ** 2 + float(frame[3]) ** 2
    c22 = float(frame[8])
    nx = min(max(sg, limits[LIM_NX_MIN]), limits[LIM_NX_MAX]) if math.isnan(nx_set) else nx_set
    edge = limits[LIM_NZ_MAX] if cg_sq > 0.0 else 0.0  # knife edge (or exactly vertical)
    ratio = cg_sq / c22 if c22 != 0.0 else edge
    nz = min(max(ratio, limits[LIM_NZ_MIN]), limits[LIM_NZ_MAX]) if math.isnan(nz_set) else nz_set
    nx, nz = energy_controls(nx_set, nx, nz, sg, h, v, limits)
    hold = 0.0
    if limits[LIM_BANK_HOLD] != 0.0:
        tilt = float(frame[7]) * sg / max(cg_sq, COS_GAMMA_FLOOR_SQ) * (g / max(v, V_FLOOR))
        hold = nz * tilt
    p_max = limits[LIM_P_MAX]
    p = min(max(p_set - hold, -p_max), p_max)
    return nx, nz, p


def frame_controls(
    action: int, v: float, frame: Sequence[float], limits: Sequence[float], g: float = G,
    h: float = 0.0,
) -> tuple[float, float, float]:
    """``(n_x, n_z, p)`` read off a velocity frame; as :func:`envs.maneuvers.frame_controls`."""
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    return frame_law_controls(nx_set, nz_set, p_set, v, frame, limits, g, h)


def frame_law_step(
    state: MutableSequence[float],
    frame: MutableSequence[float],
    nx_set: float,
    nz_set: float,
    p_set: float,
    limits: Sequence[float],
    dt: float,
    g: float,
) -> None:
    """One step with setpoints on a carried frame; as :func:`envs.maneuvers.frame_law_step`."""
    nx, nz, p = frame_law_controls(nx_set, nz_set, p_set, float(state[V]), frame, limits, g,
                                   float(state[H]))
    frame_step(state, frame, nx, nz, p, dt, g, limits[LIM_V_MIN], limits[LIM_V_MAX])


def maneuver_frame_step(
    state: MutableSequence[float],
    frame: MutableSequence[float],
    action: int,
    limits: Sequence[float],
    dt: float,
    g: float,
) -> None:
    """One step of ``action`` on a carried frame; as :func:`envs.maneuvers.maneuver_frame_step`."""
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    frame_law_step(state, frame, nx_set, nz_set, p_set, limits, dt, g)


def _as_tuple(state: Sequence[float]) -> State:
    """Seven Python floats (numpy scalars are many times slower in ``math`` arithmetic)."""
    x, y, h, v, gamma, psi, mu = (float(value) for value in state)
    return (x, y, h, v, gamma, psi, mu)
