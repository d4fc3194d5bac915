"""The 14-dim observation of Section 3.2.1 (docs/reading.md §4), from one side's point of view.

Layout (index: quantity, scaling to about [-1, 1]; the indices are ``envs.layout.OBS_*``);
"r" is the observing side, "b" its opponent, whatever their colours, so blue's view of red
mirrors red's view of blue:

==  =========  ================================================================
 0  v_r        (v - speed_center) / speed_scale                 (own, current)
 1  v_b        same                                             (opponent, sensed)
 2  x_r        x / position_scale                               (north)
 3  y_r        y / position_scale                               (east)
 4  h_r        (h - altitude_center) / altitude_scale
 5  x_b        as x_r, from the latest sensor frame
 6  y_b        as y_r
 7  h_b        as h_r
 8  AA_r       aspect angle of the opponent seen from own aircraft, 2 a / pi - 1
 9  AA_b       aspect angle of own aircraft seen from the opponent
10  ATA_r      own antenna train angle on the opponent
11  ATA_b      the opponent's antenna train angle on own aircraft
12  dh         (h_r - h_b) / altitude_difference_scale
13  HCA        heading crossing angle, 2 a / pi - 1
==  =========  ================================================================

Angles live in [0, pi] and map to [-1, 1]. Own quantities are the true current state; the
opponent's (and every angle that involves it) come from the latest sensor frame. Bank is not
observed. The scales are the scenario's ``observation`` section.

This list hides the sign of every angle and the own attitude (a target 30 deg left and 30
deg right give the same vector, so do wings level and inverted). ``observation.kind:
egocentric`` gives instead (``envs.layout.EGO_*``, 14 entries as well), with "own axes" the
velocity frame rolled by the bank (forward, right wing, down):

==  ==================  ======================================================
 0  v_own               (v - speed_center) / speed_scale
1-4 sin/cos gamma, sin/cos bank   own attitude
5-7 line of sight       unit vector to the sensed opponent, in own axes
8-10 opponent velocity  in own axes, / (speed_center + speed_scale)
11  range               d / position_scale
12  closure             -dd/dt / (speed_center + speed_scale)
13  height above deck   (h - hard_deck) / altitude_scale
==  ==================  ======================================================
"""

from __future__ import annotations

import math

import numba
import numpy as np

from envs.dynamics import frame_from_angles
from envs.geometry import relative_geometry
from envs.layout import (  # OBS_NAMES and OBS_SIZE are also read as envs.observation.*
    EGO_CLOSURE,
    EGO_COS_BANK,
    EGO_COS_GAMMA,
    EGO_HEIGHT,
    EGO_LOS_D,
    EGO_LOS_F,
    EGO_LOS_R,
    EGO_RANGE,
    EGO_SIN_BANK,
    EGO_SIN_GAMMA,
    EGO_V,
    EGO_VOPP_D,
    EGO_VOPP_F,
    EGO_VOPP_R,
    GAMMA,
    MU,
    OBS_AA_B,
    OBS_AA_R,
    OBS_ATA_B,
    OBS_ATA_R,
    OBS_DH,
    OBS_H_B,
    OBS_H_R,
    OBS_HCA,
    OBS_NAMES,  # noqa: F401
    OBS_SIZE,  # noqa: F401
    OBS_V_B,
    OBS_V_R,
    OBS_X_B,
    OBS_X_R,
    OBS_Y_B,
    OBS_Y_R,
    PSI,
    H,
    V,
    X,
    Y,
)
from envs.scenario import ObservationScales

SCALE_POSITION = 0
SCALE_ALT_CENTER = 1
SCALE_ALT = 2
SCALE_SPEED_CENTER = 3
SCALE_SPEED = 4
SCALE_DH = 5
SCALE_EGOCENTRIC = 6  # 1.0: the egocentric view
SCALE_DECK = 7  # the hard deck (m), for the egocentric height above it
N_SCALES = 8


def observation_scales(scales: ObservationScales, hard_deck_m: float = 0.0) -> np.ndarray:
    """The scenario's observation section (and the deck the view measures height from)
    packed for :func:`observe`."""
    packed = np.empty(N_SCALES)
    packed[SCALE_EGOCENTRIC] = 1.0 if scales.kind == "egocentric" else 0.0
    packed[SCALE_DECK] = hard_deck_m
    packed[SCALE_POSITION] = scales.position_scale_m
    packed[SCALE_ALT_CENTER] = scales.altitude_center_m
    packed[SCALE_ALT] = scales.altitude_scale_m
    packed[SCALE_SPEED_CENTER] = scales.speed_center_mps
    packed[SCALE_SPEED] = scales.speed_scale_mps
    packed[SCALE_DH] = scales.altitude_difference_scale_m
    return packed


@numba.njit(cache=True)
def observe(own: np.ndarray, opponent: np.ndarray, scales: np.ndarray, out: np.ndarray) -> None:
    """Fill ``out`` (14,) with the view of ``own`` (true state) on ``opponent`` (as sensed)."""
    _, own_ata, own_aa, hca = relative_geometry(own, opponent)
    _, opp_ata, opp_aa, _ = relative_geometry(opponent, own)
    angle_scale = 2.0 / math.pi
    position_scale = scales[SCALE_POSITION]
    out[OBS_V_R] = (own[V] - scales[SCALE_SPEED_CENTER]) / scales[SCALE_SPEED]
    out[OBS_V_B] = (opponent[V] - scales[SCALE_SPEED_CENTER]) / scales[SCALE_SPEED]
    out[OBS_X_R] = own[X] / position_scale
    out[OBS_Y_R] = own[Y] / position_scale
    out[OBS_H_R] = (own[H] - scales[SCALE_ALT_CENTER]) / scales[SCALE_ALT]
    out[OBS_X_B] = opponent[X] / position_scale
    out[OBS_Y_B] = opponent[Y] / position_scale
    out[OBS_H_B] = (opponent[H] - scales[SCALE_ALT_CENTER]) / scales[SCALE_ALT]
    out[OBS_AA_R] = own_aa * angle_scale - 1.0
    out[OBS_AA_B] = opp_aa * angle_scale - 1.0
    out[OBS_ATA_R] = own_ata * angle_scale - 1.0
    out[OBS_ATA_B] = opp_ata * angle_scale - 1.0
    out[OBS_DH] = (own[H] - opponent[H]) / scales[SCALE_DH]
    out[OBS_HCA] = hca * angle_scale - 1.0


@numba.njit(cache=True)
def observe_egocentric(
    own: np.ndarray, opponent: np.ndarray, scales: np.ndarray, frame: np.ndarray, out: np.ndarray
) -> None:
    """Fill ``out`` (14,) with the egocentric view (``frame``: float64[9] scratch)."""
    frame_from_angles(own[GAMMA], own[PSI], own[MU], frame)
    # North-east-down differences; own axes are the columns of the frame.
    dn = opponent[X] - own[X]
    de = opponent[Y] - own[Y]
    dd = own[H] - opponent[H]
    distance = math.sqrt(dn * dn + de * de + dd * dd)
    inverse = 1.0 / distance if distance > 0.0 else 0.0
    cos_g = math.cos(opponent[GAMMA])
    vn = opponent[V] * cos_g * math.cos(opponent[PSI])
    ve = opponent[V] * cos_g * math.sin(opponent[PSI])
    vd = -opponent[V] * math.sin(opponent[GAMMA])
    speed_unit = 1.0 / (scales[SCALE_SPEED_CENTER] + scales[SCALE_SPEED])
    out[EGO_V] = (own[V] - scales[SCALE_SPEED_CENTER]) / scales[SCALE_SPEED]
    out[EGO_SIN_GAMMA] = math.sin(own[GAMMA])
    out[EGO_COS_GAMMA] = math.cos(own[GAMMA])
    out[EGO_SIN_BANK] = math.sin(own[MU])
    out[EGO_COS_BANK] = math.cos(own[MU])
    out[EGO_LOS_F] = (frame[0] * dn + frame[3] * de + frame[6] * dd) * inverse
    out[EGO_LOS_R] = (frame[1] * dn + frame[4] * de + frame[7] * dd) * inverse
    out[EGO_LOS_D] = (frame[2] * dn + frame[5] * de + frame[8] * dd) * inverse
    out[EGO_VOPP_F] = (frame[0] * vn + frame[3] * ve + frame[6] * vd) * speed_unit
    out[EGO_VOPP_R] = (frame[1] * vn + frame[4] * ve + frame[7] * vd) * speed_unit
    out[EGO_VOPP_D] = (frame[2] * vn + frame[5] * ve + frame[8] * vd) * speed_unit
    out[EGO_RANGE] = distance / scales[SCALE_POSITION]
    # Closure = -(d/dt) d = -(line of sight) . (v_opponent - v_own); own velocity is v * forward.
    own_speed = own[V]
    relative = (dn * (vn - own_speed * frame[0]) + de * (ve - own_speed * frame[3])
                + dd * (vd - own_speed * frame[6]))
    out[EGO_CLOSURE] = -relative * inverse * speed_unit
    out[EGO_HEIGHT] = (own[H] - scales[SCALE_DECK]) / scales[SCALE_ALT]


@numba.njit(cache=True)
def observe_batch(
    states: np.ndarray, sensed: np.ndarray, side: int, scales: np.ndarray, out: np.ndarray
) -> None:
    """Fill ``out`` (N, 14) with ``side``'s view of every round (``states``/``sensed``: N,2,7)."""
    if scales[SCALE_EGOCENTRIC] != 0.0:
        frame = np.empty(9)
        for n in range(states.shape[0]):
            observe_egocentric(states[n, side], sensed[n, side], scales, frame, out[n])
        return
    for n in range(states.shape[0]):
        observe(states[n, side], sensed[n, side], scales, out[n])
