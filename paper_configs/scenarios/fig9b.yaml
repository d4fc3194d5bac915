# Initial posture of the paper's Fig. 9b (Tables 4 and 5, second rows): the paper calls it
# "advantageous" for red.
# The game rules (timing, weapon zone, sensors, reward, ...) live in _game_rules.yaml.
name: fig9b
description: >-
  Fig. 9a with the two positions swapped: red 1000 m higher, crossing west; blue below
  and south, flying north (paper Fig. 9b, "advantageous" for red). Range about 2234 m.
base: _game_rules.yaml

# Positions exactly as printed: (x north, y east, z down) in metres, so altitude = -z.
red:
  position_xyz_m: [-0.04, 2.50, -7000.19]
  heading_deg: 270.0
  gamma_deg: 0.0
  speed_mps: 350.0
  health: 3
blue:
  position_xyz_m: [-1997.48, 0.04, -6000.19]
  heading_deg: 0.0
  gamma_deg: 0.0
  speed_mps: 350.0
  health: 3
