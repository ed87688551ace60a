// A synthetic no-slip walk on flat ground for odometry tests: footsteps from a list of centre
// poses, a swing foot lifted along a smooth arc, the torso over the midpoint of the feet, and the
// leg joint angles by Gauss-Newton IK through hmcl's own chains (both legs at once, since the
// Nao's hips share one yaw-pitch motor; the torso yaw is left free for that).
#pragma once

#include "hmcl/kinematics/robot_config.hpp"
#include "hmcl/kinematics/robot_model.hpp"
#include "hmcl/odometry/walking_odometry.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace hmcl::test {

struct Pose2 {
  double x, y, yaw;
};

struct WalkParams {
  double torso_height = 0.30;      // torso origin above the ground [m]
  double half_stance_width = 0.05;  // sole origin from the centre line [m]
  double lift_height = 0.02;       // swing foot apex [m]
  int double_support_samples = 10;  // at 100 Hz
  int single_support_samples = 30;
  int initial_samples = 20;          // standing still before the first step
  bool left_foot_first = true;
  double weight_n = 50.0;            // body weight on the soles [N]
  // Double support: the load moves linearly from the old to the new support sole (else half each).
  bool load_transfer = false;
  // Late in double support (once the new sole carries toe_roll_from of the load), the old support
  // sole rolls about its toe (heel up) to this angle, as heavy robots' feet do before lift-off [deg].
  double toe_roll_deg = 0.0;
  double toe_roll_from = 0.7;
  double toe_x = 0.10;               // toe line in the sole frame [m]
  kinematics::JointPositions ik_seed;  // IK start (bent knees); empty: the Nao's names
  int64_t start_utime = 1000000;
  int64_t period_us = 10000;
};

struct WalkSample {
  int64_t utime;
  Eigen::Isometry3d torso_in_world, left_sole_in_world, right_sole_in_world;
  kinematics::JointPositions q;  // every movable joint of the model (non-leg joints at 0), plus mimics
  double left_force_n, right_force_n;
  odometry::Support support;  // the truth: which feet are on the ground
  double walked_m;            // path length of the torso so far
};

// Steps the feet through `centres` (each foot in turn moves to the next centre, then the trailing
// foot joins at the last one). Throws std::runtime_error if the IK does not converge.
std::vector<WalkSample> simulateWalk(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
                                     const std::vector<Pose2>& centres, const WalkParams& params = {});

// Centre poses for the walks of the tests.
std::vector<Pose2> straightLine(double length_m, double step_m);
std::vector<Pose2> turnInPlace(double angle_rad, double step_rad);
std::vector<Pose2> sideways(double distance_m, double step_m);
std::vector<Pose2> arc(double radius_m, double angle_rad, double step_m);

}  // namespace hmcl::test
