# Initial posture of the paper's Fig. 9c (Tables 4 and 5, third rows), the start of the
# Fig. 11 win-rate experiment.
# The game rules (timing, weapon zone, sensors, reward, ...) live in _game_rules.yaml.
name: fig9c
description: >-
  Red 1000 m higher and north of blue, flying north; blue below and south, flying south:
  the aircraft start tail to tail, flying apart (paper Fig. 9c). Range about 2234 m.
base: _game_rules.yaml

# Positions exactly as printed: (x north, y east, z down) in metres, so altitude = -z.
red:
  position_xyz_m: [-0.04, 2.50, -7000.19]
  heading_deg: 0.0
  gamma_deg: 0.0
  speed_mps: 350.0
  health: 3
blue:
  position_xyz_m: [-1997.48, 0.04, -6000.19]
  heading_deg: 180.0
  gamma_deg: 0.0
  speed_mps: 350.0
  health: 3
