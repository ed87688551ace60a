// The walking odometry on synthetic no-slip walks (IK through hmcl's Nao chains) and on bad input.
#include "synthetic_walk.hpp"

#include "hmcl/odometry/walking_odometry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

namespace {

using hmcl::kinematics::JointPositions;
using hmcl::kinematics::RobotConfig;
using hmcl::kinematics::RobotModel;
using hmcl::odometry::OdometryConfig;
using hmcl::odometry::OdometryEstimate;
using hmcl::odometry::Support;
using hmcl::odometry::WalkingOdometry;
using hmcl::test::WalkSample;

const std::string kConfigDir = std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/";

RobotConfig naoRobot() { return RobotConfig::fromConfig(hmcl::Config::load(kConfigDir + "robot.yaml")); }

struct Feed {
  bool contact = true;
  bool imu = true;
};

std::vector<std::optional<OdometryEstimate>> run(WalkingOdometry& odometry, const std::vector<WalkSample>& walk,
                                                 Feed feed) {
  std::vector<std::optional<OdometryEstimate>> out;
  for (const auto& s : walk) {
    if (feed.imu) odometry.addImu(s.utime, 0.0, 0.0);  // the synthetic torso stays upright
    if (feed.contact) odometry.addFootContact(s.utime, s.left_force_n, s.right_force_n);
    out.push_back(odometry.addJointState(s.utime, s.q));
  }
  return out;
}

struct Errors {
  double max_position_per_m = 0;  // max over samples of error / max(walked, 1 m)
  double max_position = 0, final_position = 0, max_rotation = 0;
};

// The odom frame is the first reference sole (the left one: the walk starts in double support).
Errors compare(const std::vector<WalkSample>& walk, const std::vector<std::optional<OdometryEstimate>>& est,
               bool only_double_support = false) {
  const Eigen::Isometry3d world_to_odom = walk.front().left_sole_in_world.inverse();
  Errors e;
  for (size_t i = 0; i < walk.size(); ++i) {
    if (!est[i]) {
      ADD_FAILURE() << "sample " << i << " rejected";
      continue;
    }
    if (only_double_support && walk[i].support != Support::Double) continue;
    const Eigen::Isometry3d truth = world_to_odom * walk[i].torso_in_world;
    const Eigen::Isometry3d diff = truth.inverse() * est[i]->torso_in_odom;
    const double position = diff.translation().norm();
    e.max_position = std::max(e.max_position, position);
    e.max_position_per_m = std::max(e.max_position_per_m, position / std::max(walk[i].walked_m, 1.0));
    e.max_rotation = std::max(e.max_rotation, Eigen::AngleAxisd(diff.linear()).angle());
    e.final_position = position;
  }
  return e;
}

// Reference changes: the walk starts on the left sole; each single support on the other foot is one.
int64_t trueStepCount(const std::vector<WalkSample>& walk) {
  bool reference_left = true;
  int64_t steps = 0;
  for (const auto& s : walk) {
    if (s.support != Support::Double && (s.support == Support::Left) != reference_left) {
      reference_left = !reference_left;
      ++steps;
    }
  }
  return steps;
}

struct WalkCase {
  std::string name;
  std::vector<hmcl::test::Pose2> centres;
  bool left_first;
};

class SyntheticWalk : public ::testing::TestWithParam<WalkCase> {
 protected:
  RobotConfig robot_ = naoRobot();
  RobotModel model_ = robot_.loadModel();
};

TEST_P(SyntheticWalk, ContactDrivenOdometryReproducesTheTrueTorsoTrajectory) {
  hmcl::test::WalkParams params;
  params.left_foot_first = GetParam().left_first;
  const auto walk = hmcl::test::simulateWalk(model_, robot_, GetParam().centres, params);
  OdometryConfig config;
  config.support_source = OdometryConfig::SupportSource::Contact;
  config.contact_rule = OdometryConfig::ContactRule::Threshold;
  WalkingOdometry odometry(model_, robot_, config);
  const auto est = run(odometry, walk, {});
  const Errors e = compare(walk, est);
  // Auto (the Nao's shipped config) uses the contacts as soon as they arrive: the same result.
  OdometryConfig auto_config;
  auto_config.contact_rule = OdometryConfig::ContactRule::Threshold;
  WalkingOdometry auto_odometry(model_, robot_, auto_config);
  const auto auto_est = run(auto_odometry, walk, {});
  for (size_t i = 0; i < walk.size(); ++i) {
    ASSERT_TRUE(auto_est[i] && est[i]);
    ASSERT_EQ(auto_est[i]->support, est[i]->support) << "sample " << i;
    ASSERT_TRUE(auto_est[i]->torso_in_odom.isApprox(est[i]->torso_in_odom, 1e-12)) << "sample " << i;
  }
  std::cout << GetParam().name << ": " << walk.size() << " samples, " << walk.back().walked_m
            << " m walked; max torso error " << e.max_position * 1e3 << " mm (" << e.max_position_per_m * 1e3
            << " mm/m), final " << e.final_position * 1e3 << " mm, max rotation error " << e.max_rotation << " rad\n";
  EXPECT_LT(e.max_position_per_m, 1e-3);
  EXPECT_LT(e.max_rotation, 1e-6);
  // The walk itself went where it was asked to: the torso ends over the last centre pose.
  const auto& goal = GetParam().centres.back();
  const Eigen::Isometry3d& end = walk.back().torso_in_world;
  EXPECT_NEAR(end.translation().x(), goal.x, 1e-9);
  EXPECT_NEAR(end.translation().y(), goal.y, 1e-9);
  EXPECT_NEAR(std::atan2(end.linear()(1, 0), end.linear()(0, 0)), goal.yaw, 1e-9);

  // The support follows the contacts exactly, and the reference changes exactly when the other foot
  // becomes the only one on the ground.
  bool reference_left = true;
  int64_t steps = 0;
  for (size_t i = 0; i < walk.size(); ++i) {
    if (walk[i].support != Support::Double && (walk[i].support == Support::Left) != reference_left) {
      reference_left = !reference_left;
      ++steps;
    }
    ASSERT_TRUE(est[i]);
    ASSERT_EQ(est[i]->support, walk[i].support) << "sample " << i;
    ASSERT_EQ(est[i]->step_count, steps) << "sample " << i;
    EXPECT_NEAR(est[i]->torso_height, params.torso_height, 1e-9) << "sample " << i;
  }
  EXPECT_GT(steps, 4);
  EXPECT_EQ(steps, trueStepCount(walk));
  EXPECT_EQ(odometry.counts().accepted, static_cast<int64_t>(walk.size()));
  EXPECT_EQ(odometry.counts().rejected(), 0);
}

TEST_P(SyntheticWalk, KinematicSupportDetectionWithoutContactSensors) {
  hmcl::test::WalkParams params;
  params.left_foot_first = GetParam().left_first;
  const auto walk = hmcl::test::simulateWalk(model_, robot_, GetParam().centres, params);
  OdometryConfig config;  // auto: no FOOT_CONTACT arrives, so the lower sole is the support
  WalkingOdometry odometry(model_, robot_, config);
  const auto est = run(odometry, walk, {false, true});
  const Errors all = compare(walk, est);
  const Errors in_double = compare(walk, est, true);
  std::cout << GetParam().name << " (kinematic support): max torso error " << all.max_position * 1e3
            << " mm, in double support " << in_double.max_position * 1e3 << " mm ("
            << in_double.max_position_per_m * 1e3 << " mm/m), final " << all.final_position * 1e3 << " mm\n";
  // While the old support foot rises inside the double-support band the torso follows it: by about
  // band + hysteresis (3 mm), and the foot also moves forward while it rises (3.2 mm seen). Once both
  // feet are down again the error is gone.
  EXPECT_LT(all.max_position, 0.005);
  EXPECT_LT(in_double.max_position_per_m, 1e-3);
  EXPECT_LT(all.final_position, 1e-6);
  EXPECT_EQ(est.back()->step_count, trueStepCount(walk));
}

INSTANTIATE_TEST_SUITE_P(
    Walks, SyntheticWalk,
    ::testing::Values(WalkCase{"Straight2m", hmcl::test::straightLine(2.0, 0.05), true},
                      WalkCase{"TurnInPlace90deg", hmcl::test::turnInPlace(M_PI / 2, 0.2), true},
                      WalkCase{"SidestepsRight", hmcl::test::sideways(-0.3, 0.03), false},
                      WalkCase{"CurveRadius1m", hmcl::test::arc(1.0, M_PI / 3, 0.05), true}),
    [](const ::testing::TestParamInfo<WalkCase>& info) { return info.param.name; });

class OdometryInput : public ::testing::Test {
 protected:
  void SetUp() override {
    // Standing still in double support.
    stand_ = hmcl::test::simulateWalk(model_, robot_, {{0, 0, 0}}, {}).front().q;
  }
  RobotConfig robot_ = naoRobot();
  RobotModel model_ = robot_.loadModel();
  JointPositions stand_;
};

TEST_F(OdometryInput, BadJointStatesAreSkippedAndCounted) {
  WalkingOdometry odometry(model_, robot_, OdometryConfig{});
  ASSERT_TRUE(odometry.addJointState(1000, stand_));

  JointPositions unknown = stand_;
  unknown["LToe"] = 0.1;
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(odometry.addJointState(2000, unknown));
  JointPositions missing = stand_;
  missing.erase("RKneePitch");
  EXPECT_FALSE(odometry.addJointState(3000, missing));
  JointPositions nan = stand_;
  nan["LAnklePitch"] = std::nan("");
  EXPECT_FALSE(odometry.addJointState(4000, nan));
  JointPositions inf = stand_;
  inf["HeadYaw"] = INFINITY;  // not a leg joint, still refused: never compute from garbage
  EXPECT_FALSE(odometry.addJointState(4500, inf));
  EXPECT_FALSE(odometry.addJointState(1000, stand_));  // same time as the last accepted sample
  EXPECT_FALSE(odometry.addJointState(500, stand_));   // backwards
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, ::testing::HasSubstr("joint_state skipped: unknown joints: LToe at utime 2000"));
  EXPECT_THAT(err, ::testing::HasSubstr("joint_state skipped: missing joints: RKneePitch at utime 3000"));
  EXPECT_THAT(err, ::testing::HasSubstr("joint_state skipped: NaN/inf positions: LAnklePitch at utime 4000"));

  const auto good = odometry.addJointState(5000, stand_);
  ASSERT_TRUE(good);
  EXPECT_TRUE(good->torso_in_odom.matrix().allFinite());
  EXPECT_EQ(odometry.counts().accepted, 2);
  EXPECT_EQ(odometry.counts().unknown_joints, 1);
  EXPECT_EQ(odometry.counts().missing_joints, 1);
  EXPECT_EQ(odometry.counts().non_finite, 2);
  EXPECT_EQ(odometry.counts().time_backwards, 2);
}

TEST_F(OdometryInput, ContactHysteresis) {
  OdometryConfig config;
  config.contact_rule = OdometryConfig::ContactRule::Threshold;
  config.contact_on_force_n = 15;
  config.contact_off_force_n = 8;
  WalkingOdometry odometry(model_, robot_, config);
  const std::vector<std::pair<double, Support>> left_force_to_support = {
      {10, Support::Right},   // below on: not yet in contact
      {20, Support::Double},  // above on
      {10, Support::Double},  // between off and on: stays
      {5, Support::Right},    // below off
      {12, Support::Right},   // between: stays out
      {16, Support::Double}};
  int64_t t = 1000;
  for (const auto& [force, expected] : left_force_to_support) {
    odometry.addFootContact(t, force, 40.0);
    const auto est = odometry.addJointState(t, stand_);
    ASSERT_TRUE(est);
    EXPECT_EQ(est->support, expected) << "left force " << force;
    t += 10000;
  }
}

TEST_F(OdometryInput, ContactAppliesFromItsOwnTimestamp) {
  OdometryConfig config;
  WalkingOdometry odometry(model_, robot_, config);
  odometry.addFootContact(1000, 40, 40);
  odometry.addFootContact(3000, 0, 40);  // later than the joint state below: not yet
  const auto est = odometry.addJointState(2000, stand_);
  ASSERT_TRUE(est);
  EXPECT_EQ(est->support, Support::Double);
  EXPECT_EQ(odometry.addJointState(3000, stand_)->support, Support::Right);
}

TEST_F(OdometryInput, TorsoHeightIsGravityAligned) {
  WalkingOdometry odometry(model_, robot_, OdometryConfig{});
  const auto level = odometry.addJointState(1000, stand_);
  ASSERT_TRUE(level);
  EXPECT_NEAR(level->torso_height, 0.30, 1e-9);  // no IMU: the first sole is level
  // A pitched torso over the same joints: the sole is then pitched too and the vertical distance changes.
  WalkingOdometry tilted(model_, robot_, OdometryConfig{});
  const double pitch = 0.2;
  tilted.addImu(1000, 0.0, pitch);
  const auto est = tilted.addJointState(1000, stand_);
  ASSERT_TRUE(est);
  const auto chain = model_.chain("torso", "l_sole");
  const Eigen::Vector3d sole_in_torso = chain.pose(stand_).translation();
  const Eigen::Vector3d rotated = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * sole_in_torso;
  EXPECT_NEAR(est->torso_height, -rotated.z(), 1e-12);
  EXPECT_GT(std::abs(est->torso_height - 0.30), 1e-3);
}

TEST(OdometryConfig, ReadsTheNaoOdometryYaml) {
  const auto config = hmcl::Config::load(kConfigDir + "odometry.yaml");
  const OdometryConfig c = OdometryConfig::fromConfig(config);
  EXPECT_EQ(c.support_source, OdometryConfig::SupportSource::Auto);
  EXPECT_EQ(c.contact_rule, OdometryConfig::ContactRule::Threshold);
  EXPECT_DOUBLE_EQ(c.contact_on_force_n, 15.0);
  EXPECT_DOUBLE_EQ(c.contact_off_force_n, 8.0);
  EXPECT_DOUBLE_EQ(c.double_support_band_m, 0.002);
  EXPECT_DOUBLE_EQ(c.hysteresis_m, 0.001);
  EXPECT_THROW(OdometryConfig::fromConfig(hmcl::Config::fromString("odometry:\n  support_source: guess\n")),
               hmcl::ConfigError);
  EXPECT_THROW(OdometryConfig::fromConfig(
                   hmcl::Config::fromString("odometry:\n  contact:\n    on_force_n: 5\n    off_force_n: 9\n")),
               hmcl::ConfigError);
  EXPECT_THROW(OdometryConfig::fromConfig(hmcl::Config::fromString(
                   "odometry:\n  contact:\n    on_force_n: 15\n    on_weight_fraction: 0.3\n")),
               hmcl::ConfigError);
  const OdometryConfig defaults = OdometryConfig::fromConfig(hmcl::Config::fromString("odometry: {}\n"));
  EXPECT_EQ(defaults.contact_rule, OdometryConfig::ContactRule::LoadShare);
  EXPECT_DOUBLE_EQ(defaults.contact_on_force_n, 0.0);  // relative to the weight
}

}  // namespace

// Another robot description by configuration alone: the nao_robot package's URDF (root base_link,
// finger joints, no laser or depth camera), named only in a robot section.
TEST(OtherRobotByConfig, ThirdPartyNaoUrdfNeedsNoCodeChange) {
  const std::string urdf = std::string(HMCL_SHARED_DATA_DIR) + "/robots/nao/naoV50.urdf";
  if (!std::filesystem::exists(urdf)) GTEST_SKIP() << "third-party Nao URDF not found at " << urdf;
  const auto config = hmcl::Config::fromString("robot:\n  urdf: " + urdf +
                                               "\n  torso_link: torso\n  left_sole_link: l_sole\n"
                                               "  right_sole_link: r_sole\n  imu_frame: ImuTorsoGyrometer_frame\n"
                                               "  head_joints: HeadYaw, HeadPitch\n");
  const RobotConfig robot = RobotConfig::fromConfig(config);
  const RobotModel model = robot.loadModel();
  EXPECT_EQ(model.rootLink(), "base_link");
  const auto walk = hmcl::test::simulateWalk(model, robot, hmcl::test::arc(1.0, 0.5, 0.05));
  OdometryConfig odometry_config;
  WalkingOdometry odometry(model, robot, odometry_config);
  const auto est = run(odometry, walk, {});
  const Errors e = compare(walk, est);
  std::cout << "naoV50.urdf, " << walk.back().walked_m << " m arc: max torso error " << e.max_position * 1e3
            << " mm\n";
  EXPECT_LT(e.max_position_per_m, 1e-3);
  EXPECT_EQ(est.back()->step_count, trueStepCount(walk));
}
