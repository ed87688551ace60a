# A random 5 m walk starting in the corridor of the large floor (legs drawn from --seed).
path:
  name: large_random_5m
  start: {x: 10.0, y: 8.0, yaw_deg: 0}
  random:
    length: 5.0
    min_leg: 0.8
    max_leg: 2.5
    clearance: 0.35
    max_turn_deg: 120
