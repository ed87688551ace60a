# Nao with the head laser (Hokuyo URG-04LX), 3D ray casting.
include: [../robots/nao/robot.yaml, common.yaml]
localization:
  sensor: laser
  model: raycasting
  publish_particles_every: 5
  publish_particles_max: 1000
beams:
  min_range: 0.05
  max_range: 5.6
  max_beams: 100
raycast:
  sigma_hit: 0.05
  max_range: 5.6
