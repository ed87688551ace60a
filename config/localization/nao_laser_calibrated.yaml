# nao_laser.yaml with the motion model calibrated by hmcl-calibrate (config/calibration/nao_sim.yaml,
# fitted on simulated calibration sessions; see docs/calibration.md). The calibration file comes
# before nao_laser.yaml: among includes the first listed wins, so its motion: replaces common.yaml's.
include: [../calibration/nao_sim.yaml, nao_laser.yaml]
