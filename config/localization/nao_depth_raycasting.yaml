# Nao with the head depth camera, 3D ray casting.
include: [../robots/nao/robot.yaml, common.yaml]
sensors:
  depth: {min_range: 0.5, max_range: 4.5, voxel_size: 0.1, max_beams: 150}
observation:
  - {type: raycast, sensor: depth, sigma_hit: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
