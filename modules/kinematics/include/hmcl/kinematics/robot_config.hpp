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
  std::vector<std::string> head_joints;             // e.g. HeadYaw, HeadPitch

  // Reads the `robot:` section of a config (or that section itself, when given it). Keys: urdf
  // (path relative to its file), torso_link, left_sole_link, right_sole_link (required); imu_frame,
  // laser_frame, depth_frame, head_joints (space- or comma-separated names) optional.
  static RobotConfig fromConfig(const hmcl::Config& robot_section);

  // Loads the URDF and checks that every configured link and joint exists in it; KinematicsError
  // naming the URDF file and the missing link or joint otherwise.
  RobotModel loadModel() const;
  void check(const RobotModel& model) const;
};

}  // namespace hmcl::kinematics
