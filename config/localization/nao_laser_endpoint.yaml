# Nao with the head laser, endpoint (likelihood-field) model.
include: [../robots/nao/robot.yaml, common.yaml]
sensors:
  laser: {min_range: 0.05, max_range: 5.6, max_beams: 100}
observation:
  - {type: endpoint, sensor: laser, sigma: 0.05, effective_beams: 20, beam_skip: true}   # 100 of 683 beams 2.4° apart: correlated (docs/localization.md)
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
