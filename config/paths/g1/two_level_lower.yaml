# The G1 in the lower hall of the two-level world, the upper level and the staircase in view of
# its MID-360. Its soles (17 cm) do not fit the 14 cm treads built for the Nao, so it stays on
# the lower floor: up the hall past the cabinet, a turn in place and back.
path:
  name: g1_two_level_lower
  start: {x: 0.7, y: 1.1, yaw_deg: 90}
  segments:
    - straight: 2.3
    - turn: 180
    - straight: 2.0
