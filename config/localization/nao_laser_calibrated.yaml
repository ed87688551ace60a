# nao_laser.yaml with the motion model calibrated by hmcl-calibrate (config/calibration/nao_sim.yaml,
# fitted on simulated calibration sessions; see docs/calibration.md). The calibration file comes
# before common.yaml: among includes the first listed wins, so its motion: replaces common.yaml's.
include: [../robots/nao/robot.yaml, ../calibration/nao_sim.yaml, common.yaml]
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
