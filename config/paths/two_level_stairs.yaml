# Up the staircase of the two-level world, along the upper level, back and down again. Stairs are
# climbed step-to (both feet on every step, 14 cm per step = the run) with a lower torso; the
# sole footprints must fit on the treads, so the segment ends are aligned with the steps.
path:
  name: two_level_stairs
  start: {x: 0.8, y: 2.5, yaw_deg: 0}
  gait:
    torso_height: 0.28
    swing_height: 0.01
  segments:
    - straight: 1.11                                         # to x = 1.91, just before the first step
    - straight: {length: 1.12, step_length: 0.14, step_to: true}   # 8 steps up to z = 0.32
    - straight: 1.5                                          # upper level
    - turn: 180
    - straight: 1.46                                         # back to the top step (x = 3.07)
    - straight: {length: 1.12, step_length: 0.14, step_to: true}   # 8 steps down
    - straight: 1.0
