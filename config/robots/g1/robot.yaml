# Unitree G1 (29 DoF, 33.3 kg) with a Livox MID-360 3D lidar and a RealSense D435, from the
# unmodified URDF in the shared data. The URDF has no sole frames: they are configured below.
robot:
  urdf: ../../../../shared/data/robots/g1/g1_29dof_rev_1_0.urdf   # relative to this file
  # The estimated frame: the pelvis, so the leg chains carry no waist joints; the waist joints
  # (pelvis -> torso_link) then move the sensors like a head does (head_joints).
  torso_link: pelvis
  left_sole_link: left_sole
  right_sole_link: right_sole
  frames:                          # sole frames the URDF lacks: on the sole plane below the ankle roll link
    left_sole:                     # (its contact points are 5 mm spheres at z = -0.03)
      parent: left_ankle_roll_link
      xyz: [0.0, 0.0, -0.035]
    right_sole:
      parent: right_ankle_roll_link
      xyz: [0.0, 0.0, -0.035]
  imu_frame: imu_in_pelvis         # fixed to the pelvis (imu_in_torso moves with the waist)
  depth_frame: d435_link           # RealSense D435 (x forward, y left, z up)
  lidar_frame: mid360_link         # Livox MID-360 (x forward, y left, z up)
  head_joints: waist_yaw_joint waist_roll_joint waist_pitch_joint   # between pelvis and the sensors

channels:
  joint_state: JOINT_STATE
  imu: IMU
  foot_contact: FOOT_CONTACT
  depth_points: DEPTH_POINTS
  odometry: ODOMETRY
