// Which URDF links and joints play which role: the robot section of the config.
#pragma once

#include "hmcl/core/config.hpp"
#include "hmcl/kinematics/robot_model.hpp"

#include <string>
#include <vector>

namespace hmcl::kinematics {

struct RobotConfig {
  std::string urdf_path;  // absolute, or relative to the working directory
  std::string torso_link, left_sole_link, right_sole_link;
  std::string imu_frame, laser_frame, depth_frame;  // "" when the robot has no such sensor
  std::string lidar_frame;                          // 3D lidar (point_cloud_t), "" when none
  std::vector<std::string> head_joints;             // e.g. HeadYaw, HeadPitch
  double mass_kg = 0;                               // 0: the URDF's total mass
  std::vector<FixedFrame> frames;                   // configured links the URDF lacks (robot.frames)

  // Reads the `robot:` section of a config (or that section itself, when given it). Keys: urdf
  // (path relative to its file), torso_link (required); left_sole_link, right_sole_link (legged
  // odometry and the simulator require them: requireSoles); imu_frame,
  // laser_frame, depth_frame, lidar_frame, head_joints (space- or comma-separated names), mass_kg optional.
  // `frames.NAME: {parent: LINK, xyz: [x, y, z], rpy: [r, p, y]}` adds a configured link NAME that
  // the URDF lacks (a sole below the ankle, say) as a fixed offset from LINK; the URDF is unchanged.
  static RobotConfig fromConfig(const hmcl::Config& robot_section);

  // Loads the URDF (plus `frames`) and checks that every configured link and joint exists in it; KinematicsError
  // naming the URDF file and the missing link or joint otherwise.
  RobotModel loadModel() const;
  // KinematicsError naming `who` when a sole link is not configured.
  void requireSoles(const std::string& who) const;
  void check(const RobotModel& model) const;
  // robot.mass_kg when set, else the URDF's total mass; KinematicsError when both are 0.
  double massKg(const RobotModel& model) const;
};

}  // namespace hmcl::kinematics
