# hmcl-localize for the G1 with its Livox MID-360: the point-cloud observation (the localizer's
# DEPTH_POINTS path) reading the lidar's channel and frame, ray casting on a voxel grid.
include: [robot.yaml, ../../localization/common.yaml]
robot:
  depth_frame: mid360_link        # the cloud the localizer reads is the MID-360's
channels:
  depth_points: LIDAR_POINTS
localization:
  sensor: depth
  model: raycasting
beams:
  min_range: 0.3
  max_range: 20.0
  voxel_size: 0.25                # one point per 25 cm voxel keeps the geometry of the 360° cloud ...
  max_beams: 200                  # ... then at most 200, evenly spaced
raycast:
  sigma_hit: 0.05
  max_range: 20.0
