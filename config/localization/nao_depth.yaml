# Nao with the head depth camera (Xtion-like), endpoint model on a voxel-downsampled cloud.
include: [../robots/nao/robot.yaml, common.yaml]
sensors:
  depth: {min_range: 0.5, max_range: 4.5, voxel_size: 0.1, max_beams: 150}
observation:
  - {type: endpoint, sensor: depth, sigma: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
