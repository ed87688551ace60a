# Nao with the head depth camera, 3D ray casting.
include: [../robots/nao/robot.yaml, common.yaml]
localization:
  sensor: depth
  model: raycasting
beams:
  min_range: 0.5
  max_range: 4.5
  voxel_size: 0.1
  max_beams: 150
raycast:
  sigma_hit: 0.05
  max_range: 4.5
