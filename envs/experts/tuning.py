"""Numbers that shape the experts' behaviour, in one place, as numba-friendly arrays.

The experts score each of the 7 manoeuvres by a weighted sum of advantage terms, evaluated
on the state reached by flying the manoeuvre for the 1 s decision and then holding trim for
2 s; each behaviour mode has its own row of weights. The values below are the expert
logic's tuning (never the game rules or the weapon zone, which live in the scenario
configs); `ExpertTuning` packs them for the kernels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# ---- behaviour modes (rows of the weight table) -------------------------------------
NEUTRAL, OFFENSIVE, DEFENSIVE, FLOOR, PURSUIT, EVADE = range(6)
MODE_NAMES: tuple[str, ...] = ("neutral", "offensive", "defensive", "floor", "pursuit", "evade")

# ---- advantage terms (columns of the weight table) ----------------------------------
# T_ATA      own nose on the aim point, 1 - ATA / pi
# T_AA       behind the target, 1 - AA / pi (also the threat's ATA to us over pi, so it
#            doubles as "keep the threat's nose off us")
# T_LIFT_TO  lift vector toward the aim point (steers rolls)
# T_LIFT_AWAY  lift vector out of the threat's line of fire
# T_RANGE    -|d - desired range| / 1 km
# T_ENERGY   -|v - desired speed| / 100 m/s: the dash speed when far and roughly pointing
#            at the target, the turning speed otherwise (0: no preference; with no drag
#            and a speed-independent n_z limit a slower aircraft turns tighter)
# T_FLOOR    -(recovery height below the soft floor) / 1 km
# T_UP       climb and upright lift, for floor recovery
# T_CLOSURE  -|closing speed - wanted| / 100 m/s, the wanted closing speed growing with
#            the range beyond the desired range
# T_AIM      a firing solution, 1 - ATA / aim cone inside the aim range (the expert's own
#            idea of its gun, not read from the scenario's weapon zone)
T_ATA, T_AA, T_LIFT_TO, T_LIFT_AWAY, T_RANGE, T_ENERGY, T_FLOOR, T_UP, T_CLOSURE, T_AIM = range(10)
N_TERMS = 10
# per-mode shape parameters stored after the weights
C_LEAD_S = N_TERMS  # lead time (s) of the aim point at long range
C_RANGE_DES = N_TERMS + 1  # desired range (m)
C_V_TURN = N_TERMS + 2  # desired speed inside the dash range (m/s, 0: no preference)
C_V_DASH = N_TERMS + 3  # desired speed beyond the dash range (m/s)
# the lift-alignment terms count fully beyond the gate's upper ATA and not at all below its
# lower one, so that they steer rolls without penalising a pull that brings the nose through
C_GATE_LO = N_TERMS + 4  # rad
C_GATE_HI = N_TERMS + 5  # rad
N_COLS = N_TERMS + 6

# ---- scalar parameters ----------------------------------------------------------------
(
    P_FLOOR_ENTER,
    P_FLOOR_EXIT,
    P_REACTION_S,
    P_SOFT_FLOOR,
    P_DASH_RANGE,
    P_DEF_THREAT,
    P_DEF_RANGE,
    P_OFF_ATA,
    P_OFF_RANGE,
    P_LOOK_S,
    P_SUB_DT,
    P_LEAD_RANGE,
    P_HOLD_S,
    P_CLOSURE_GAIN,
    P_CLOSURE_MAX,
    P_HOLD_DT,
    P_AIM_CONE,
    P_AIM_RANGE,
    P_DEF_ENERGY,
    P_DASH_ATA,
    P_OPP_HORIZON_S,
) = range(21)
N_PARAMS = 21


def _row(**weights: float) -> list[float]:
    """One mode's row: term weights by name, then its shape parameters (gates in degrees)."""
    names = ("ata", "aa", "lift_to", "lift_away", "range", "energy", "floor", "up", "closure",
             "aim")
    row = [float(weights.pop(n, 0.0)) for n in names]
    row.append(float(weights.pop("lead_s", 0.0)))
    row.append(float(weights.pop("range_des", 600.0)))
    row.append(float(weights.pop("v_turn", 300.0)))
    row.append(float(weights.pop("v_dash", 300.0)))
    row.append(math.radians(weights.pop("gate_lo_deg", 0.0)))
    row.append(math.radians(weights.pop("gate_hi_deg", 15.0)))
    if weights:
        raise ValueError(f"unknown weight names {sorted(weights)}; allowed: {names}")
    return row


def _default_rows() -> dict[int, list[float]]:
    # Neutral and offensive fly a lead pursuit that also values getting behind the target
    # (AA) and a firing solution, and dash at full speed when far and roughly pointing at
    # the target; otherwise the speed is free apart from a closing-speed preference, and
    # the look-ahead slows down when that tightens the turn. Values from a search over
    # these weights on seeds disjoint from the reported ones (3000+, checked on 5000+);
    # the game rules and the weapon zones were not touched.
    gate = {"gate_lo_deg": 4.44, "gate_hi_deg": 28.54}
    neutral = {"ata": 6.0, "aa": 0.25, "lift_to": 0.59, "energy": 2.41, "floor": 6.0,
               "closure": 0.11, "aim": 1.34, "lead_s": 1.96, "range_des": 500.0,
               "v_turn": 0.0, "v_dash": 450.0, **gate}
    offensive = dict(neutral, aa=0.16, lead_s=1.46, closure=0.11, aim=1.12)
    return {
        NEUTRAL: _row(**neutral),
        OFFENSIVE: _row(**offensive),
        DEFENSIVE: _row(ata=2.69, aa=3.31, lift_to=0.8, lift_away=0.91, floor=6.0, v_turn=0.0,
                        v_dash=450.0, **gate),
        FLOOR: _row(floor=8.0, up=3.0, energy=1.0),
        PURSUIT: _row(ata=6.0, lift_to=1.0, floor=6.0, lead_s=2.0),
        EVADE: _row(aa=4.0, lift_away=1.5, energy=2.0, floor=6.0),
    }


@dataclass(frozen=True)
class ExpertTuning:
    """Weights per mode and the thresholds of the mode transitions (SI units, radians)."""

    rows: dict[int, list[float]] = field(default_factory=_default_rows)
    # heights are above the aircraft's hard deck, read from its limits at decision time
    # "recovery height": the lowest altitude of a roll-upright-then-pull recovery begun now
    floor_enter_m: float = 1200.0  # recovery height above the deck that triggers recovery
    floor_exit_m: float = 2200.0  # recovery height above the deck that ends it
    # extra seconds of descent allowed for in the recovery estimate (the decision period)
    reaction_s: float = 1.0
    soft_floor_m: float = 1500.0  # recovery height above the deck under which scores drop
    # a mode flies its dash speed beyond the dash range with the nose within dash_ata_rad
    # of the target (dashing while still turning would widen the turn)
    dash_range_m: float = 4790.0
    dash_ata_rad: float = math.radians(28.96)
    defensive_threat_rad: float = math.radians(14.77)
    defensive_range_m: float = 1754.0
    defensive_energy_m: float = 1500.0  # specific-energy surplus that rules out defensive
    offensive_ata_rad: float = math.radians(34.0)
    offensive_range_m: float = 5000.0
    aim_cone_rad: float = math.radians(12.87)
    aim_range_m: float = 1200.0
    lookahead_s: float = 1.0
    # internal prediction steps (rounded so that they tile the manoeuvre and the hold):
    # coarse, so that one decision costs a few microseconds
    substep_s: float = 0.5
    hold_substep_s: float = 1.0
    lead_range_m: float = 1500.0  # lead pursuit beyond this range, pure pursuit inside
    # after the 1 s manoeuvre the prediction holds trim (bank kept) this long before
    # scoring, so that a roll is valued by the turn it sets up
    hold_s: float = 2.0
    # the opponent, flown straight ahead, is scored at this time (a little short of the
    # 3 s of the own prediction: the search preferred it, and straight flight is a worse
    # guess the further it reaches)
    opponent_horizon_s: float = 2.78
    # wanted closing speed = gain x (range - desired range), within +-closure_max
    closure_gain: float = 0.22  # 1/s
    closure_max: float = 150.0  # m/s

    def weight_table(self) -> np.ndarray:
        """``(modes, N_COLS)`` weights and shape parameters, one row per mode."""
        table = np.zeros((len(MODE_NAMES), N_COLS))
        for mode, row in self.rows.items():
            table[mode] = row
        return table

    def params(self) -> np.ndarray:
        """The scalar parameters as ``float64[N_PARAMS]`` (layout: ``P_*``)."""
        p = np.zeros(N_PARAMS)
        p[P_FLOOR_ENTER] = self.floor_enter_m
        p[P_FLOOR_EXIT] = self.floor_exit_m
        p[P_REACTION_S] = self.reaction_s
        p[P_SOFT_FLOOR] = self.soft_floor_m
        p[P_DASH_RANGE] = self.dash_range_m
        p[P_DEF_THREAT] = self.defensive_threat_rad
        p[P_DEF_RANGE] = self.defensive_range_m
        p[P_OFF_ATA] = self.offensive_ata_rad
        p[P_OFF_RANGE] = self.offensive_range_m
        p[P_LOOK_S] = self.lookahead_s
        p[P_SUB_DT] = self.substep_s
        p[P_LEAD_RANGE] = self.lead_range_m
        p[P_HOLD_S] = self.hold_s
        p[P_CLOSURE_GAIN] = self.closure_gain
        p[P_CLOSURE_MAX] = self.closure_max
        p[P_HOLD_DT] = self.hold_substep_s
        p[P_AIM_CONE] = self.aim_cone_rad
        p[P_AIM_RANGE] = self.aim_range_m
        p[P_DEF_ENERGY] = self.defensive_energy_m
        p[P_DASH_ATA] = self.dash_ata_rad
        p[P_OPP_HORIZON_S] = self.opponent_horizon_s
        return p
