# hmcl-localize for the G1 with its Livox MID-360: localization_lidar.yaml with 3D ray casting.
include: [robot.yaml, ../../localization/common.yaml]
sensors:
  lidar:
    handler: depth                # point_cloud_t
    channel: LIDAR_POINTS
    frame: mid360_link
    min_range: 0.3
    max_range: 20.0
    voxel_size: 0.25              # one point per 25 cm voxel keeps the geometry of the 360° cloud ...
    max_beams: 200                # ... then at most 200, evenly spaced
filter:
  # The 360° cloud makes a sharp likelihood: --global finds the true pose only with a particle near
  # it (xy and yaw) at the start, so the count follows the floor area: 600 per m² (as common.yaml;
  # 300 failed in 2 to 6 of 10 seeded runs per sim world), geb079 (535 m²) starts with 321000
  # (docs/localization.md, "Particles per m²").
  global_particles_per_m2: 600
observation:
  - {type: raycast, sensor: lidar, sigma_hit: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
