// Whole-legs inverse kinematics: joint angles of both legs (and a free torso yaw) that put both
// soles at target poses for a desired torso pose. Damped Gauss-Newton on the URDF chains' FK, so
// humanoids whose legs share a joint (the Nao's HipYawPitch) are solved jointly.
#pragma once

#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/kinematics/robot_model.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace hmcl::sim {

class LegIk {
 public:
  // `seed`: start positions by joint name (bent knees: a stretched leg is singular); others start
  // at 0 clamped to their limits.
  LegIk(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
        const kinematics::JointPositions& seed = {});

  struct Result {
    double position_error = 0;       // largest sole position error [m]
    double rotation_error = 0;       // largest sole rotation error [rad]
    double torso_yaw_offset = 0;     // yaw added to the desired torso to make the targets reachable [rad]
    double torso_height_offset = 0;  // height added to the desired torso, likewise [m]
    int iterations = 0;
  };
  // Solves from the previous solution (warm start). Poses in any common frame. The torso keeps
  // its desired x, y, roll and pitch; its yaw and height may change a little (Result offsets).
  Result solve(const Eigen::Isometry3d& torso, const Eigen::Isometry3d& left_sole, const Eigen::Isometry3d& right_sole);

  // Current solution: the independent leg joints.
  const std::vector<std::string>& jointNames() const { return names_; }
  const std::vector<double>& jointPositions() const { return q_; }
  // Sole poses in the torso frame for the current solution.
  Eigen::Isometry3d leftSoleInTorso() const;
  Eigen::Isometry3d rightSoleInTorso() const;

 private:
  Eigen::Isometry3d chainPose(int leg, const std::vector<double>& q) const;

  kinematics::KinematicChain chains_[2];
  std::vector<int> index_[2];  // chain joint i -> index into q_
  std::vector<std::string> names_;
  std::vector<double> q_, lower_, upper_;
  double yaw_offset_ = 0.0, height_offset_ = 0.0;
};

}  // namespace hmcl::sim
