# 5.0 m through the office: 3.5 m straight past the table, a 90 deg left arc, 0.4 m straight.
path:
  name: office_5m
  start: {x: 0.9, y: 2.1, yaw_deg: 0}
  segments:
    - straight: 3.5
    - arc: {radius: 0.7, angle_deg: 90}
    - straight: 0.4
