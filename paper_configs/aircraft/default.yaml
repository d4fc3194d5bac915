# Aircraft performance limits shared by both sides (docs/reading.md §2). Both aircraft are identical:
# the paper says "the red and blue agents have the same manoeuvre capability".
# The paper prints no limits; every value below is ours and says where it comes from.
name: default

# Axial load factor n_x = (thrust - drag) / weight. The model has no drag term, so n_x is the
# net axial force. Interpretation (docs/reading.md §2 suggestion): afterburner excess thrust of a
# fourth-generation fighter (~1.5 g) and full speed brake plus idle (~-1 g).
nx_min: -1.0
nx_max: 1.5

# Normal load factor n_z (g). Interpretation (docs/reading.md §2 suggestion): a fighter's structural
# envelope, +9 g / -3 g.
nz_min: -3.0
nz_max: 9.0

# Maximum roll rate about the velocity vector (deg/s). Interpretation: a roll action holds for a
# whole 1 s decision period, so this value is the bank step the agent can choose. 45 deg/s gives
# banks in 45 deg steps (8 bank settings round the clock); a real fighter's ~180 deg/s would
# leave only wings level or inverted.
roll_rate_max_deg_s: 45.0

# Speed range (m/s). Interpretation (docs/reading.md §2 suggestion): ~80 m/s is near a fighter's minimum
# flying speed, ~450 m/s (about Mach 1.4 at altitude) its practical maximum. With no drag term
# n_x max would accelerate without end, so the speed is held inside this range every physics
# step.
v_min: 80.0
v_max: 450.0

# Hard deck (m): flying below this altitude loses the round (docs/reading.md §1, suggested value §2).
hard_deck_m: 500.0

# Roll channel of the manoeuvres. The dynamics roll about the velocity vector (envs/dynamics.py);
# docs/reading.md §2 writes the bank equation as mu' = p, in which p = 0 holds the bank. In a climbing or
# diving turn a zero roll rate about the velocity vector lets the bank drift (by
# g n_z sin(mu) tan(gamma) / v, the overbanking tendency). Interpretation: with bank_hold the
# manoeuvres add the roll rate that holds the bank (within the roll-rate limit), so that away
# from the vertical the game flies docs/reading.md §2's equations exactly; false flies p = 0 literally.
bank_hold: true

sources:
  nx_min: "interpretation, docs/reading.md §2 suggestion (speed brake + idle)"
  nx_max: "interpretation, docs/reading.md §2 suggestion (afterburner excess thrust)"
  nz_min: "interpretation, docs/reading.md §2 suggestion (fighter structural limit)"
  nz_max: "interpretation, docs/reading.md §2 suggestion (fighter structural limit)"
  roll_rate_max_deg_s: "interpretation: 1 s decision period -> 45 deg bank steps"
  v_min: "interpretation, docs/reading.md §2 suggestion (minimum flying speed)"
  v_max: "interpretation, docs/reading.md §2 suggestion (no drag term, speed must be bounded)"
  hard_deck_m: "interpretation, docs/reading.md §2 suggestion"
  bank_hold: "interpretation: docs/reading.md §2 mu' = p and §3 'p = 0 holds the bank'"
