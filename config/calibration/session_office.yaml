# A calibration session in the office world (hmcl-sim): every kind of motion the drift matrix
# needs — straight walking, side steps both ways, arcs both ways, turns in place both ways —
# so that all nine entries of M are identifiable. A real session should do the same in front of
# the motion-capture system (see docs/calibration.md).
path:
  name: calibration_session_office
  start: {x: 1.0, y: 2.0, yaw_deg: 0}
  segments:
    - straight: 1.5
    - side: 0.4
    - side: -0.8
    - side: 0.4
    - arc: {radius: 0.6, angle_deg: 90}
    - straight: 1.4
    - turn: -90
    - straight: 1.5
    - arc: {radius: 0.6, angle_deg: -90}
    - straight: 1.2
    - turn: -90
    - side: 0.3
    - side: -0.3
    - straight: 1.0
    - turn: 180
