# hmcl-localize for the G1 with the MID-360 and the D435 fused in one filter: an endpoint term on
# each sensor's cloud (the lidar's as in localization_lidar.yaml, the depth camera's as in
# localization_depth.yaml); each cloud updates the filter with its own sensor's term (lidar 10 Hz,
# depth 5 Hz in config/sim/g1.yaml).
include: [localization_lidar.yaml]
filter:
  update:
    # Each sensor corrects after its own 5 cm: with one gate for both, a lidar frame right after a
    # depth correction was propagated only, and the lidar lost corrections to the weaker camera
    # (geb079, 10 walks: 2.67 ± 1.60 cm mean xy, 1.64 ± 0.10 cm per source; docs/localization.md).
    per_source_correction: true
sensors:
  depth:
    min_range: 0.3
    max_range: 6.0
    voxel_size: 0.1
    max_beams: 150
observation:                      # a list belongs as a whole to the file that has it: all terms again
  - {type: endpoint, sensor: lidar, sigma: 0.05}
  - {type: endpoint, sensor: depth, sigma: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
