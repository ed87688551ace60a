<?xml version="1.0"?>
<!-- hmcl's Nao H25 V4/V5 model, written from Aldebaran's published link dimensions (NAO H25 "links"
     and "joints" tables): kinematics only, no meshes or inertia. Plus the sensor frames hmcl uses:
     a head-mounted Hokuyo URG-04LX (as on the laser-head Nao), an Xtion-like depth camera and the
     torso IMU. Frames: x forward, y left, z up, metres and radians. Joint zero = Aldebaran's zero. -->
<robot name="hmcl_nao_h25">
  <link name="torso"/>
  <link name="Neck"/>
  <link name="Head"/>
  <link name="laser_frame"/>
  <link name="depth_camera_frame"/>
  <link name="ImuTorsoAccelerometer_frame"/>
  <link name="LPelvis"/>
  <link name="LHip"/>
  <link name="LThigh"/>
  <link name="LTibia"/>
  <link name="LAnklePitch"/>
  <link name="l_ankle"/>
  <link name="l_sole"/>
  <link name="RPelvis"/>
  <link name="RHip"/>
  <link name="RThigh"/>
  <link name="RTibia"/>
  <link name="RAnklePitch"/>
  <link name="r_ankle"/>
  <link name="r_sole"/>
  <link name="LShoulder"/>
  <link name="LBicep"/>
  <link name="LElbow"/>
  <link name="LForeArm"/>
  <link name="l_wrist"/>
  <link name="l_gripper"/>
  <link name="RShoulder"/>
  <link name="RBicep"/>
  <link name="RElbow"/>
  <link name="RForeArm"/>
  <link name="r_wrist"/>
  <link name="r_gripper"/>
  <!-- NeckOffsetZ 126.5 mm -->
  <joint name="HeadYaw" type="revolute">
    <parent link="torso"/>
    <child link="Neck"/>
    <origin xyz="0 0 0.1265" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0857" upper="2.0857" effort="1.547" velocity="8.26797"/>
  </joint>
  <joint name="HeadPitch" type="revolute">
    <parent link="Neck"/>
    <child link="Head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.672" upper="0.5149" effort="1.532" velocity="7.19407"/>
  </joint>
  <!-- Hokuyo URG-04LX on a plate on top of the head: head top ~112 mm above the HeadPitch axis + ~36 mm to the scan plane (approximate mount) -->
  <joint name="laser_joint" type="fixed">
    <parent link="Head"/>
    <child link="laser_frame"/>
    <origin xyz="0 0 0.148" rpy="0 0 0"/>
  </joint>
  <!-- Xtion-like depth camera on the forehead, level with the head; body frame x forward, y left, z up (not optical) -->
  <joint name="depth_camera_joint" type="fixed">
    <parent link="Head"/>
    <child link="depth_camera_frame"/>
    <origin xyz="0.055 0 0.085" rpy="0 0 0"/>
  </joint>
  <!-- accelerometer position from the H25 sensor table -->
  <joint name="ImuTorsoAccelerometer_joint" type="fixed">
    <parent link="torso"/>
    <child link="ImuTorsoAccelerometer_frame"/>
    <origin xyz="-0.008 0.00606 0.027" rpy="0 0 0"/>
  </joint>
  <!-- HipOffsetY 50 mm, HipOffsetZ 85 mm; axis at 45 deg in the y-z plane -->
  <joint name="LHipYawPitch" type="revolute">
    <parent link="torso"/>
    <child link="LPelvis"/>
    <origin xyz="0 0.05 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0.707106781 -0.707106781"/>
    <limit lower="-1.145303" upper="0.74081" effort="3.348" velocity="4.16174"/>
  </joint>
  <joint name="LHipRoll" type="revolute">
    <parent link="LPelvis"/>
    <child link="LHip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.379472" upper="0.790477" effort="3.348" velocity="4.16174"/>
  </joint>
  <joint name="LHipPitch" type="revolute">
    <parent link="LHip"/>
    <child link="LThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.535889" upper="0.48409" effort="3.023" velocity="6.40239"/>
  </joint>
  <!-- ThighLength 100 mm -->
  <joint name="LKneePitch" type="revolute">
    <parent link="LThigh"/>
    <child link="LTibia"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.092346" upper="2.112528" effort="3.023" velocity="6.40239"/>
  </joint>
  <!-- TibiaLength 102.9 mm -->
  <joint name="LAnklePitch" type="revolute">
    <parent link="LTibia"/>
    <child link="LAnklePitch"/>
    <origin xyz="0 0 -0.1029" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.189516" upper="0.922747" effort="3.023" velocity="6.40239"/>
  </joint>
  <joint name="LAnkleRoll" type="revolute">
    <parent link="LAnklePitch"/>
    <child link="l_ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.39788" upper="0.769001" effort="3.348" velocity="4.16174"/>
  </joint>
  <!-- FootHeight 45.19 mm: sole plane below the ankle axes -->
  <joint name="LLeg_effector_fixedjoint" type="fixed">
    <parent link="l_ankle"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.04519" rpy="0 0 0"/>
  </joint>
  <!-- HipOffsetY 50 mm, HipOffsetZ 85 mm; axis at 45 deg in the y-z plane; one motor drives both hips -->
  <joint name="RHipYawPitch" type="revolute">
    <parent link="torso"/>
    <child link="RPelvis"/>
    <origin xyz="0 -0.05 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0.707106781 0.707106781"/>
    <limit lower="-1.145303" upper="0.74081" effort="3.348" velocity="4.16174"/>
    <mimic joint="LHipYawPitch" multiplier="1" offset="0"/>
  </joint>
  <joint name="RHipRoll" type="revolute">
    <parent link="RPelvis"/>
    <child link="RHip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.790477" upper="0.379472" effort="3.348" velocity="4.16174"/>
  </joint>
  <joint name="RHipPitch" type="revolute">
    <parent link="RHip"/>
    <child link="RThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.535889" upper="0.48409" effort="3.023" velocity="6.40239"/>
  </joint>
  <!-- ThighLength 100 mm -->
  <joint name="RKneePitch" type="revolute">
    <parent link="RThigh"/>
    <child link="RTibia"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.092346" upper="2.112528" effort="3.023" velocity="6.40239"/>
  </joint>
  <!-- TibiaLength 102.9 mm -->
  <joint name="RAnklePitch" type="revolute">
    <parent link="RTibia"/>
    <child link="RAnklePitch"/>
    <origin xyz="0 0 -0.1029" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.1863" upper="0.932056" effort="3.023" velocity="6.40239"/>
  </joint>
  <joint name="RAnkleRoll" type="revolute">
    <parent link="RAnklePitch"/>
    <child link="r_ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.768992" upper="0.397935" effort="3.348" velocity="4.16174"/>
  </joint>
  <!-- FootHeight 45.19 mm: sole plane below the ankle axes -->
  <joint name="RLeg_effector_fixedjoint" type="fixed">
    <parent link="r_ankle"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.04519" rpy="0 0 0"/>
  </joint>
  <!-- ShoulderOffsetY 98 mm, ShoulderOffsetZ 100 mm -->
  <joint name="LShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="LShoulder"/>
    <origin xyz="0 0.098 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0857" upper="2.0857" effort="1.329" velocity="8.26797"/>
  </joint>
  <joint name="LShoulderRoll" type="revolute">
    <parent link="LShoulder"/>
    <child link="LBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3142" upper="1.3265" effort="1.7835" velocity="7.19407"/>
  </joint>
  <!-- UpperArmLength 105 mm, ElbowOffsetY 15 mm -->
  <joint name="LElbowYaw" type="revolute">
    <parent link="LBicep"/>
    <child link="LElbow"/>
    <origin xyz="0.105 0.015 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0857" upper="2.0857" effort="1.547" velocity="8.26797"/>
  </joint>
  <joint name="LElbowRoll" type="revolute">
    <parent link="LElbow"/>
    <child link="LForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5446" upper="-0.0349" effort="1.532" velocity="7.19407"/>
  </joint>
  <!-- LowerArmLength 55.95 mm -->
  <joint name="LWristYaw" type="revolute">
    <parent link="LForeArm"/>
    <child link="l_wrist"/>
    <origin xyz="0.05595 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8238" upper="1.8238" effort="0.4075" velocity="24.6229"/>
  </joint>
  <!-- HandOffsetX 57.75 mm, HandOffsetZ 12.31 mm. LHand is the hand opening (0 closed .. 1 open) as the
       Nao reports it; modelled as a revolute joint, as the nao_robot URDF does, so joint states that carry it are known. -->
  <joint name="LHand" type="revolute">
    <parent link="l_wrist"/>
    <child link="l_gripper"/>
    <origin xyz="0.05775 0 -0.01231" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="0.292" velocity="8.33"/>
  </joint>
  <!-- ShoulderOffsetY 98 mm, ShoulderOffsetZ 100 mm -->
  <joint name="RShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="RShoulder"/>
    <origin xyz="0 -0.098 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0857" upper="2.0857" effort="1.329" velocity="8.26797"/>
  </joint>
  <joint name="RShoulderRoll" type="revolute">
    <parent link="RShoulder"/>
    <child link="RBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3265" upper="0.3142" effort="1.7835" velocity="7.19407"/>
  </joint>
  <!-- UpperArmLength 105 mm, ElbowOffsetY 15 mm -->
  <joint name="RElbowYaw" type="revolute">
    <parent link="RBicep"/>
    <child link="RElbow"/>
    <origin xyz="0.105 -0.015 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0857" upper="2.0857" effort="1.547" velocity="8.26797"/>
  </joint>
  <joint name="RElbowRoll" type="revolute">
    <parent link="RElbow"/>
    <child link="RForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0349" upper="1.5446" effort="1.532" velocity="7.19407"/>
  </joint>
  <!-- LowerArmLength 55.95 mm -->
  <joint name="RWristYaw" type="revolute">
    <parent link="RForeArm"/>
    <child link="r_wrist"/>
    <origin xyz="0.05595 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8238" upper="1.8238" effort="0.4075" velocity="24.6229"/>
  </joint>
  <!-- HandOffsetX 57.75 mm, HandOffsetZ 12.31 mm. RHand is the hand opening (0 closed .. 1 open) as the
       Nao reports it; modelled as a revolute joint, as the nao_robot URDF does, so joint states that carry it are known. -->
  <joint name="RHand" type="revolute">
    <parent link="r_wrist"/>
    <child link="r_gripper"/>
    <origin xyz="0.05775 0 -0.01231" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="0.292" velocity="8.33"/>
  </joint>
</robot>
