# Waypoints: turn towards each one in place, walk there in a straight line.
path:
  name: office_waypoints
  start: {x: 0.9, y: 2.1, yaw_deg: 0}
  waypoints:
    - [5.0, 2.1]
    - [5.0, 3.9]
    - [6.8, 2.2]
    - [6.8, 4.0]
    - [2.5, 4.5]
  final_yaw_deg: 180
