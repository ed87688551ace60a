# Nao with the head depth camera (Xtion-like), endpoint model on a voxel-downsampled cloud.
include: [../robots/nao/robot.yaml, common.yaml]
localization:
  sensor: depth
  model: endpoint
beams:
  min_range: 0.5
  max_range: 4.5
  voxel_size: 0.1
  max_beams: 150
endpoint:
  sigma: 0.05
  max_range: 4.5
