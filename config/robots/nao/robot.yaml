# hmcl's Nao H25 V4/V5 with a head-mounted Hokuyo URG-04LX and an Xtion-like depth camera.
# Another humanoid needs only another file like this one (URDF path and link names).
robot:
  urdf: nao.urdf                            # relative to this file
  torso_link: torso                         # the frame odometry and localization estimate
  left_sole_link: l_sole                    # sole frames: origin on the sole plane, z up
  right_sole_link: r_sole
  imu_frame: ImuTorsoAccelerometer_frame    # frame of the IMU channel
  laser_frame: laser_frame                  # frame of the SCAN channel (x forward, z up)
  depth_frame: depth_camera_frame           # frame of the DEPTH_POINTS channel (x forward, y left, z up)
  head_joints: HeadYaw HeadPitch            # joints between torso and head sensors (space or comma separated)
  mass_kg: 5.2                              # the URDF has no link masses (weight-relative force thresholds)

channels:
  joint_state: JOINT_STATE
  imu: IMU
  foot_contact: FOOT_CONTACT
  scan: SCAN
  depth_points: DEPTH_POINTS
  odometry: ODOMETRY
