# Game rules shared by the paper's three initial postures (fig9a/b/c.yaml extend this file
# through `base:`), so that an interpretation flipped here applies to every experiment.
# Values marked INTERPRETATION are our reading of an incomplete or OCR-damaged paper (see
# docs/reading.md). This file is not a scenario by itself: it has no initial states.
aircraft: default   # paper_configs/aircraft/default.yaml

timing:
  decision_period_s: 1.0   # the learner decides at 1 Hz
  physics_dt_s: 0.01       # forward Euler at 100 Hz
  max_time_s: 300.0        # then the round is truncated (a draw)

# INTERPRETATION: the paper ends a round when an aircraft "escapes" without giving a range.
# 10 km is about 4.5 times the initial range and 10 times the weapon range: beyond it neither
# side can re-engage within a few decisions, so the round is a draw ("disengaged").
escape_range_m: 10000.0

weapon_zone:
  # INTERPRETATION: which zone decides hits. `literal` is Eq. (11) as printed (R = 1 km,
  # ATA < 2 deg; the OCR-damaged extra terms on phi and beta are dropped). docs/reading.md §5
  # asks for a calibrated zone when expert-vs-expert play under the literal one ends in a
  # kill in fewer than 20 % of 100 rounds; the measured rates belong in
  # `measured_kill_rates` below and justify the choice of `active`.
  active: calibrated
  variants:
    literal:
      range_m: 1000.0
      cone_deg: 2.0
      dwell_s: 0.0        # Eq. (11) is a condition on one instant: one physics step suffices
      cooldown_s: 1.0     # one hit per decision period at most
      note: Eq. (11) as printed
    calibrated:
      range_m: 1000.0
      cone_deg: 15.0      # INTERPRETATION: within the 10-20 deg band docs/reading.md §5 allows
      dwell_s: 1.0        # the target must be held for one decision period
      cooldown_s: 1.0     # then the gun is cold for one second before a new dwell starts
      note: calibrated cone, see measured_kill_rates
  # Measured 2026-12-12 (UTC): expert vs expert, 100 rounds (seeds 0..99) from each of
  # fig9a, fig9b, fig9c, pooled (300 rounds). Per posture: literal 0.14 / 0.21 / 0.14,
  # calibrated 0.90 / 0.94 / 0.88. The literal zone kills in fewer than 20 % of the pooled
  # rounds (and of fig9c's, the win-rate experiment's start), so `active` stays `calibrated`
  # (docs/reading.md §5). Other match-ups and the regenerating command: reports/experts.md
  # (`bench play --report reports/experts.md --rounds 100 --seed 0`).
  measured_kill_rates:
    literal:
      rounds: 300
      kill_rate: 0.163
      red: expert
      blue: expert
      command: "bench play --scenario fig9X --red expert --blue expert --rounds 100 --seed 0 --weapon-zone literal, X = a, b, c"
    calibrated:
      rounds: 300
      kill_rate: 0.907
      red: expert
      blue: expert
      command: "bench play --scenario fig9X --red expert --blue expert --rounds 100 --seed 0 --weapon-zone calibrated, X = a, b, c"

sensors:
  frames:
    enabled: true
    interval_s: [0.1, 0.2]   # "~5-10 Hz": uniform random interval between frames
  latency:
    enabled: false           # a frame shows the opponent as it was `seconds` ago
    seconds: 0.0
  noise:
    enabled: false           # Gaussian noise on reported position, speed and angles
    position_m: 0.0
    speed_mps: 0.0
    angle_deg: 0.0

reward:
  r0: 100.0                  # Eq. (11)
  # INTERPRETATION: the paper gives no weights, only that they sum to 1 and that the angle
  # weight is larger at close range (Eq. 16).
  near: {angle: 0.5, distance: 0.25, speed: 0.25}
  far: {angle: 0.3, distance: 0.4, speed: 0.3}
  switch_range_m: 3000.0     # INTERPRETATION: "close" means a range below 3 km
  # INTERPRETATION: Eq. (14) prints v_b / v_r, which pays red for a faster opponent; the
  # default uses red's own speed over the opponent's. `literal` restores the printed ratio.
  speed_ratio: own_over_opponent
  # INTERPRETATION: Eq. (13) prints r_d as (v_r dt) / (d_t - d_{t+1}), which is unbounded
  # when the range holds and rewards opening the range slowly as much as closing it fast.
  # The default reads it as the closure over the decision normalised by the distance red
  # covers, (d_t - d_{t+1}) / (v_r dt), in [-2, 2]. `printed` restores the printed fraction
  # (0 on a decision where the range does not change).
  distance_reading: closure
  # Fixed bounds for Fig. 10's normalised episodic return, (R - low) / (high - low), so that
  # numbers stay comparable between runs. INTERPRETATION: +-(r0 + 300 decisions x ~3), the
  # size of the largest returns the terms allow (r_blood reaches +-2 while a round goes on).
  episode_return_bounds: [-1000.0, 1000.0]

# Affine scales putting each observed quantity at about [-1, 1] (see envs/observation.py).
observation:
  position_scale_m: 10000.0
  altitude_center_m: 6000.0
  altitude_scale_m: 6000.0
  speed_center_mps: 265.0
  speed_scale_mps: 185.0
  altitude_difference_scale_m: 3000.0

# Desired posture of TZSG3D-Goal-v0 (hindsight relabelling, docs/reading.md §8), as
# (range, ATA, AA). Empty (null) fields follow the active weapon zone: desired range in the
# middle of the zone's range interval, range tolerance its half-width, ATA tolerance its cone.
goal:
  range_m: null
  ata_deg: 0.0               # straight at the target
  aa_deg: 0.0                # on its tail
  range_tolerance_m: null
  ata_tolerance_deg: null
  # INTERPRETATION: the paper gives no AA tolerance; 60 deg keeps the goal well aft of the
  # target's wing line (not abeam).
  aa_tolerance_deg: 60.0
  # INTERPRETATION: the paper gives no goal reward; reaching the goal adds this to the
  # shaped reward (of the order of one step's shaping terms, far below r0 = 100).
  bonus: 1.0
  range_scale_m: null        # null: the observation's position scale

# Optional uniform perturbation of both initial states at reset (off: the paper's fixed
# postures). Values are half-widths: position +-position_m in x and y, and so on.
randomize:
  enabled: false
  position_m: 0.0
  altitude_m: 0.0
  heading_deg: 0.0
  speed_mps: 0.0
