# The wheeled base with a fixed SICK LMS (config/robots/sick_base), endpoint (likelihood-field) model, with the
# shipped filter defaults of common.yaml. The robot has no IMU and no joints, so only ODOMETRY and
# SCAN are used. For the real recording ../shared/data/real/fr079_first500.lcmlog start at its
# first ground-truth pose: --initial-pose 17.8615,0.2704,0,0,0,0.0830 (scripts/real_log.sh).
include: [../robots/sick_base/robot.yaml, common.yaml]
filter:
  # The global search weighs with a tempered likelihood field, whose basin is wide: the fixed
  # 20000 particles of common.yaml (about 40 per m² of geb079) found the real log's pose in 5 of 5
  # seeds (docs/localization.md), so the per-m² count of common.yaml is off here.
  global_particles_per_m2: 0
localization:
  publish_particles_every: 5
  publish_particles_max: 1000
sensors:
  # The LMS reports 81.91 m for "no return"; beyond 30 m its returns are sparse.
  laser: {min_range: 0.05, max_range: 30.0, max_beams: 100}
observation:   # no IMU and no joints: range beams only
  - {type: endpoint, sensor: laser, sigma: 0.05, effective_beams: 10, beam_skip: true}   # 100 of 360 beams 1.8° apart: correlated (docs/localization.md)
