// Feeds the simulated sensors straight into the walking odometry, recording both trajectories,
// the contact forces and which sole the odometry took as its reference, per tick.
#pragma once

#include "hmcl/geometry/geometry.hpp"
#include "hmcl/odometry/walking_odometry.hpp"
#include "hmcl/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hmcl::sim::testing {

class OdometrySink : public SimSink {
 public:
  OdometrySink(const kinematics::RobotModel& model, const kinematics::RobotConfig& robot,
               const odometry::OdometryConfig& config)
      : odometry_(model, robot, config) {}
  void groundTruth(int64_t, const TruthSample& truth) override { truth_.push_back(truth.torso); }
  void jointState(int64_t utime, const JointSample& joints) override {
    kinematics::JointPositions q;
    for (size_t i = 0; i < joints.names.size(); ++i) q[joints.names[i]] = joints.positions[i];
    const auto estimate = odometry_.addJointState(utime, q);
    ASSERT_TRUE(estimate);
    odom_.push_back(estimate->torso_in_odom);
    reference_left_.push_back(odometry_.referenceIsLeft());
    joints_.push_back(q);
  }
  void imu(int64_t utime, const ImuSample& imu) override {
    const Eigen::Vector2d rp = geometry::rollPitch(imu.orientation.toRotationMatrix());
    odometry_.addImu(utime, rp.x(), rp.y());
  }
  void footContact(int64_t utime, const ContactSample& c) override {
    odometry_.addFootContact(utime, c.left_force, c.right_force, c.left_contact, c.right_contact);
    forces_.push_back({c.left_force, c.right_force});
  }
  void laserScan(int64_t, const LaserScan&) override {}
  void depthPoints(int64_t, const std::vector<Eigen::Vector3f>&) override {}

  odometry::WalkingOdometry odometry_;
  std::vector<Eigen::Isometry3d> truth_, odom_;  // one per tick
  std::vector<bool> reference_left_;
  std::vector<std::pair<double, double>> forces_;  // left, right [N]
  std::vector<kinematics::JointPositions> joints_;
};

}  // namespace hmcl::sim::testing
