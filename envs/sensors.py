"""What each aircraft's sensor reports about its opponent (docs/reading.md §4).

Frames arrive at uniform random intervals in ``interval_s`` (the paper's ~5-10 Hz), drawn
from the round's own random stream. A frame shows the opponent as it was ``latency`` ago
(read from a short ring buffer of past true states kept by the core, one entry per physics
step) plus Gaussian noise when enabled. With frames disabled every physics step delivers a
frame. Parameters are packed by :func:`sensor_params` (layout ``SEN_*``). The per-step
kernels are inlined into the physics loop: a call per physics step and side costs more than
the work itself.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from envs.layout import GAMMA, STATE_SIZE, V
from envs.rng import next_in_range, next_normal
from envs.scenario import Sensors

SEN_FRAMES_ON = 0
SEN_INTERVAL_LOW = 1
SEN_INTERVAL_HIGH = 2
SEN_LAG_STEPS = 3
SEN_NOISE_ON = 4
SEN_POSITION_STD = 5
SEN_SPEED_STD = 6
SEN_ANGLE_STD = 7
N_SENSOR_PARAMS = 8
ARRIVAL_TOLERANCE_S = 1e-9  # absorbs the rounding of the countdown to the next frame


def latency_steps(sensors: Sensors, physics_dt_s: float) -> int:
    """How many physics steps old a frame is (0 when latency is off)."""
    if not sensors.latency.enabled:
        return 0
    return int(round(sensors.latency.seconds / physics_dt_s))


def sensor_params(sensors: Sensors, physics_dt_s: float) -> np.ndarray:
    """The sensors section of a scenario packed for the kernels below."""
    params = np.zeros(N_SENSOR_PARAMS)
    params[SEN_FRAMES_ON] = 1.0 if sensors.frames.enabled else 0.0
    params[SEN_INTERVAL_LOW], params[SEN_INTERVAL_HIGH] = sensors.frames.interval_s
    params[SEN_LAG_STEPS] = latency_steps(sensors, physics_dt_s)
    if sensors.noise.enabled:
        params[SEN_NOISE_ON] = 1.0
        params[SEN_POSITION_STD] = sensors.noise.position_m
        params[SEN_SPEED_STD] = sensors.noise.speed_mps
        params[SEN_ANGLE_STD] = math.radians(sensors.noise.angle_deg)
    return params


@numba.njit(cache=True, inline="always")
def read_frame(
    params: np.ndarray, reported: np.ndarray, rng: np.ndarray, n: int, out: np.ndarray
) -> None:
    """Copy the ``reported`` opponent state into ``out``, with noise drawn from round ``n``."""
    for k in range(STATE_SIZE):
        out[k] = reported[k]
    if params[SEN_NOISE_ON] != 0.0:
        for k in range(V):  # x, y, h
            out[k] += params[SEN_POSITION_STD] * next_normal(rng, n)
        out[V] += params[SEN_SPEED_STD] * next_normal(rng, n)
        for k in range(GAMMA, STATE_SIZE):  # gamma, psi, mu
            out[k] += params[SEN_ANGLE_STD] * next_normal(rng, n)


@numba.njit(cache=True)
def first_interval(params: np.ndarray, rng: np.ndarray, n: int) -> float:
    """Time from reset to the first frame after the one taken at reset."""
    if params[SEN_FRAMES_ON] == 0.0:
        return 0.0
    return next_in_range(rng, n, params[SEN_INTERVAL_LOW], params[SEN_INTERVAL_HIGH])


@numba.njit(cache=True, inline="always")
def sense(
    params: np.ndarray,
    delayed: np.ndarray,
    countdown: np.ndarray,
    sensed: np.ndarray,
    rng: np.ndarray,
    n: int,
    dt: float,
) -> None:
    """One physics step of both sensors of round ``n``.

    ``delayed`` (2, 7) holds the true states ``latency`` ago, ``countdown`` (2,) the time
    left to each side's next frame, ``sensed`` (2, 7) each side's latest frame of its
    opponent (row ``s`` describes side ``1 - s``).
    """
    for side in range(2):
        if params[SEN_FRAMES_ON] != 0.0:
            countdown[side] -= dt
            if countdown[side] > ARRIVAL_TOLERANCE_S:
                continue
            countdown[side] += next_in_range(
                rng, n, params[SEN_INTERVAL_LOW], params[SEN_INTERVAL_HIGH]
            )
        read_frame(params, delayed[1 - side], rng, n, sensed[side])
