# hmcl-localize for the G1 with its RealSense D435 alone (no lidar): endpoint model on the depth
# cloud (channels.depth_points, robot.depth_frame d435_link), as localization_lidar.yaml does for
# the MID-360 — the "depth alone" row of the lidar + depth comparison (docs/results.md).
include: [robot.yaml, ../../localization/common.yaml]
sensors:
  depth:                          # point_cloud_t on DEPTH_POINTS in d435_link
    min_range: 0.3
    max_range: 6.0                # the D435's useful depth (config/sim/g1.yaml: max_depth)
    voxel_size: 0.1               # the 87° x 58° cone is small: a finer grid than the lidar's ...
    max_beams: 150                # ... then at most 150, evenly spaced
observation:
  - {type: endpoint, sensor: depth, sigma: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
