"""3-DOF point-mass aircraft dynamics in load-factor form (docs/reading.md §2), as numba kernels.

State ``float64[7]`` = ``[x, y, h, v, gamma, psi, mu]``: north, east, altitude up (m), speed
(m/s), flight-path angle, heading (0 = north, clockwise positive) and bank (positive = right
wing down), all angles in radians. Controls: axial load factor ``n_x``, normal load factor
``n_z`` (g) and roll rate ``p`` (rad/s). The equations of docs/reading.md §2::

    x' = v cos(gamma) cos(psi)     y' = v cos(gamma) sin(psi)     h' = v sin(gamma)
    v' = g (n_x - sin(gamma))
    gamma' = (g / v) (n_z cos(mu) - cos(gamma))
    psi'   = g n_z sin(mu) / (v cos(gamma))
    mu'    = p

Integration method (why not plain Euler on the three angles)
------------------------------------------------------------
(gamma, psi, mu) are Euler angles of the velocity frame; they are singular at gamma = ±90 deg,
where ``psi'`` divides by ``cos(gamma)`` -- exactly where a loop or a vertical climb goes.
Clipping gamma would forbid the vertical manoeuvres of the paper's Fig. 12. So one step:

1. position and speed take a forward-Euler step with the rates at the start of the step;
2. the velocity frame ``C`` (wind axes -> north-east-down) rotates by the body rates
   ``(p, q, r)`` held over the step, ``C <- C expm([w]x dt)`` (Rodrigues' formula): forward
   Euler on the rotation group, exact for constant rates, singularity free. The body rates
   that reproduce the equations above are ``q = g (n_z - cos gamma cos mu) / v`` (pitch) and
   ``r = g cos gamma sin mu / v`` (yaw); they give exactly the gamma' and psi' above.
3. (gamma, psi, mu) are read back from ``C`` with ``gamma`` in [-90, 90] deg and
   ``psi``, ``mu`` wrapped to [-pi, pi). Going over the top of a loop therefore re-expresses
   the attitude by itself: gamma -> ±pi - gamma, psi -> psi + pi, mu -> mu + pi (same
   velocity vector, same lift direction). Within 1e-9 rad of vertical, where heading and
   bank are not separately defined, the heading is kept and the bank takes the rest.

Interpretation: ``p`` is the roll rate about the velocity vector (what a pilot commands).
It equals the Euler bank rate mu' = p of docs/reading.md §2 whenever gamma = 0 or
``n_z sin mu = 0``;
elsewhere the Euler bank rate is ``p + g n_z sin(mu) tan(gamma) / v``, a term singular at the
vertical. The manoeuvre law (:mod:`envs.maneuvers`, switch ``bank_hold`` of the aircraft
config) adds the opposite of that term to its roll command, within the roll-rate limit, so the
game flies the bank equation mu' = p (docs/reading.md §2) away from the vertical and stays
finite through it.

Rodrigues' coefficients ``sin(t)/t`` and ``(1 - cos t)/t^2`` use their Taylor series for the
small rotation of a 100 Hz step (:func:`rotation_coefficients`). Inside a decision the game
carries the frame ``C`` itself from step to step (:func:`frame_step`, with
:func:`frame_from_angles` and :func:`angles_from_frame` at the ends); :func:`euler_step` is
that step with the angle round trip, so one step of either gives the same numbers.

Speed: the model has no drag, so full n_x would accelerate without end.
:func:`euler_step_limited` holds the speed inside ``[v_min, v_max]`` after every step
(a saturation, as an engine and a stall would); the game uses it. :func:`euler_step` is the
bare model (rates use ``max(v, V_FLOOR)`` so they stay finite at v = 0).
"""

from __future__ import annotations

import math
import sys

import numpy as np
from numba import njit

from envs import layout
from envs.kernel_cache import refresh_stale_caches

# The state layout is envs.layout's (read here as envs.dynamics.* too).
from envs.layout import GAMMA, MU, PSI, STATE_SIZE, H, V, X, Y

# Control layout.
NX = 0
NZ = 1
P = 2
CONTROL_SIZE = 3

G = 9.80665  # standard gravity, m/s^2
DT = 0.01  # physics step of the game (100 Hz), s
V_FLOOR = 1.0  # m/s, lower bound of the speed used in the rate denominators
GIMBAL_EPS = 1e-9  # |cos(gamma)| below which heading and bank are not separately defined
TWO_PI = 2.0 * math.pi
FRAME_SIZE = 9  # the velocity frame, row-major (see frame_from_angles)
# Rodrigues' coefficients: below this squared rotation angle their Taylor series are used.
ROTATION_SERIES_MAX = 1e-3
SERIES_A1 = -1.0 / 6.0  # sin(t)/t = 1 + A1 t^2 + A2 t^4 + A3 t^6 + O(t^8)
SERIES_A2 = 1.0 / 120.0
SERIES_A3 = -1.0 / 5040.0
SERIES_B1 = -1.0 / 24.0  # (1 - cos t)/t^2 = 1/2 + B1 t^2 + B2 t^4 + B3 t^6 + O(t^8)
SERIES_B2 = 1.0 / 720.0
SERIES_B3 = -1.0 / 40320.0


@njit(cache=True, fastmath=False)
def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to [-pi, pi)."""
    wrapped = angle - TWO_PI * math.floor((angle + math.pi) / TWO_PI)
    if wrapped >= math.pi:
        wrapped -= TWO_PI
    return wrapped


@njit(cache=True, inline="always")
def rotation_coefficients(theta_sq: float) -> tuple[float, float]:
    """``(sin(t) / t, (1 - cos(t)) / t^2)`` of Rodrigues' formula, ``theta_sq = t^2``.

    Below ``ROTATION_SERIES_MAX`` (every 100 Hz step of the game) their Taylor series to
    ``t^6``, whose truncation error (< 3e-18) is below double rounding; above it the closed
    forms (the experts' coarse look-ahead steps).
    """
    if theta_sq < ROTATION_SERIES_MAX:
        a = 1.0 + theta_sq * (SERIES_A1 + theta_sq * (SERIES_A2 + theta_sq * SERIES_A3))
        b = 0.5 + theta_sq * (SERIES_B1 + theta_sq * (SERIES_B2 + theta_sq * SERIES_B3))
        return a, b
    theta = math.sqrt(theta_sq)
    half_sin = math.sin(0.5 * theta)
    return math.sin(theta) / theta, 2.0 * half_sin * half_sin / theta_sq


# ---------------------------------------------------------------------------------------
# The velocity frame carried across steps.
#
# Within one decision the game integrates the velocity frame itself, as 9 floats
# ``frame[3 * i + j] = C[i, j]`` (wind axes -> north-east-down, C = Rz(psi) Ry(gamma) Rx(mu)),
# and reads the angles back only when they are needed (sensor frames, the end of the
# decision): a step then costs no trigonometry. Built from the state's angles
# (:func:`frame_from_angles`), one :func:`frame_step` followed by :func:`angles_from_frame`
# is :func:`euler_step_limited` operation for operation.
# ---------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def frame_from_angles(gamma: float, psi: float, mu: float, frame: np.ndarray) -> None:
    """Write the velocity frame of ``(gamma, psi, mu)`` into ``frame`` (float64[9])."""
    cg = math.cos(gamma)
    sg = math.sin(gamma)
    cp = math.cos(psi)
    sp = math.sin(psi)
    cm = math.cos(mu)
    sm = math.sin(mu)
    frame[0] = cp * cg
    frame[1] = cp * sg * sm - sp * cm
    frame[2] = cp * sg * cm + sp * sm
    frame[3] = sp * cg
    frame[4] = sp * sg * sm + cp * cm
    frame[5] = sp * sg * cm - cp * sm
    frame[6] = -sg
    frame[7] = cg * sm
    frame[8] = cg * cm


@njit(cache=True, inline="always")
def angles_from_frame(frame: np.ndarray, state: np.ndarray) -> None:
    """Write ``frame``'s ``(gamma, psi, mu)`` into ``state``; near vertical ``psi`` is kept."""
    n00 = frame[0]
    n10 = frame[3]
    n20 = frame[6]
    horizontal = math.sqrt(n00 * n00 + n10 * n10)
    state[GAMMA] = math.atan2(-n20, horizontal)
    if horizontal > GIMBAL_EPS:
        state[PSI] = wrap_angle(math.atan2(n10, n00))
        state[MU] = wrap_angle(math.atan2(frame[7], frame[8]))
    else:
        psi = state[PSI]
        state[PSI] = wrap_angle(psi)
        if n20 < 0.0:
            state[MU] = wrap_angle(math.atan2(frame[1], frame[4]) + psi)
        else:
            state[MU] = wrap_angle(math.atan2(-frame[1], frame[4]) - psi)


@njit(cache=True, inline="always")
def frame_step(
    state: np.ndarray,
    frame: np.ndarray,
    nx: float,
    nz: float,
    p: float,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """One step of position and speed (in ``state``) and of the velocity ``frame``.

    The angles in ``state`` are left as they were: :func:`angles_from_frame` reads them.
    The speed is held inside ``[v_min, v_max]`` as by :func:`euler_step_limited`.
    """
    v = state[V]
    v_rate = v if v > V_FLOOR else V_FLOOR
    c00 = frame[0]
    c01 = frame[1]
    c02 = frame[2]
    c10 = frame[3]
    c11 = frame[4]
    c12 = frame[5]
    c20 = frame[6]
    c21 = frame[7]
    c22 = frame[8]
    sg = -c20

    state[X] = state[X] + v * c00 * dt
    state[Y] = state[Y] + v * c10 * dt
    state[H] = state[H] + v * sg * dt
    speed = v + g * (nx - sg) * dt
    if speed < v_min:
        speed = v_min
    elif speed > v_max:
        speed = v_max
    state[V] = speed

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

    frame[0] = c00 * r00 + c01 * r10 + c02 * r20
    frame[1] = c00 * r01 + c01 * r11 + c02 * r21
    frame[2] = c00 * r02 + c01 * r12 + c02 * r22
    frame[3] = c10 * r00 + c11 * r10 + c12 * r20
    frame[4] = c10 * r01 + c11 * r11 + c12 * r21
    frame[5] = c10 * r02 + c11 * r12 + c12 * r22
    frame[6] = c20 * r00 + c21 * r10 + c22 * r20
    frame[7] = c20 * r01 + c21 * r11 + c22 * r21
    frame[8] = c20 * r02 + c21 * r12 + c22 * r22


@njit(cache=True, fastmath=False)
def euler_step(state: np.ndarray, nx: float, nz: float, p: float, dt: float, g: float) -> None:
    """Advance ``state`` (float64[7]) in place by one step of length ``dt`` (see module doc).

    The frame of the state's angles takes one :func:`frame_step` (speed unbounded) and the
    angles are read back: the single implementation of the step, also the game's.
    """
    frame = np.empty(FRAME_SIZE)
    frame_from_angles(state[GAMMA], state[PSI], state[MU], frame)
    frame_step(state, frame, nx, nz, p, dt, g, -math.inf, math.inf)
    angles_from_frame(frame, state)


@njit(cache=True, fastmath=False)
def clamp_speed(state: np.ndarray, v_min: float, v_max: float) -> None:
    """Hold the speed of ``state`` inside ``[v_min, v_max]`` (in place)."""
    if state[V] < v_min:
        state[V] = v_min
    elif state[V] > v_max:
        state[V] = v_max


@njit(cache=True, fastmath=False)
def euler_step_limited(
    state: np.ndarray,
    nx: float,
    nz: float,
    p: float,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """:func:`euler_step`, then the speed saturated to ``[v_min, v_max]`` (the game's step)."""
    euler_step(state, nx, nz, p, dt, g)
    clamp_speed(state, v_min, v_max)


@njit(cache=True, fastmath=False)
def _propagate_inplace(
    state: np.ndarray,
    nx: float,
    nz: float,
    p: float,
    steps: int,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """``steps`` physics steps with fixed controls, speed limited to ``[v_min, v_max]``."""
    for _ in range(steps):
        euler_step(state, nx, nz, p, dt, g)
        clamp_speed(state, v_min, v_max)


@njit(cache=True, fastmath=False)
def _propagate_batch_inplace(
    states: np.ndarray,
    controls: np.ndarray,
    steps: int,
    dt: float,
    g: float,
    v_min: float,
    v_max: float,
) -> None:
    """Row ``i`` of ``states`` (N, 7) flown for ``steps`` steps with controls row ``i``."""
    for i in range(states.shape[0]):
        _propagate_inplace(
            states[i],
            controls[i, NX],
            controls[i, NZ],
            controls[i, P],
            steps,
            dt,
            g,
            v_min,
            v_max,
        )


def _check_steps(steps: int) -> int:
    """``steps`` as a non-negative int, or a clear error."""
    if isinstance(steps, bool) or int(steps) != steps or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    return int(steps)


def _speed_bounds(speed_range: tuple[float, float] | None) -> tuple[float, float]:
    """``(v_min, v_max)``; no range means no saturation."""
    if speed_range is None:
        return -math.inf, math.inf
    v_min, v_max = (float(v) for v in speed_range)
    if not v_min < v_max:
        raise ValueError(
            f"speed_range must be (v_min, v_max) with v_min < v_max, got {speed_range}"
        )
    return v_min, v_max


def propagate(
    state: np.ndarray,
    controls: np.ndarray,
    steps: int,
    dt: float = DT,
    *,
    g: float = G,
    speed_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """State after ``steps`` physics steps with fixed controls ``[n_x, n_z, p]``.

    Pure: returns a new ``float64[7]`` array and leaves ``state`` untouched. With
    ``speed_range=(v_min, v_max)`` the speed is saturated after every step as in the game.
    """
    out = np.array(state, dtype=np.float64).copy()
    ctrl = np.asarray(controls, dtype=np.float64)
    if out.shape != (STATE_SIZE,) or ctrl.shape != (CONTROL_SIZE,):
        raise ValueError(
            f"state must have shape ({STATE_SIZE},) and controls ({CONTROL_SIZE},), got "
            f"{out.shape} and {ctrl.shape}"
        )
    v_min, v_max = _speed_bounds(speed_range)
    _propagate_inplace(
        out, ctrl[NX], ctrl[NZ], ctrl[P], _check_steps(steps), float(dt), float(g), v_min, v_max
    )
    return out


def propagate_batch(
    states: np.ndarray,
    controls: np.ndarray,
    steps: int,
    dt: float = DT,
    *,
    g: float = G,
    speed_range: tuple[float, float] | None = None,
) -> np.ndarray:
    """:func:`propagate` for ``(N, 7)`` states; ``controls`` is ``(N, 3)`` or one ``(3,)`` row."""
    out = np.array(states, dtype=np.float64).copy()
    if out.ndim != 2 or out.shape[1] != STATE_SIZE:
        raise ValueError(f"states must have shape (N, {STATE_SIZE}), got {out.shape}")
    ctrl = np.asarray(controls, dtype=np.float64)
    if ctrl.shape == (CONTROL_SIZE,):
        ctrl = np.broadcast_to(ctrl, (out.shape[0], CONTROL_SIZE))
    if ctrl.shape != (out.shape[0], CONTROL_SIZE):
        raise ValueError(
            f"controls must have shape ({CONTROL_SIZE},) or ({out.shape[0]}, {CONTROL_SIZE}), "
            f"got {ctrl.shape}"
        )
    v_min, v_max = _speed_bounds(speed_range)
    _propagate_batch_inplace(
        out, np.ascontiguousarray(ctrl), _check_steps(steps), float(dt), float(g), v_min, v_max
    )
    return out


# The kernels read envs.layout's indices as compile-time constants and numba checks only this
# file: drop their cached machine code when the layout changed (see envs.kernel_cache).
refresh_stale_caches("dynamics", (sys.modules[__name__],), (sys.modules[__name__], layout))
