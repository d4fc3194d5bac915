"""The game rules as kernels: one decision of N rounds, and the reset of chosen rounds.

Written once and run two ways (:func:`build_kernels`): compiled by numba (the default
backend) or, for the ``"python"`` backend, as the same source executed by the interpreter
with the plain-Python reference dynamics (:mod:`envs.dynamics_reference`) and plain twins of
every helper kernel (:mod:`envs.pure_python`). Nothing here knows about reinforcement
learning: it flies, senses, shoots and keeps score.

One physics step of one round, in order:

1. each side's manoeuvre control law gives ``(n_x, n_z, p)`` from its current state and
   the action it holds; one Euler step with the speed held in the aircraft's range;
2. the clock advances and the true states enter the latency ring buffer;
3. sensors (:mod:`envs.sensors`): a frame that arrives reports the opponent as it was
   ``latency`` ago, with noise when enabled;
4. weapon zones on the true geometry, both sides at once: ``min_range <= d <= range`` and
   ATA <= cone (and HCA <= the zone's aspect limit, when it has one) held for ``dwell``
   steps scores a hit (1 health); the weapon is then cold for
   ``cooldown`` steps before a new dwell may start;
5. end conditions: a side at 0 health or below the hard deck loses; both on the same step is
   a draw; range beyond the escape range is a draw ("disengaged").

After the last physics step of the decision the time limit is checked (a draw by
truncation) and red's reward computed (:mod:`envs.reward`). Rounds already over are left
untouched.

How a decision is computed (the rules above are unchanged by it): each aircraft's velocity
frame is built from its angles once, integrated directly through the physics steps
(:func:`envs.maneuvers.frame_law_step`: no trigonometry per step) and read back into angles
only where angles are read: at the end of the decision, every step when the latency buffer
is on, at each sensor frame when noise is on. A noise-free frame without latency is a plain
copy of the opponent, and nothing reads a sensor frame during the decision, so such a frame
keeps the opponent's velocity frame (:func:`take_frame`) and its angles are read back once,
after the loop. The weapon test uses the frames' velocity directions. Counters, health and
sensor countdowns live in locals during the decision.

Array layouts (round axis first; sizes and rows are :mod:`envs.layout`'s): ``state`` and
``sensed`` (N, 2, STATE_SIZE); ``clock`` (N, K_SIZE); ``counters`` (N, C_SIZE) int64; ``done``
(N,) bool; ``rng`` (N,) uint64; ``history`` (N, slots, 2, STATE_SIZE). Outputs: ``out_f``
(F_SIZE, N), ``out_i`` (I_SIZE, N), ``out_b`` (B_SIZE, N).
All parameters travel in one float64 vector (:func:`pack_params`, layout ``GP_*`` then the
aircraft limits, reward and sensor blocks at ``OFF_*``).

Numba's on-disk cache (``cache=True``) checks only the file of the function it compiled, so
at import these kernels and the helper kernels they inline drop their cached machine code
whenever any source they are built from changed (:mod:`envs.kernel_cache`).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from typing import Any, NamedTuple

import numba
import numpy as np

from envs import (
    aircraft,
    dynamics,
    dynamics_reference,
    geometry,
    layout,
    maneuvers,
    observation,
    outcomes,
    reward,
    rng,
    sensors,
)
from envs.aircraft import LIM_HARD_DECK, LIM_V_MAX, LIM_V_MIN, N_LIMITS, AircraftLimits
from envs.dynamics import FRAME_SIZE, G, angles_from_frame, frame_from_angles
from envs.geometry import range_m, relative_geometry
from envs.kernel_cache import refresh_stale_caches
from envs.layout import (  # the block sizes are also read as envs.core_kernels.*_SIZE
    B_SIZE,  # noqa: F401
    B_TERMINATED,
    B_TRUNCATED,
    C_COOLDOWN,
    C_DWELL,
    C_HEALTH,
    C_OUTCOME,
    C_REASON,
    C_SIZE,
    C_STEP,
    F_AA,
    F_ATA,
    F_RANGE,
    F_REWARD,
    F_SIZE,  # noqa: F401
    F_TERMS,
    GAMMA,
    I_HITS,
    I_OUTCOME,
    I_REASON,
    I_SIZE,  # noqa: F401
    K_LAST_HIT,
    K_NEXT_FRAME,
    K_SIZE,  # noqa: F401
    K_TIME,
    MU,
    N_ACTIONS,
    N_REWARD_TERMS,
    PSI,
    STATE_SIZE,
    H,
    V,
    X,
    Y,
)
from envs.maneuvers import frame_law_step, maneuver_setpoints
from envs.observation import observe_batch
from envs.outcomes import (
    BLUE_WIN,
    DRAW,
    ONGOING,
    REASON_BOTH_CRASHED,
    REASON_CRASH,
    REASON_DISENGAGED,
    REASON_KILL,
    REASON_MUTUAL_KILL,
    REASON_ONGOING,
    REASON_TIMEOUT,
    RED_WIN,
)
from envs.pure_python import plain_functions
from envs.reward import N_REWARD_PARAMS, red_reward, reward_params
from envs.rng import next_in_range
from envs.scenario import Scenario
from envs.sensors import (
    ARRIVAL_TOLERANCE_S,
    N_SENSOR_PARAMS,
    SEN_FRAMES_ON,
    SEN_INTERVAL_HIGH,
    SEN_INTERVAL_LOW,
    SEN_LAG_STEPS,
    SEN_NOISE_ON,
    first_interval,
    read_frame,
    sense,
    sensor_params,
)

# Game parameters (head of the parameter vector).
GP_DT = 0
GP_STEPS = 1
GP_MAX_TIME = 2
GP_ESCAPE = 3
GP_ZONE_RANGE = 4
GP_ZONE_MIN_RANGE = 5
GP_ZONE_CONE = 6
GP_DWELL_STEPS = 7
GP_COOLDOWN_STEPS = 8
GP_GRAVITY = 9
GP_RANDOMIZE = 10
GP_RAND_POSITION = 11
GP_RAND_ALTITUDE = 12
GP_RAND_HEADING = 13
GP_RAND_SPEED = 14
GP_ZONE_COS_ASPECT = 15  # cos of the largest HCA a hit allows; below -1 when unlimited
GP_HEALTH = 16  # red, blue
GP_INITIAL = 18  # red state, blue state
N_GAME_PARAMS = GP_INITIAL + 2 * STATE_SIZE
OFF_LIMITS = N_GAME_PARAMS
OFF_REWARD = OFF_LIMITS + N_LIMITS
OFF_SENSOR = OFF_REWARD + N_REWARD_PARAMS
N_PARAMS = OFF_SENSOR + N_SENSOR_PARAMS

TIME_TOLERANCE_S = 1e-9
_BAD_ACTIONS = f"actions must be manoeuvres 0..{N_ACTIONS - 1}"


def pack_params(scenario: Scenario, limits: AircraftLimits) -> np.ndarray:
    """Every number the kernels need, in one float64 vector."""
    timing = scenario.timing
    zone = scenario.weapon_zone.zone
    dt = timing.physics_dt_s
    params = np.zeros(N_PARAMS)
    params[GP_DT] = dt
    params[GP_STEPS] = timing.physics_steps_per_decision
    params[GP_MAX_TIME] = timing.max_time_s
    params[GP_ESCAPE] = scenario.escape_range_m
    params[GP_ZONE_RANGE] = zone.range_m
    params[GP_ZONE_MIN_RANGE] = zone.min_range_m
    params[GP_ZONE_CONE] = math.radians(zone.cone_deg)
    aspect = zone.aspect_max_deg
    params[GP_ZONE_COS_ASPECT] = -2.0 if aspect is None else math.cos(math.radians(aspect))
    params[GP_DWELL_STEPS] = max(1, int(round(zone.dwell_s / dt)))
    params[GP_COOLDOWN_STEPS] = int(round(zone.cooldown_s / dt))
    params[GP_GRAVITY] = G
    shake = scenario.randomize
    params[GP_RANDOMIZE] = 1.0 if shake.enabled else 0.0
    params[GP_RAND_POSITION] = shake.position_m
    params[GP_RAND_ALTITUDE] = shake.altitude_m
    params[GP_RAND_HEADING] = math.radians(shake.heading_deg)
    params[GP_RAND_SPEED] = shake.speed_mps
    params[GP_HEALTH : GP_HEALTH + 2] = scenario.initial_health()
    params[GP_INITIAL : GP_INITIAL + 2 * STATE_SIZE] = scenario.initial_states().ravel()
    params[OFF_LIMITS : OFF_LIMITS + N_LIMITS] = limits.as_array()
    params[OFF_REWARD : OFF_REWARD + N_REWARD_PARAMS] = reward_params(
        scenario.reward, timing.decision_period_s
    )
    params[OFF_SENSOR : OFF_SENSOR + N_SENSOR_PARAMS] = sensor_params(scenario.sensors, dt)
    return params


@numba.njit(cache=True, inline="always")
def update_weapon(
    dwell: int, cooldown: int, in_zone: bool, dwell_steps: int, cooldown_steps: int
) -> tuple[int, int, bool]:
    """One physics step of a weapon: ``(dwell, cooldown, hit)`` after it.

    ``dwell`` counts consecutive steps with the target in the zone, ``cooldown`` the steps
    left before the weapon is ready again; a hit restarts the dwell and starts the cooldown.
    """
    if cooldown > 0:
        return 0, cooldown - 1, False
    if not in_zone:
        return 0, cooldown, False
    dwell += 1
    if dwell < dwell_steps:
        return dwell, cooldown, False
    return 0, cooldown_steps, True


@numba.njit(cache=True, inline="always")
def judge(
    red_altitude: float,
    blue_altitude: float,
    red_health: int,
    blue_health: int,
    squared_range: float,
    deck: float,
    escape: float,
) -> tuple[int, int]:
    """``(outcome, reason)`` after a physics step: losses first, then separation."""
    red_crashed = red_altitude < deck
    blue_crashed = blue_altitude < deck
    red_killed = red_health <= 0
    blue_killed = blue_health <= 0
    red_lost = red_crashed or red_killed
    blue_lost = blue_crashed or blue_killed
    if red_lost and blue_lost:
        if red_crashed and blue_crashed:
            return DRAW, REASON_BOTH_CRASHED
        return DRAW, REASON_MUTUAL_KILL
    if red_lost:
        return BLUE_WIN, REASON_KILL if red_killed else REASON_CRASH
    if blue_lost:
        return RED_WIN, REASON_KILL if blue_killed else REASON_CRASH
    if squared_range > escape * escape:
        return DRAW, REASON_DISENGAGED
    return ONGOING, REASON_ONGOING


@numba.njit(cache=True, inline="always")
def frame_along(frame: np.ndarray, dx: float, dy: float, dz: float) -> float:
    """Component of ``(dx, dy, dz)`` (north, east, up) along a velocity frame's direction.

    The frame's first column is the velocity direction in north-east-down axes; this is
    :func:`envs.geometry.along_velocity` for an aircraft whose angles have not been read back.
    """
    return frame[0] * dx + frame[3] * dy - frame[6] * dz


@numba.njit(cache=True, inline="always")
def take_frame(
    reported: np.ndarray, reported_frame: np.ndarray, out: np.ndarray, out_frame: np.ndarray
) -> None:
    """A noise-free sensor frame of ``reported`` whose angles are read back later.

    Position and speed go into ``out`` (with the heading, which
    :func:`envs.dynamics.angles_from_frame` keeps at the vertical), the velocity frame into
    ``out_frame``; ``angles_from_frame(out_frame, out)`` completes ``out``.
    """
    for k in range(V + 1):  # x, y, h, v
        out[k] = reported[k]
    out[PSI] = reported[PSI]
    for k in range(FRAME_SIZE):
        out_frame[k] = reported_frame[k]


@numba.njit(cache=True)
def write_posture(state: np.ndarray, out_f: np.ndarray, n: int) -> tuple[float, float, float]:
    """Range and both sides' ATA/AA (degrees) into the outputs; returns (d, ATA_r, AA_r)."""
    distance, red_ata, red_aa, _ = relative_geometry(state[0], state[1])
    _, blue_ata, blue_aa, _ = relative_geometry(state[1], state[0])
    out_f[F_RANGE, n] = distance
    out_f[F_ATA, n] = math.degrees(red_ata)
    out_f[F_ATA + 1, n] = math.degrees(blue_ata)
    out_f[F_AA, n] = math.degrees(red_aa)
    out_f[F_AA + 1, n] = math.degrees(blue_aa)
    return distance, red_ata, red_aa


@numba.njit(cache=True)
def advance_round(
    params: np.ndarray,
    n: int,
    red_action: int,
    blue_action: int,
    state: np.ndarray,
    sensed: np.ndarray,
    clock: np.ndarray,
    counters: np.ndarray,
    rng_states: np.ndarray,
    history: np.ndarray,
    frames: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
) -> bool:
    """Fly round ``n`` through one decision (``state`` etc. are its rows); True when it ends."""
    limits = params[OFF_LIMITS : OFF_LIMITS + N_LIMITS]
    sensor_p = params[OFF_SENSOR : OFF_SENSOR + N_SENSOR_PARAMS]
    dt = params[GP_DT]
    gravity = params[GP_GRAVITY]
    zone_max_sq = params[GP_ZONE_RANGE] ** 2
    zone_min_sq = params[GP_ZONE_MIN_RANGE] ** 2
    cos_cone = math.cos(params[GP_ZONE_CONE])
    cos_aspect = params[GP_ZONE_COS_ASPECT]
    dwell_steps = int(params[GP_DWELL_STEPS])
    cooldown_steps = int(params[GP_COOLDOWN_STEPS])
    deck = limits[LIM_HARD_DECK]
    escape = params[GP_ESCAPE]
    slots = history.shape[0]
    lag = int(sensor_p[SEN_LAG_STEPS])
    range_before = range_m(state[0], state[1])
    red_speed_before = state[0, V]
    outcome = ONGOING
    reason = REASON_ONGOING
    # The velocity frames are integrated directly (envs.dynamics, "The velocity frame carried
    # across steps"); the angles in ``state`` are read back only where something reads them.
    red_frame = frames[0]
    blue_frame = frames[1]
    red_view = frames[2]  # the frame of blue in red's latest sensor frame, and vice versa
    blue_view = frames[3]
    frame_from_angles(state[0, GAMMA], state[0, PSI], state[0, MU], red_frame)
    frame_from_angles(state[1, GAMMA], state[1, PSI], state[1, MU], blue_frame)
    red_nx, red_nz, red_p = maneuver_setpoints(red_action, limits)
    blue_nx, blue_nz, blue_p = maneuver_setpoints(blue_action, limits)
    countdown = clock[K_NEXT_FRAME : K_NEXT_FRAME + 2]
    # Without latency, noise or always-on frames a sensor frame is a plain copy of the
    # opponent, and nothing reads ``sensed`` during a decision: the copy keeps the frame and
    # its angles are read back once, after the loop. Otherwise ``sense`` runs as written.
    frames_always = sensor_p[SEN_FRAMES_ON] == 0.0
    plain_copies = not frames_always and slots == 1 and sensor_p[SEN_NOISE_ON] == 0.0
    interval_low = sensor_p[SEN_INTERVAL_LOW]
    interval_high = sensor_p[SEN_INTERVAL_HIGH]
    red_saw = False
    blue_saw = False
    # Counters live in locals during the decision and go back to the arrays after it.
    step = counters[C_STEP]
    red_health = counters[C_HEALTH]
    blue_health = counters[C_HEALTH + 1]
    health_difference_before = red_health - blue_health
    red_dwell = counters[C_DWELL]
    blue_dwell = counters[C_DWELL + 1]
    red_cooldown = counters[C_COOLDOWN]
    blue_cooldown = counters[C_COOLDOWN + 1]
    red_hits = 0
    blue_hits = 0
    red_next = countdown[0]  # time left to each side's next sensor frame
    blue_next = countdown[1]
    for _ in range(int(params[GP_STEPS])):
        frame_law_step(state[0], red_frame, red_nx, red_nz, red_p, limits, dt, gravity)
        frame_law_step(state[1], blue_frame, blue_nx, blue_nz, blue_p, limits, dt, gravity)
        step += 1
        if not plain_copies:
            if slots > 1:  # the latency buffer holds every step's true states
                angles_from_frame(red_frame, state[0])
                angles_from_frame(blue_frame, state[1])
                slot = history[step % slots]
                for side in range(2):
                    for k in range(STATE_SIZE):
                        slot[side, k] = state[side, k]
                delayed = history[(step - lag) % slots]
            else:  # the angles of the aircraft that a frame arriving now reports
                if frames_always or red_next - dt <= ARRIVAL_TOLERANCE_S:
                    angles_from_frame(blue_frame, state[1])
                if frames_always or blue_next - dt <= ARRIVAL_TOLERANCE_S:
                    angles_from_frame(red_frame, state[0])
                delayed = state
            countdown[0] = red_next
            countdown[1] = blue_next
            sense(sensor_p, delayed, countdown, sensed, rng_states, n, dt)
            red_next = countdown[0]
            blue_next = countdown[1]
        else:  # sense's countdowns and draws, side by side; the copies keep the frames
            red_next -= dt
            if red_next <= ARRIVAL_TOLERANCE_S:
                red_next += next_in_range(rng_states, n, interval_low, interval_high)
                take_frame(state[1], blue_frame, sensed[0], red_view)
                red_saw = True
            blue_next -= dt
            if blue_next <= ARRIVAL_TOLERANCE_S:
                blue_next += next_in_range(rng_states, n, interval_low, interval_high)
                take_frame(state[0], red_frame, sensed[1], blue_view)
                blue_saw = True
        dx = state[1, X] - state[0, X]
        dy = state[1, Y] - state[0, Y]
        dz = state[1, H] - state[0, H]
        squared_range = dx * dx + dy * dy + dz * dz
        red_in_zone = False
        blue_in_zone = False
        if zone_min_sq <= squared_range <= zone_max_sq:  # angles only when they can matter
            threshold = cos_cone * math.sqrt(squared_range)  # ATA <= cone, as cosines
            red_in_zone = frame_along(red_frame, dx, dy, dz) >= threshold
            blue_in_zone = frame_along(blue_frame, -dx, -dy, -dz) >= threshold
            if cos_aspect >= -1.0 and (red_in_zone or blue_in_zone):
                # HCA <= aspect_max (the same for both sides): a rear-quarter zone
                aligned = (red_frame[0] * blue_frame[0] + red_frame[3] * blue_frame[3]
                           + red_frame[6] * blue_frame[6]) >= cos_aspect
                red_in_zone = red_in_zone and aligned
                blue_in_zone = blue_in_zone and aligned
        red_dwell, red_cooldown, red_hit = update_weapon(
            red_dwell, red_cooldown, red_in_zone, dwell_steps, cooldown_steps
        )
        blue_dwell, blue_cooldown, blue_hit = update_weapon(
            blue_dwell, blue_cooldown, blue_in_zone, dwell_steps, cooldown_steps
        )
        if red_hit:
            red_hits += 1
            if blue_health > 0:
                blue_health -= 1
            clock[K_LAST_HIT] = step * dt
        if blue_hit:
            blue_hits += 1
            if red_health > 0:
                red_health -= 1
            clock[K_LAST_HIT + 1] = step * dt
        outcome, reason = judge(
            state[0, H], state[1, H], red_health, blue_health, squared_range, deck, escape
        )
        if outcome != ONGOING:
            break
    countdown[0] = red_next
    countdown[1] = blue_next
    counters[C_STEP] = step
    clock[K_TIME] = step * dt  # a product, not a running sum: no drift over 30000 steps
    counters[C_HEALTH] = red_health
    counters[C_HEALTH + 1] = blue_health
    counters[C_DWELL] = red_dwell
    counters[C_DWELL + 1] = blue_dwell
    counters[C_COOLDOWN] = red_cooldown
    counters[C_COOLDOWN + 1] = blue_cooldown
    out_i[I_HITS, n] = red_hits
    out_i[I_HITS + 1, n] = blue_hits
    angles_from_frame(red_frame, state[0])
    angles_from_frame(blue_frame, state[1])
    if red_saw:
        angles_from_frame(red_view, sensed[0])
    if blue_saw:
        angles_from_frame(blue_view, sensed[1])
    if outcome == ONGOING and clock[K_TIME] >= params[GP_MAX_TIME] - TIME_TOLERANCE_S:
        outcome = DRAW
        reason = REASON_TIMEOUT
    counters[C_OUTCOME] = outcome
    counters[C_REASON] = reason
    range_after, red_ata, red_aa = write_posture(state, out_f, n)
    out_f[F_REWARD, n] = red_reward(
        params[OFF_REWARD : OFF_REWARD + N_REWARD_PARAMS],
        outcome,
        range_before,
        range_after,
        red_speed_before,
        red_ata,
        red_aa,
        state[0, V],
        state[1, V],
        counters[C_HEALTH],
        counters[C_HEALTH + 1],
        health_difference_before,
        red_hits,
        blue_hits,
        reason,
        out_f[F_TERMS : F_TERMS + N_REWARD_TERMS, n],
    )
    return outcome != ONGOING


@numba.njit(cache=True)
def decision_step(
    params: np.ndarray,
    red_action: np.ndarray,
    blue_action: np.ndarray,
    state: np.ndarray,
    sensed: np.ndarray,
    clock: np.ndarray,
    counters: np.ndarray,
    done: np.ndarray,
    rng_states: np.ndarray,
    history: np.ndarray,
    out_f: np.ndarray,
    out_i: np.ndarray,
    out_b: np.ndarray,
) -> None:
    """One decision of every round still going; finished rounds repeat their final status."""
    for n in range(state.shape[0]):
        if not done[n] and not (0 <= red_action[n] < N_ACTIONS and 0 <= blue_action[n] < N_ACTIONS):
            raise ValueError(_BAD_ACTIONS)
    frames = np.empty((4, FRAME_SIZE))  # scratch: a round's velocity frames and sensed ones
    for n in range(state.shape[0]):
        out_i[I_HITS, n] = 0
        out_i[I_HITS + 1, n] = 0
        out_b[B_TERMINATED, n] = False
        out_b[B_TRUNCATED, n] = False
        if done[n]:
            write_posture(state[n], out_f, n)
            out_f[F_REWARD, n] = 0.0
            for k in range(N_REWARD_TERMS):
                out_f[F_TERMS + k, n] = 0.0
        else:
            ended = advance_round(
                params, n, red_action[n], blue_action[n], state[n], sensed[n], clock[n],
                counters[n], rng_states, history[n], frames, out_f, out_i,
            )  # fmt: skip
            if ended:
                done[n] = True
                timeout = counters[n, C_REASON] == REASON_TIMEOUT
                out_b[B_TERMINATED, n] = not timeout
                out_b[B_TRUNCATED, n] = timeout
        out_i[I_OUTCOME, n] = counters[n, C_OUTCOME]
        out_i[I_REASON, n] = counters[n, C_REASON]


@numba.njit(cache=True)
def perturb_initial(params: np.ndarray, state: np.ndarray, rng_states: np.ndarray, n: int) -> None:
    """Uniform perturbation of both initial states (``randomize`` section), in place."""
    limits = params[OFF_LIMITS : OFF_LIMITS + N_LIMITS]
    for side in range(2):
        own = state[side]
        spread = params[GP_RAND_POSITION]
        own[X] += next_in_range(rng_states, n, -spread, spread)
        own[Y] += next_in_range(rng_states, n, -spread, spread)
        spread = params[GP_RAND_ALTITUDE]
        own[H] += next_in_range(rng_states, n, -spread, spread)
        spread = params[GP_RAND_SPEED]
        speed = own[V] + next_in_range(rng_states, n, -spread, spread)
        own[V] = min(max(speed, limits[LIM_V_MIN]), limits[LIM_V_MAX])
        spread = params[GP_RAND_HEADING]
        own[PSI] += next_in_range(rng_states, n, -spread, spread)


@numba.njit(cache=True)
def reset_rounds(
    params: np.ndarray,
    mask: np.ndarray,
    state: np.ndarray,
    sensed: np.ndarray,
    clock: np.ndarray,
    counters: np.ndarray,
    done: np.ndarray,
    rng_states: np.ndarray,
    history: np.ndarray,
) -> None:
    """Put the masked rounds at the scenario's start (their RNG states already seeded)."""
    sensor_p = params[OFF_SENSOR : OFF_SENSOR + N_SENSOR_PARAMS]
    for n in range(state.shape[0]):
        if not mask[n]:
            continue
        for side in range(2):
            for k in range(STATE_SIZE):
                state[n, side, k] = params[GP_INITIAL + STATE_SIZE * side + k]
        if params[GP_RANDOMIZE] != 0.0:
            perturb_initial(params, state[n], rng_states, n)
        for k in range(C_SIZE):
            counters[n, k] = 0
        counters[n, C_HEALTH] = int(params[GP_HEALTH])
        counters[n, C_HEALTH + 1] = int(params[GP_HEALTH + 1])
        clock[n, K_TIME] = 0.0
        for side in range(2):
            clock[n, K_LAST_HIT + side] = -1.0
        for slot in range(history.shape[1]):
            for side in range(2):
                for k in range(STATE_SIZE):
                    history[n, slot, side, k] = state[n, side, k]
        for side in range(2):
            read_frame(sensor_p, state[n, 1 - side], rng_states, n, sensed[n, side])
            clock[n, K_NEXT_FRAME + side] = first_interval(sensor_p, rng_states, n)
        done[n] = False


class Kernels(NamedTuple):
    """The entry points of one backend (numba dispatchers or plain functions)."""

    decision_step: Callable[..., None]
    reset_rounds: Callable[..., None]
    observe_batch: Callable[..., None]
    jit: bool


_KERNEL_NAMES = (
    "update_weapon",
    "frame_along",
    "take_frame",
    "judge",
    "write_posture",
    "advance_round",
    "decision_step",
    "perturb_initial",
    "reset_rounds",
)
_PLAIN_KERNELS: Kernels | None = None


def _plain_kernels() -> Kernels:
    """The rules as interpreted Python, on the reference dynamics (built once)."""
    rng_py = plain_functions(rng, ["next_uint64", "next_uniform", "next_normal", "next_in_range"])
    geometry_py = plain_functions(
        geometry, ["angle_between", "relative_geometry", "range_m", "along_velocity"]
    )
    sensors_py = plain_functions(sensors, ["read_frame", "first_interval", "sense"], {**rng_py})
    reward_py = plain_functions(reward, ["speed_reward", "red_reward"])
    observation_py = plain_functions(
        observation, ["observe", "observe_egocentric", "observe_batch"],
        {**geometry_py, "frame_from_angles": dynamics_reference.frame_from_angles},
    )
    overrides: dict[str, Any] = {
        **rng_py,
        **geometry_py,
        **sensors_py,
        **reward_py,
        **observation_py,
        "frame_from_angles": dynamics_reference.frame_from_angles,
        "angles_from_frame": dynamics_reference.angles_from_frame,
        "maneuver_setpoints": dynamics_reference.maneuver_setpoints,
        "frame_law_step": dynamics_reference.frame_law_step,
    }
    twins = plain_functions(sys.modules[__name__], _KERNEL_NAMES, overrides)
    return Kernels(
        twins["decision_step"], twins["reset_rounds"], observation_py["observe_batch"], jit=False
    )


def build_kernels(jit: bool) -> Kernels:
    """The numba-compiled kernels (``jit=True``) or their plain-Python twins."""
    global _PLAIN_KERNELS
    if jit:
        return Kernels(decision_step, reset_rounds, observe_batch, jit=True)
    if _PLAIN_KERNELS is None:
        _PLAIN_KERNELS = _plain_kernels()
    return _PLAIN_KERNELS


_KERNEL_MODULES = (sys.modules[__name__], sensors, reward, observation, geometry, rng)
refresh_stale_caches(
    "core_kernels",
    _KERNEL_MODULES,
    (*_KERNEL_MODULES, dynamics, maneuvers, aircraft, outcomes, layout),
)
