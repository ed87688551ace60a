# 28 m along the corridor of the large floor, into the lobby and back out through a room door.
path:
  name: large_corridor
  start: {x: 1.0, y: 8.0, yaw_deg: 0}
  waypoints:
    - [12.0, 8.0]
    - [12.0, 11.5]
    - [13.5, 12.5]
    - [13.0, 8.3]
    - [20.0, 8.3]
    - [20.0, 5.5]
