# hmcl-odometry for the Unitree G1: the load-share support rule with weight-relative thresholds
# (the defaults, spelled out; docs/odometry.md "Which rule fits").
include: robot.yaml

odometry:
  support_source: auto          # FOOT_CONTACT once it has spoken, kinematics before
  contact:
    rule: load_share            # the sole carrying more of the weight is the reference
    load_share_hysteresis: 0.1  # ... once it carries 10 % of the weight more than the other
    on_weight_fraction: 0.3     # support report: a sole is down above 30 % of 33.3 kg x g ...
    off_weight_fraction: 0.15   # ... and up below 15 %
  imu_max_age_s: 0.1
