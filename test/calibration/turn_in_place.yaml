# Turning in place only (two full turns left, one right): the translation entries of M cannot be
# identified from such a log.
path:
  name: turn_in_place
  start: {x: 4.0, y: 1.9, yaw_deg: 90}
  segments:
    - turn: 360
    - turn: 360
    - turn: -360
