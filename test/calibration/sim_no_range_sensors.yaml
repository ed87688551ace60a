# hmcl-sim defaults without the laser and the depth camera: calibration needs only joint states,
# IMU, foot contacts and ground truth, and the logs are much faster to make.
include: ../../config/sim/default.yaml
sim:
  laser:
    enabled: false
  depth:
    enabled: false
