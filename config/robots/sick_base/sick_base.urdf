<?xml version="1.0"?>
<!-- A wheeled base with a fixed planar laser (SICK LMS, as on the robot of the Freiburg 079
     recording): kinematics only. base_link is the frame ODOMETRY and POSE_ESTIMATE describe: its
     origin on the floor, under the laser, x forward, z up. The laser is about 0.40 m above the
     floor (0.36-0.44 m fits that log best). Metres and radians. -->
<robot name="hmcl_sick_base">
  <link name="base_link"/>
  <link name="laser_frame"/>
  <joint name="laser_mount" type="fixed">
    <parent link="base_link"/>
    <child link="laser_frame"/>
    <origin xyz="0 0 0.40" rpy="0 0 0"/>
  </joint>
</robot>
