# Nao with the head laser and the depth camera fused in one filter: ray casting on the laser,
# endpoint on the depth cloud (each scan updates with its own sensor's term).
include: [../robots/nao/robot.yaml, common.yaml]
sensors:
  laser: {min_range: 0.05, max_range: 5.6, max_beams: 100}
  depth: {min_range: 0.5, max_range: 4.5, voxel_size: 0.1, max_beams: 150}
observation:
  - {type: raycast, sensor: laser, sigma_hit: 0.05, beam_skip: true}
  - {type: endpoint, sensor: depth, sigma: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
