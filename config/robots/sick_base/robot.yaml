# A wheeled base with a fixed planar laser 0.40 m above the floor (the robot of the real recording
# ../shared/data/real/fr079_first500.lcmlog): no joints, no IMU, no depth camera. Its ODOMETRY
# comes from the wheels (torso_height 0), so hmcl-odometry is not needed.
robot:
  urdf: sick_base.urdf      # relative to this file
  torso_link: base_link     # the frame odometry and localization estimate (on the floor)
  laser_frame: laser_frame  # frame of the SCAN channel (x forward, z up)

channels:
  scan: SCAN
  odometry: ODOMETRY

filter:
  planar: true              # drives on one floor: z, roll and pitch are not sampled
