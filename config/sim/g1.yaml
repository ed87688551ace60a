# hmcl-sim for the Unitree G1 (config/robots/g1/robot.yaml): its gait, the waist moving the sensors,
# a Livox MID-360 3D lidar and a RealSense D435; no 2D laser. Noise and slip as default.yaml.
include: default.yaml
sim:
  robot_config: ../robots/g1/robot.yaml
  mimic_joints: ""                # the G1 has none
  # Leg IK start [rad]: bent knees (a stretched leg is singular).
  ik_seed: >-
    left_knee_joint=0.6 right_knee_joint=0.6 left_hip_pitch_joint=-0.3 right_hip_pitch_joint=-0.3
    left_ankle_pitch_joint=-0.3 right_ankle_pitch_joint=-0.3
  gait:
    step_length: 0.30           # swing foot travel per step [m] (walking frame: half of it)
    step_width: 0.22            # the hips are 0.233 m apart
    turn_step_deg: 20
    side_step: 0.10
    step_duration: 0.6
    double_support_fraction: 0.25
    swing_height: 0.05
    torso_height: 0.72          # pelvis origin above the soles (0.79 m with straight legs)
    sway: 0.035
    bob: 0.008
    torso_roll_deg: 1.0
    torso_pitch_deg: 0.0
    max_step_height: 0.08
    body_radius: 0.2
    sole_back: 0.05             # footprint about the sole frame: the URDF's contact points
    sole_front: 0.12
    sole_half_width: 0.03
  head:                         # the waist turns the torso (and its sensors) on the pelvis
    yaw_joint: waist_yaw_joint
    pitch_joint: waist_pitch_joint
    yaw_amplitude_deg: 15
    yaw_period_s: 8
    pitch_deg: 0
    pitch_amplitude_deg: 3
    pitch_period_s: 5
  laser:
    enabled: false
  depth:                        # RealSense D435 (848 x 480 depth, decimated), in robot.depth_frame
    enabled: true
    rate_hz: 5
    width: 106
    height: 60
    hfov_deg: 87
    vfov_deg: 58
    min_depth: 0.3
    max_depth: 6.0
    depth_sigma_per_m2: 0.008   # 2 % at 2.5 m
    dropout_probability: 0.02
  lidar:                        # Livox MID-360, in robot.lidar_frame, channel LIDAR_POINTS
    enabled: true
    rate_hz: 10
    points_per_second: 200000   # the sensor's native rate ...
    decimation: 10              # ... of which every 10th is cast and published: 2000 points per frame
    min_elevation_deg: -7
    max_elevation_deg: 52
    min_range: 0.1
    max_range: 40.0
    range_sigma: 0.02
    dropout_probability: 0.01
  contact:
    mass_kg: 33.34              # the URDF's total mass
    force_sigma: 3.0            # [N]
    threshold: 30.0             # the robot's own contact flag [N]
