# Every kind of motion: straight, turns in place, a side step, walking backwards, arcs.
path:
  name: office_tour
  start: {x: 0.9, y: 2.1, yaw_deg: 0}
  segments:
    - straight: 2.0
    - turn: 90
    - straight: 1.7
    - side: 0.3            # to the left of the robot (towards -x here)
    - turn: -90
    - straight: 2.4
    - arc: {radius: 0.6, angle_deg: -90}
    - straight: -0.5       # backwards
    - turn: 90
    - straight: 1.0
