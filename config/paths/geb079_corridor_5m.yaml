# 5 m along the corridor of the real Freiburg building 079 map (south of the row of pillars),
# a turn in place and 1 m back.
path:
  name: geb079_corridor_5m
  start: {x: -5.0, y: -0.6, yaw_deg: 0}
  segments:
    - straight: 5.0
    - turn: 180
    - straight: 1.0
