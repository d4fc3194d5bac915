"""The experts' decision rules as numba kernels, batched over rounds.

Every rule is a pure function of the deciding aircraft's own true state, its latest sensor
frame of the opponent (position, speed, flight-path angle and heading; the frame's bank
slot is never read), a per-round behaviour mode and a per-round RNG state. The look-ahead
experts fly each of the 7 manoeuvres for the 1 s decision with the real manoeuvre control
law and dynamics on a coarse internal step, then hold trim for 2 s (so that a roll is
valued by the turn it sets up), fly the opponent straight ahead from its sensed state,
and pick the manoeuvre with the best advantage score for the current mode. The prediction
carries the aircraft's velocity frame (:func:`envs.maneuvers.frame_law_step`), built once per
decision for all 7 candidates and scored directly (velocity and lift are its columns).
"""

from __future__ import annotations

import math
import sys

import numba as nb
import numpy as np

from envs import aircraft, dynamics, geometry, layout, maneuvers, rng
from envs.aircraft import LIM_HARD_DECK, LIM_NZ_MAX, LIM_P_MAX
from envs.dynamics import FRAME_SIZE, G, angles_from_frame, frame_from_angles
from envs.experts import geometry3d
from envs.experts import tuning as tn
from envs.experts.geometry3d import (
    perpendicular_alignment,
    velocity_unit,
)
from envs.geometry import angle_between
from envs.kernel_cache import refresh_stale_caches
from envs.layout import GAMMA, MU, N_ACTIONS, PSI, STATE_SIZE, STEADY, H, V, X, Y
from envs.maneuvers import frame_law_step, maneuver_setpoints
from envs.rng import next_uniform

# expert kinds (index into EXPERT_NAMES)
STRAIGHT, RANDOM, PURSUIT_KIND, EVADE_KIND, EXPERT_KIND = range(5)
# best_action's scratch: predicted state, its frame, own frame, the opponent's direction and
# position (no allocation per decision)
SCRATCH_FRAME = STATE_SIZE
SCRATCH_OWN_FRAME = SCRATCH_FRAME + FRAME_SIZE
SCRATCH_OPP = SCRATCH_OWN_FRAME + 9
SCRATCH_SIZE = SCRATCH_OPP + 6


@nb.njit(cache=True, inline="always")
def predict_frame(
    action: int,
    own: np.ndarray,
    own_frame: np.ndarray,
    limits: np.ndarray,
    params: np.ndarray,
    out: np.ndarray,
    frame: np.ndarray,
) -> None:
    """:func:`predict_own` on the carried velocity frame (`own_frame`, built from `own`).

    Position and speed go into `out`, the attitude into `frame`; `out`'s angles are not set.
    The law is read off the frame (:func:`envs.maneuvers.frame_law_step`): no trigonometry
    per step beyond the rotation, and the frame is built once for all 7 candidates.
    """
    for k in range(out.shape[0]):
        out[k] = own[k]
    for k in range(FRAME_SIZE):
        frame[k] = own_frame[k]
    steps = max(1, int(round(params[tn.P_LOOK_S] / params[tn.P_SUB_DT])))
    dt = params[tn.P_LOOK_S] / steps
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    for _ in range(steps):
        frame_law_step(out, frame, nx_set, nz_set, p_set, limits, dt, G)
    hold_steps = int(round(params[tn.P_HOLD_S] / params[tn.P_HOLD_DT]))
    if hold_steps > 0:
        hold_dt = params[tn.P_HOLD_S] / hold_steps
        nx_set, nz_set, p_set = maneuver_setpoints(0, limits)
        for _ in range(hold_steps):
            frame_law_step(out, frame, nx_set, nz_set, p_set, limits, hold_dt, G)


@nb.njit(cache=True)
def predict_own(
    action: int, own: np.ndarray, limits: np.ndarray, params: np.ndarray, out: np.ndarray
) -> None:
    """Fly `action` for the decision period, then hold trim, on a coarse step, into `out`."""
    own_frame = np.empty(FRAME_SIZE)
    frame = np.empty(FRAME_SIZE)
    frame_from_angles(own[GAMMA], own[PSI], own[MU], own_frame)
    predict_frame(action, own, own_frame, limits, params, out, frame)
    angles_from_frame(frame, out)


@nb.njit(cache=True)
def recovery_altitude(own: np.ndarray, limits: np.ndarray, reaction_s: float) -> float:
    """Lowest altitude of a recovery begun now: roll upright the short way, then pull max g.

    Descent continues on the current flight path during the reaction time and the roll;
    the pull-out is a circular arc of radius v^2 / (g (n_z max - 1)).
    """
    gamma = own[GAMMA]
    if gamma >= 0.0:
        return own[H]
    v = own[V]
    roll_s = abs(math.atan2(math.sin(own[MU]), math.cos(own[MU]))) / limits[LIM_P_MAX]
    straight = v * math.sin(gamma) * (reaction_s + roll_s)
    radius = v * v / (G * max(limits[LIM_NZ_MAX] - 1.0, 0.5))
    return own[H] + straight - radius * (1.0 - math.cos(gamma))


@nb.njit(cache=True, inline="always")
def recovery_altitude_frame(
    own: np.ndarray, frame: np.ndarray, limits: np.ndarray, reaction_s: float
) -> float:
    """:func:`recovery_altitude` with the attitude read off the velocity frame."""
    sg = -frame[6]
    if sg >= 0.0:
        return own[H]
    v = own[V]
    cg = math.sqrt(frame[0] * frame[0] + frame[3] * frame[3])
    roll_s = abs(math.atan2(frame[7], frame[8])) / limits[LIM_P_MAX]
    straight = v * sg * (reaction_s + roll_s)
    radius = v * v / (G * max(limits[LIM_NZ_MAX] - 1.0, 0.5))
    return own[H] + straight - radius * (1.0 - cg)


@nb.njit(cache=True, inline="always")
def advantage_score_frame(
    w: np.ndarray, own: np.ndarray,
    frame: np.ndarray, opp_pos: np.ndarray, opp_dir: np.ndarray,
    opp_speed: float, v_des: float, params: np.ndarray, limits: np.ndarray,
) -> float:
    """:func:`advantage_score` of an aircraft whose attitude is the velocity `frame`."""
    # velocity: the frame's first column; lift: minus its third (north-east-down -> up)
    ex, ey, eh = frame[0], frame[3], -frame[6]
    lx, ly, lh = -frame[2], -frame[5], frame[8]
    bx, by, bh = opp_dir[0], opp_dir[1], opp_dir[2]
    dx, dy, dh = opp_pos[0] - own[X], opp_pos[1] - own[Y], opp_pos[2] - own[H]
    d = math.sqrt(dx * dx + dy * dy + dh * dh)
    lead = w[tn.C_LEAD_S] if d > params[tn.P_LEAD_RANGE] else 0.0
    ax = dx + bx * opp_speed * lead
    ay = dy + by * opp_speed * lead
    ah = dh + bh * opp_speed * lead
    ata = angle_between(ex, ey, eh, ax, ay, ah)
    aa = angle_between(bx, by, bh, dx, dy, dh)
    score = w[tn.T_ATA] * (1.0 - ata / math.pi) + w[tn.T_AA] * (1.0 - aa / math.pi)
    if w[tn.T_LIFT_TO] != 0.0:
        lo = w[tn.C_GATE_LO]
        gate = min(1.0, max(0.0, (ata - lo) / max(w[tn.C_GATE_HI] - lo, 1e-6)))
        score += w[tn.T_LIFT_TO] * gate * perpendicular_alignment(
            lx, ly, lh, ex, ey, eh, ax, ay, ah
        )
    if w[tn.T_LIFT_AWAY] != 0.0:
        # our offset from the threat's line of fire: the way out of its nose
        along = -(dx * bx + dy * by + dh * bh)
        ox, oy, oh = -dx - along * bx, -dy - along * by, -dh - along * bh
        nose_on = max(0.0, -math.cos(aa))  # 1 when the threat points straight at us
        score += w[tn.T_LIFT_AWAY] * nose_on * perpendicular_alignment(
            lx, ly, lh, ex, ey, eh, ox, oy, oh
        )
    if w[tn.T_AIM] != 0.0 and d < params[tn.P_AIM_RANGE]:
        score += w[tn.T_AIM] * max(0.0, 1.0 - ata / params[tn.P_AIM_CONE])
    v = own[V]
    score -= w[tn.T_RANGE] * abs(d - w[tn.C_RANGE_DES]) / 1000.0
    if w[tn.T_CLOSURE] != 0.0 and d > 1.0:
        closure = (v * (ex * dx + ey * dy + eh * dh)
                   - opp_speed * (bx * dx + by * dy + bh * dh)) / d
        wanted = min(params[tn.P_CLOSURE_MAX], max(-params[tn.P_CLOSURE_MAX],
                     params[tn.P_CLOSURE_GAIN] * (d - w[tn.C_RANGE_DES])))
        score -= w[tn.T_CLOSURE] * abs(closure - wanted) / 100.0
    if v_des > 0.0:
        score -= w[tn.T_ENERGY] * abs(v - v_des) / 100.0
    h_low = recovery_altitude_frame(own, frame, limits, params[tn.P_REACTION_S])
    soft = limits[LIM_HARD_DECK] + params[tn.P_SOFT_FLOOR]
    score -= w[tn.T_FLOOR] * max(0.0, soft - h_low) / 1000.0
    if w[tn.T_UP] != 0.0:
        up = perpendicular_alignment(lx, ly, lh, ex, ey, eh, 0.0, 0.0, 1.0)
        score += w[tn.T_UP] * (eh + 0.5 * up)
    return score


@nb.njit(cache=True)
def advantage_score(
    w: np.ndarray, own: np.ndarray, opp_pos: np.ndarray, opp_dir: np.ndarray,
    opp_speed: float, v_des: float, params: np.ndarray, limits: np.ndarray,
) -> float:
    """Weighted advantage of `own` against an opponent at `opp_pos` flying along `opp_dir`."""
    frame = np.empty(FRAME_SIZE)
    frame_from_angles(own[GAMMA], own[PSI], own[MU], frame)
    return advantage_score_frame(w, own, frame, opp_pos, opp_dir, opp_speed, v_des, params, limits)


@nb.njit(cache=True)
def best_action(
    w: np.ndarray, own: np.ndarray, opp: np.ndarray, limits: np.ndarray, params: np.ndarray,
    scratch: np.ndarray,
) -> int:
    """Argmax over the 7 manoeuvres of the look-ahead score (ties go to the lower index)."""
    t = params[tn.P_OPP_HORIZON_S]
    bx, by, bh = velocity_unit(opp[GAMMA], opp[PSI])
    opp_dir = scratch[SCRATCH_OPP : SCRATCH_OPP + 3]
    opp_dir[0], opp_dir[1], opp_dir[2] = bx, by, bh
    opp_pos = scratch[SCRATCH_OPP + 3 : SCRATCH_OPP + 6]
    opp_pos[0] = opp[X] + bx * opp[V] * t
    opp_pos[1] = opp[Y] + by * opp[V] * t
    opp_pos[2] = opp[H] + bh * opp[V] * t
    dx, dy, dh = opp[X] - own[X], opp[Y] - own[Y], opp[H] - own[H]
    ex, ey, eh = velocity_unit(own[GAMMA], own[PSI])
    dash = (dx * dx + dy * dy + dh * dh > params[tn.P_DASH_RANGE] ** 2
            and angle_between(ex, ey, eh, dx, dy, dh) < params[tn.P_DASH_ATA])
    v_des = w[tn.C_V_DASH] if dash else w[tn.C_V_TURN]
    best, best_score = 0, -np.inf
    own_frame = scratch[SCRATCH_OWN_FRAME : SCRATCH_OWN_FRAME + FRAME_SIZE]
    frame = scratch[SCRATCH_FRAME : SCRATCH_FRAME + FRAME_SIZE]
    predicted = scratch[:SCRATCH_FRAME]
    frame_from_angles(own[GAMMA], own[PSI], own[MU], own_frame)
    for a in range(N_ACTIONS):
        predict_frame(a, own, own_frame, limits, params, predicted, frame)
        s = advantage_score_frame(
            w, predicted, frame, opp_pos, opp_dir, opp[V], v_des, params, limits
        )
        if s > best_score:
            best, best_score = a, s
    return best


@nb.njit(cache=True)
def next_mode(
    kind: int, mode: int, own: np.ndarray, opp: np.ndarray, params: np.ndarray,
    limits: np.ndarray,
) -> int:
    """State-machine transition on altitude, ATA, AA, range and energy.

    Floor recovery first (with hysteresis); the expert then goes defensive when the threat's
    nose is on it at close range, it cannot point back and has no energy surplus to spend,
    offensive when its own nose is near the target, neutral otherwise.
    """
    h_low = recovery_altitude(own, limits, params[tn.P_REACTION_S]) - limits[LIM_HARD_DECK]
    if mode == tn.FLOOR:
        if h_low < params[tn.P_FLOOR_EXIT] or own[GAMMA] < 0.0:
            return tn.FLOOR
    elif h_low < params[tn.P_FLOOR_ENTER]:
        return tn.FLOOR
    if kind == PURSUIT_KIND:
        return tn.PURSUIT
    if kind == EVADE_KIND:
        return tn.EVADE
    ex, ey, eh = velocity_unit(own[GAMMA], own[PSI])
    bx, by, bh = velocity_unit(opp[GAMMA], opp[PSI])
    dx, dy, dh = opp[X] - own[X], opp[Y] - own[Y], opp[H] - own[H]
    d = math.sqrt(dx * dx + dy * dy + dh * dh)
    ata = angle_between(ex, ey, eh, dx, dy, dh)
    threat_ata = math.pi - angle_between(bx, by, bh, dx, dy, dh)
    # specific energy (height + v^2 / 2g): with a large enough surplus the expert does
    # not go defensive but keeps fighting for the offensive
    surplus = own[H] - opp[H] + (own[V] * own[V] - opp[V] * opp[V]) / (2.0 * G)
    if (threat_ata < params[tn.P_DEF_THREAT] and d < params[tn.P_DEF_RANGE]
            and ata > 0.5 * math.pi and surplus < params[tn.P_DEF_ENERGY]):
        return tn.DEFENSIVE
    if ata < params[tn.P_OFF_ATA] and d < params[tn.P_OFF_RANGE]:
        return tn.OFFENSIVE
    return tn.NEUTRAL


@nb.njit(cache=True)
def decide_batch(
    kind: int, own: np.ndarray, opp: np.ndarray, modes: np.ndarray, rng_state: np.ndarray,
    table: np.ndarray, params: np.ndarray, limits: np.ndarray, out: np.ndarray,
) -> None:
    """One decision for each of the N rounds: `out[i]` in 0..6; updates `modes` and RNG."""
    scratch = np.empty(SCRATCH_SIZE)
    for i in range(own.shape[0]):
        if kind == STRAIGHT:
            out[i] = STEADY
        elif kind == RANDOM:
            out[i] = min(int(next_uniform(rng_state, i) * N_ACTIONS), N_ACTIONS - 1)
        elif not (np.isfinite(own[i, X]) and np.isfinite(opp[i, X]) and np.isfinite(opp[i, V])):
            out[i] = STEADY
        else:
            mode = next_mode(kind, modes[i], own[i], opp[i], params, limits)
            modes[i] = mode
            out[i] = best_action(table[mode], own[i], opp[i], limits, params, scratch)


# The look-ahead inlines the dynamics and the manoeuvre law: drop cached machine code when
# any source it is built from changed (see envs.kernel_cache).
refresh_stale_caches(
    "experts",
    (sys.modules[__name__],),
    (sys.modules[__name__], geometry3d, tn, dynamics, maneuvers, geometry, rng, aircraft, layout),
)
