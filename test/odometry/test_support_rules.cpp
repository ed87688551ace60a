// The support-foot rules (load share, thresholds, the robot's contact flags) on constructed force
// profiles: a linear load transfer through double support, and an old support sole that rolls onto
// its toe before lift-off as heavy robots' feet do.
#include "synthetic_walk.hpp"

#include "hmcl/odometry/walking_odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace {

using hmcl::kinematics::RobotConfig;
using hmcl::kinematics::RobotModel;
using hmcl::odometry::OdometryConfig;
using hmcl::odometry::OdometryEstimate;
using hmcl::odometry::Support;
using hmcl::odometry::WalkingOdometry;
using hmcl::test::WalkSample;
using Rule = OdometryConfig::ContactRule;

RobotConfig naoRobot() {
  return RobotConfig::fromConfig(hmcl::Config::load(std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/robot.yaml"));
}

struct OdometryRun {
  std::vector<OdometryEstimate> estimates;
  std::vector<bool> reference_left;
};

OdometryRun run(const RobotModel& model, const RobotConfig& robot, const OdometryConfig& config,
        const std::vector<WalkSample>& walk) {
  WalkingOdometry odometry(model, robot, config);
  OdometryRun r;
  for (const auto& s : walk) {
    odometry.addImu(s.utime, 0.0, 0.0);
    // The robot's own flags: a sole is down when it carries anything (the truth of the profile).
    odometry.addFootContact(s.utime, s.left_force_n, s.right_force_n, s.support != Support::Right,
                            s.support != Support::Left);
    const auto e = odometry.addJointState(s.utime, s.q);
    if (!e) throw std::runtime_error("sample rejected");
    r.estimates.push_back(*e);
    r.reference_left.push_back(odometry.referenceIsLeft());
  }
  return r;
}

// Samples at which the strictly heavier sole changes (starting from the left one).
std::vector<size_t> loadCrossovers(const std::vector<WalkSample>& walk) {
  std::vector<size_t> crossings;
  bool left = true;
  for (size_t i = 0; i < walk.size(); ++i) {
    const double d = walk[i].left_force_n - walk[i].right_force_n;
    if ((left && d < 0) || (!left && d > 0)) {
      left = !left;
      crossings.push_back(i);
    }
  }
  return crossings;
}

std::vector<size_t> referenceSwitches(const OdometryRun& r) {
  std::vector<size_t> switches;
  for (size_t i = 1; i < r.reference_left.size(); ++i) {
    if (r.reference_left[i] != r.reference_left[i - 1]) switches.push_back(i);
  }
  return switches;
}

double torsoError(const std::vector<WalkSample>& walk, const OdometryRun& r, size_t i) {
  const Eigen::Isometry3d world_to_odom = walk.front().left_sole_in_world.inverse();
  return ((world_to_odom * walk[i].torso_in_world).translation() - r.estimates[i].torso_in_odom.translation()).norm();
}

// Odometry increment minus the true torso increment at sample i [m].
double jumpAt(const std::vector<WalkSample>& walk, const OdometryRun& r, size_t i) {
  const Eigen::Isometry3d truth = walk[i - 1].torso_in_world.inverse() * walk[i].torso_in_world;
  const Eigen::Isometry3d odom = r.estimates[i - 1].torso_in_odom.inverse() * r.estimates[i].torso_in_odom;
  return (truth.translation() - odom.translation()).norm();
}

class SupportRules : public ::testing::Test {
 protected:
  std::vector<WalkSample> walk(double toe_roll_deg) const {
    hmcl::test::WalkParams p;
    p.load_transfer = true;
    p.toe_roll_deg = toe_roll_deg;
    p.weight_n = robot_.massKg(model_) * 9.80665;
    return hmcl::test::simulateWalk(model_, robot_, hmcl::test::straightLine(1.0, 0.05), p);
  }
  OdometryConfig config(Rule rule) const {
    OdometryConfig c;
    c.support_source = OdometryConfig::SupportSource::Contact;
    c.contact_rule = rule;
    return c;
  }
  RobotConfig robot_ = naoRobot();
  RobotModel model_ = robot_.loadModel();
};

TEST_F(SupportRules, LoadShareSwitchesWithinOneSampleOfTheLoadCrossover) {
  const auto w = walk(0.0);
  const OdometryRun r = run(model_, robot_, config(Rule::LoadShare), w);
  const auto crossings = loadCrossovers(w);
  const auto switches = referenceSwitches(r);
  ASSERT_GT(crossings.size(), 10u);
  ASSERT_EQ(switches.size(), crossings.size());
  double max_jump = 0;
  for (size_t k = 0; k < switches.size(); ++k) {
    EXPECT_GE(switches[k], crossings[k]) << "switch " << k;
    EXPECT_LE(switches[k], crossings[k] + 1) << "switch " << k;
    // Both soles are down at the switch: the reference changes without moving the torso.
    EXPECT_EQ(w[switches[k]].support, k == 0 ? Support::Right : Support::Double) << "switch " << k;
    max_jump = std::max(max_jump, jumpAt(w, r, switches[k]));
  }
  std::cout << "load share: " << switches.size() << " switches, max odometry jump at a switch " << max_jump * 1e3
            << " mm, final error " << torsoError(w, r, w.size() - 1) * 1e3 << " mm\n";
  EXPECT_LE(max_jump, 1e-4);
  EXPECT_EQ(r.estimates.back().step_count, static_cast<int64_t>(switches.size()));
}

TEST_F(SupportRules, EveryRuleIsExactOnFlatFeet) {
  const auto w = walk(0.0);
  for (Rule rule : {Rule::LoadShare, Rule::Threshold, Rule::Flags}) {
    const OdometryRun r = run(model_, robot_, config(rule), w);
    double max_error = 0, max_jump = 0;
    for (size_t i = 1; i < w.size(); ++i) {
      max_error = std::max(max_error, torsoError(w, r, i));
      max_jump = std::max(max_jump, jumpAt(w, r, i));
    }
    EXPECT_LT(max_error, 1e-9) << static_cast<int>(rule);
    EXPECT_LT(max_jump, 1e-4) << static_cast<int>(rule);
  }
}

TEST_F(SupportRules, FlagsRuleFollowsTheRobotsFlags) {
  const auto w = walk(0.0);
  const OdometryRun r = run(model_, robot_, config(Rule::Flags), w);
  for (size_t i = 0; i < w.size(); ++i) ASSERT_EQ(r.estimates[i].support, w[i].support) << "sample " << i;
  // The forces-only input cannot serve the flags rule.
  WalkingOdometry odometry(model_, robot_, config(Rule::Flags));
  EXPECT_THROW(odometry.addFootContact(1000, 10.0, 10.0), std::invalid_argument);
}

// The finding of issue 18: with the old sole rolling onto its toe late in double support, the
// threshold rule keeps it as the reference until lift-off and carries the roll into the odometry;
// the load-share rule has moved to the flat new sole at the crossover.
TEST_F(SupportRules, LoadShareIsUnaffectedByToeRollThatMisleadsTheThresholdRule) {
  const auto w = walk(5.0);
  const OdometryRun share = run(model_, robot_, config(Rule::LoadShare), w);
  const OdometryRun threshold = run(model_, robot_, config(Rule::Threshold), w);
  const double walked = w.back().walked_m;
  const double share_error = torsoError(w, share, w.size() - 1), threshold_error = torsoError(w, threshold, w.size() - 1);
  std::cout << "toe roll 5 deg, " << walked << " m: final torso error load share " << share_error * 1e3
            << " mm, threshold " << threshold_error * 1e3 << " mm\n";
  EXPECT_LT(share_error, 1e-6 * walked);
  EXPECT_GT(threshold_error, 0.01 * walked);  // more than 1 cm per metre
}

TEST_F(SupportRules, ThresholdsAreRelativeToTheRobotsWeight) {
  const OdometryConfig c;  // defaults: 0.3 / 0.15 of the weight
  WalkingOdometry odometry(model_, robot_, c);
  const double weight = 5.2 * 9.80665;  // robot.mass_kg of the Nao (its URDF has no masses)
  EXPECT_NEAR(odometry.contactOnForce(), 0.3 * weight, 1e-9);
  EXPECT_NEAR(odometry.contactOffForce(), 0.15 * weight, 1e-9);
  OdometryConfig absolute;
  absolute.contact_rule = Rule::Threshold;
  absolute.contact_on_force_n = 15;
  absolute.contact_off_force_n = 8;
  RobotConfig massless = robot_;
  massless.mass_kg = 0;
  EXPECT_EQ(WalkingOdometry(model_, massless, absolute).contactOnForce(), 15.0);  // no weight needed
  EXPECT_THROW(WalkingOdometry(model_, massless, OdometryConfig{}), hmcl::kinematics::KinematicsError);
}

}  // namespace
