# hmcl-sim defaults: robot, rates, gait, slip and sensor noise. A path file may override `gait`
# (its own `path.gait:`); tests and experiments use variants of this file (see noslip.yaml).
sim:
  robot_config: ../robots/nao/robot.yaml     # the same robot model the odometry uses
  mimic_joints: RHipYawPitch=LHipYawPitch    # published with the value of their source joint
  # Leg IK start [rad]: bent knees (a stretched leg is singular); other joints start at 0.
  ik_seed: LKneePitch=0.8 RKneePitch=0.8 LHipPitch=-0.4 RHipPitch=-0.4 LAnklePitch=-0.4 RAnklePitch=-0.4
  rate_hz: 100                  # joint states, IMU, foot contact, ground truth
  start_utime: 1000000000000000 # fixed epoch [us]
  map:
    resolution: 0.05            # exported OctoMap voxel size [m]
    cloud_spacing: 0.05         # exported point cloud sample spacing [m]
  gait:
    step_length: 0.10           # swing foot travel per step [m] (walking frame: half of it)
    step_width: 0.10            # lateral distance of the soles [m]
    turn_step_deg: 16           # swing foot yaw change per turning step [deg]
    side_step: 0.05             # swing foot travel per side step [m]
    step_duration: 0.45         # [s] per step, double support included
    double_support_fraction: 0.25
    swing_height: 0.02          # [m]
    torso_height: 0.29          # torso origin above the mean sole height [m]
    sway: 0.015                 # lateral sway towards the support foot [m]
    bob: 0.004                  # vertical bob amplitude [m]
    torso_roll_deg: 1.0         # roll wobble with the sway
    torso_pitch_deg: 2.0        # forward lean
    stand_time: 1.0             # still before the first and after the last step [s]
    max_step_height: 0.05       # footsteps changing height more than this are an error [m]
    body_radius: 0.1            # obstacles closer than this to the walking frame (10-45 cm up) are an error [m]
    sole_back: 0.045            # the sole's footprint about its frame, which must rest on one flat surface [m]
    sole_front: 0.085
    sole_half_width: 0.035
  slip:
    enabled: true
    # Slip of the support foot per step, (x, y, yaw) = systematic · (dx, dy, dyaw) of the commanded
    # torso step in the support-foot frame: 8 % short in x, 2 cm/m lateral drift, 3 deg/m yaw
    # (0.0524 rad/m), 5 % short on side steps and turns.
    systematic:
      - [-0.08, 0.0, 0.0]
      - [0.02, -0.05, 0.0]
      - [0.05236, 0.0, -0.05]
    translation_sigma: 0.0005       # random part per step [m] ...
    translation_sigma_per_m: 0.01   # ... plus this per metre of step
    yaw_sigma_deg: 0.05             # [deg] per step ...
    yaw_sigma_per_m_deg: 0.5        # ... plus per metre of step ...
    yaw_sigma_per_rad: 0.02         # ... plus per radian turned
  head:
    yaw_joint: HeadYaw
    pitch_joint: HeadPitch
    yaw_amplitude_deg: 20       # the head pans sinusoidally
    yaw_period_s: 8
    pitch_deg: 0
    pitch_amplitude_deg: 0
    pitch_period_s: 5
  laser:                        # Hokuyo URG-04LX-like, in robot.laser_frame
    enabled: true
    rate_hz: 10
    beams: 683
    fov_deg: 240
    min_range: 0.02
    max_range: 5.6
    range_sigma: 0.01           # [m] ...
    range_sigma_per_m: 0.005    # ... plus this per metre
    dropout_probability: 0.01   # reported as 0 (no return)
    max_range_probability: 0.005 # spurious max-range readings
  depth:                        # Xtion-like, in robot.depth_frame; points in x forward, y left, z up
    enabled: true
    rate_hz: 5
    width: 160
    height: 120
    hfov_deg: 58
    vfov_deg: 45
    min_depth: 0.5
    max_depth: 4.5
    depth_sigma_per_m2: 0.0028  # sigma = k · depth² (1.1 mm at 1 m ... 5.7 cm at 4.5 m)
    dropout_probability: 0.01
  imu:
    roll_pitch_sigma_deg: 0.2
    roll_pitch_bias_sigma_deg: 0.3   # one constant bias per run
    yaw_random_walk_deg: 0.05        # [deg/sqrt(s)]
    gyro_sigma: 0.005                # [rad/s]
    gyro_bias_sigma: 0.002           # [rad/s]
    accel_sigma: 0.05                # [m/s^2]
  encoders:
    sigma_deg: 0.05
    backlash_deg: 0.05          # dead band width; see docs/simulator.md for its odometry drift
    resolution_deg: 0.087890625      # 12 bit
  contact:
    mass_kg: 5.2
    force_sigma: 1.0            # [N]
    threshold: 10.0             # contact flag [N]
  mocap:
    position_sigma: 0.001       # [m]
    rotation_sigma_deg: 0.1
