# Nao with the head laser (Hokuyo URG-04LX), 3D ray casting.
include: [../robots/nao/robot.yaml, common.yaml]
localization:
  publish_particles_every: 5
  publish_particles_max: 1000
sensors:
  laser: {min_range: 0.05, max_range: 5.6, max_beams: 100}
observation:
  - {type: raycast, sensor: laser, sigma_hit: 0.05, beam_skip: true}   # global search too; beam skipping while tracking (docs/localization.md)
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
