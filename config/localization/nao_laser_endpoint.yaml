# Nao with the head laser, endpoint (likelihood-field) model.
include: [../robots/nao/robot.yaml, common.yaml]
localization:
  sensor: laser
  model: endpoint
beams:
  min_range: 0.05
  max_range: 5.6
  max_beams: 100
endpoint:
  sigma: 0.05
  max_range: 5.6
