# A random 5 m walk through free space of the office: legs of 0.8-2 m joined by turns in place,
# drawn from the run's --seed (use --runs 10 for 10 different runs).
path:
  name: office_random_5m
  start: {x: 4.0, y: 1.9, yaw_deg: 90}
  random:
    length: 5.0
    min_leg: 0.8
    max_leg: 2.0
    clearance: 0.35
    max_turn_deg: 120
