# No slip and ideal joint encoders: the odometry should then match the ground truth exactly
# (tests, and a baseline for experiments). Everything else as default.yaml.
include: default.yaml
sim:
  robot_config: ../robots/nao/robot.yaml
  mimic_joints: RHipYawPitch=LHipYawPitch
  slip:
    enabled: false
  encoders:
    sigma_deg: 0.0
    backlash_deg: 0.0
    resolution_deg: 0.0
