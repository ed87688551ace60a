// The walking robot, its logs, and the odometry module on simulated walks.
#include "odometry_sink.hpp"
#include "sim_fixture.hpp"

#include "hmcl/core/lcm_log.hpp"
#include "hmcl/odometry/walking_odometry.hpp"
#include "hmcl/sim/sim_log.hpp"
#include "hmcl/sim/walker.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/point_cloud_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

namespace hmcl::sim {
namespace {

using testing::loadWorldFile;
using testing::Robot;
using testing::sourcePath;
using testing::writeTemp;

double yawOf(const Eigen::Isometry3d& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const Robot& robot() {
  static const Robot r;
  return r;
}

void writeLog(const World& world, const std::string& path_file, uint64_t seed, const std::string& out) {
  const SimParams params = testing::defaultParams();
  Simulation sim(world, *robot().model, robot().config, testing::planFile(path_file, world, params, seed), params,
                 seed);
  SimLogWriter writer(out, Channels{});
  sim.run(writer);
}

TEST(SimLog, SameSeedGivesAByteIdenticalLogAndEveryEventIsStampedWithItsUtime) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const std::string path =
      writeTemp("short.yaml", "path:\n  start: {x: 0.9, y: 2.1}\n  segments:\n    - straight: 0.6\n    - turn: 30\n");
  const std::string a = testing::tempPath("a.lcmlog"), b = testing::tempPath("b.lcmlog"),
                    c = testing::tempPath("c.lcmlog");
  writeLog(*world, path, 3, a);
  writeLog(*world, path, 3, b);
  writeLog(*world, path, 4, c);
  const std::string bytes_a = readBytes(a);
  ASSERT_GT(bytes_a.size(), 1000000u);
  EXPECT_TRUE(bytes_a == readBytes(b)) << "same seed, different log";
  EXPECT_FALSE(bytes_a == readBytes(c)) << "different seeds, same log";

  LogReader reader(a);
  std::map<std::string, int> counts;
  int64_t previous = 0;
  auto check = [&](const lcm::LogEvent* e, auto msg) {
    EXPECT_GE(msg.decode(e->data, 0, static_cast<int>(e->datalen)), 0) << e->channel;
    EXPECT_EQ(msg.utime, e->timestamp) << e->channel;
    return msg;
  };
  while (const lcm::LogEvent* e = reader.next()) {
    ++counts[e->channel];
    EXPECT_GE(e->timestamp, previous);
    previous = e->timestamp;
    EXPECT_GE(e->timestamp, 1000000000000000);
    if (e->channel == "JOINT_STATE") {
      const auto m = check(e, hmcl::joint_state_t{});
      EXPECT_EQ(m.num_joints, 14);  // 12 leg joints (RHipYawPitch mimics LHipYawPitch) + 2 head joints
    } else if (e->channel == "IMU") {
      const auto m = check(e, hmcl::ins_t{});
      EXPECT_NEAR(Eigen::Vector4d(m.quat[0], m.quat[1], m.quat[2], m.quat[3]).norm(), 1.0, 1e-9);
      EXPECT_NEAR(m.accel[2], 9.81, 1.0);
    } else if (e->channel == "GROUND_TRUTH") {
      const auto m = check(e, hmcl::pose_t{});
      EXPECT_NEAR(m.pos[2], 0.29, 0.02);
    } else if (e->channel == "SCAN") {
      const auto m = check(e, hmcl::planar_lidar_t{});
      EXPECT_EQ(m.nranges, 683);
    } else if (e->channel == "DEPTH_POINTS") {
      const auto m = check(e, hmcl::point_cloud_t{});
      EXPECT_GT(m.num_points, 1000);
    } else if (e->channel == "FOOT_CONTACT") {
      check(e, hmcl::foot_contact_t{});
    } else {
      ADD_FAILURE() << "unexpected channel " << e->channel;
    }
  }
  // 100 Hz, 10 Hz, 5 Hz over the same run.
  EXPECT_EQ(counts["JOINT_STATE"], counts["IMU"]);
  EXPECT_EQ(counts["JOINT_STATE"], counts["GROUND_TRUTH"]);
  EXPECT_EQ(counts["JOINT_STATE"], counts["FOOT_CONTACT"]);
  EXPECT_EQ(counts["SCAN"], (counts["JOINT_STATE"] - 1) / 10 + 1);
  EXPECT_EQ(counts["DEPTH_POINTS"], (counts["JOINT_STATE"] - 1) / 20 + 1);
}

// Sole poses from forward kinematics of the walker's joint angles at each touchdown, against the
// planned footsteps and the slip the walker applied.
void checkTouchdowns(bool slip_enabled) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  SimParams params = testing::defaultParams();
  params.slip.enabled = slip_enabled;
  const FootstepPlan plan = testing::planFile(sourcePath("config/paths/office_tour.yaml"), *world, params);
  Walker walker(*robot().model, robot().config, plan, params.slip, params.head, 9, params.ik_seed);
  const GaitParams& g = plan.gait;
  double sum_deviation = 0.0;
  for (size_t k = 0; k < plan.steps.size(); ++k) {
    const double t_end = g.stand_time + (k + 1) * g.step_duration;
    const RobotState s = walker.state(t_end);
    const Footstep& planned = plan.steps[k];
    const Eigen::Isometry3d& sole = planned.foot == Foot::Left ? s.left_sole : s.right_sole;
    ASSERT_EQ(walker.touchdowns().size(), k + 1);
    // FK of the joints puts the sole where the walker says it landed ...
    EXPECT_LT((sole.translation() - walker.touchdowns()[k].translation()).norm(), 1e-6) << "step " << k;
    // ... which is the planned footstep moved by this step's slip of the support foot.
    const Eigen::Isometry3d expected = walker.slips()[k] * planned.pose();
    EXPECT_LT((sole.translation() - expected.translation()).norm(), 1e-6) << "step " << k;
    EXPECT_NEAR(std::remainder(yawOf(sole) - yawOf(expected), 2 * M_PI), 0.0, 1e-6) << "step " << k;
    EXPECT_NEAR(sole.translation().z(), 0.0, 1e-6);
    EXPECT_NEAR(sole.linear()(2, 2), 1.0, 1e-9);  // flat on the floor
    const double deviation = (sole.translation() - planned.position).norm();
    sum_deviation += deviation;
    if (slip_enabled) {
      EXPECT_LT(deviation, 0.02) << "step " << k;
    } else {
      EXPECT_LT(deviation, 1e-6) << "step " << k;
    }
  }
  if (slip_enabled) {
    EXPECT_GT(sum_deviation / plan.steps.size(), 0.001);
  }
}

TEST(SimWalker, GroundTruthSolesCoincideWithTheFootstepsWithoutSlip) { checkTouchdowns(false); }
TEST(SimWalker, GroundTruthSolesAreTheFootstepsPlusSlip) { checkTouchdowns(true); }

TEST(SimWalker, ClimbsAndDescendsTheStaircase) {
  const auto world = loadWorldFile(sourcePath("config/worlds/two_level.yaml"));
  const SimParams params = testing::defaultParams();
  const FootstepPlan plan = testing::planFile(sourcePath("config/paths/two_level_stairs.yaml"), *world, params);
  Walker walker(*robot().model, robot().config, plan, params.slip, params.head, 2, params.ik_seed);
  double top_torso = 0.0;
  for (double t = 0.0; t <= walker.duration(); t += 0.01)
    top_torso = std::max(top_torso, walker.state(t).torso.translation().z());
  double highest = 0.0;
  std::set<long> levels;
  for (const auto& sole : walker.touchdowns()) {
    highest = std::max(highest, sole.translation().z());
    levels.insert(std::lround(sole.translation().z() / 0.04));
  }
  EXPECT_NEAR(highest, 0.32, 1e-9);
  EXPECT_EQ(levels.size(), 9u);  // the floor and the 8 step heights
  EXPECT_NEAR(top_torso, 0.32 + 0.28, 0.02);
  const RobotState end = walker.state(walker.duration());
  EXPECT_NEAR(end.left_sole.translation().z(), 0.0, 1e-6);  // back down
}

// The simulated sensors straight into the Nao's shipped odometry.
class OdometrySink : public testing::OdometrySink {
 public:
  OdometrySink()
      : testing::OdometrySink(*robot().model, robot().config,
                              odometry::OdometryConfig::fromConfig(
                                  Config::load(sourcePath("config/robots/nao/odometry.yaml")))) {}
};

SimParams odometryParams(bool slip) {
  SimParams p = testing::defaultParams();
  p.laser.enabled = false;
  p.depth.enabled = false;
  p.mocap.position_sigma = 0.0;
  p.mocap.rotation_sigma_deg = 0.0;
  p.slip.enabled = slip;
  // Ideal encoders: their backlash and quantization add drift of their own (docs/simulator.md),
  // these tests isolate the slip.
  p.encoders.sigma_deg = 0.0;
  p.encoders.backlash_deg = 0.0;
  p.encoders.resolution_deg = 0.0;
  return p;
}

TEST(SimOdometry, MatchesGroundTruthWithin1mmPerMetreWithoutSlip) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const SimParams params = odometryParams(false);
  FootstepPlan plan = testing::planFile(sourcePath("config/paths/office_5m.yaml"), *world, params);
  const double length = plan.length;
  ASSERT_NEAR(length, 5.0, 0.01);
  Simulation sim(*world, *robot().model, robot().config, std::move(plan), params, 1);
  OdometrySink sink;
  sim.run(sink);
  ASSERT_EQ(sink.truth_.size(), sink.odom_.size());
  // Odom frame -> map frame from the first sample.
  const Eigen::Isometry3d align = sink.truth_.front() * sink.odom_.front().inverse();
  double worst = 0.0;
  for (size_t i = 0; i < sink.truth_.size(); ++i) {
    worst = std::max(worst, ((align * sink.odom_[i]).translation() - sink.truth_[i].translation()).norm());
  }
  const Eigen::Isometry3d end = align * sink.odom_.back();
  const double final_error = (end.translation() - sink.truth_.back().translation()).norm();
  EXPECT_LT(final_error / length, 0.001) << "final error " << final_error << " m over " << length << " m";
  EXPECT_LT(worst / length, 0.001) << "worst error " << worst << " m";
  EXPECT_NEAR(std::remainder(yawOf(end) - yawOf(sink.truth_.back()), 2 * M_PI), 0.0, 0.001 * length);
  std::printf("no slip: final odometry error %.3e m over %.2f m (worst %.3e m)\n", final_error, length, worst);
}

TEST(SimOdometry, DriftsByTheConfiguredSlipWithin20Percent) {
  const auto world = loadWorldFile(sourcePath("config/worlds/large_floor.yaml"));
  const SimParams params = odometryParams(true);
  const std::string path =
      writeTemp("straight5.yaml", "path:\n  start: {x: 2.0, y: 8.0}\n  segments:\n    - straight: 5.0\n");
  FootstepPlan plan = testing::planFile(path, *world, params);
  const GaitParams gait = plan.gait;
  Simulation sim(*world, *robot().model, robot().config, std::move(plan), params, 5);
  OdometrySink sink;
  sim.run(sink);
  // Planar increments between the starts of consecutive steps (torso frame), odometry vs truth.
  const int first = static_cast<int>(std::lround(gait.stand_time * params.rate_hz));
  const int every = static_cast<int>(std::lround(gait.step_duration * params.rate_hz));
  double odom_forward = 0, truth_forward = 0, lateral = 0, yaw = 0;
  for (size_t i = first; i + every < sink.truth_.size(); i += every) {
    const Eigen::Isometry3d du_odom = sink.odom_[i].inverse() * sink.odom_[i + every];
    const Eigen::Isometry3d du_truth = sink.truth_[i].inverse() * sink.truth_[i + every];
    odom_forward += du_odom.translation().x();
    truth_forward += du_truth.translation().x();
    lateral += du_truth.translation().y() - du_odom.translation().y();
    yaw += std::remainder(yawOf(du_truth) - yawOf(du_odom), 2 * M_PI);
  }
  ASSERT_NEAR(odom_forward, 5.0 / 0.92, 0.3);
  const double x_short = 1.0 - truth_forward / odom_forward;  // configured 8 %
  const double y_per_m = lateral / odom_forward;              // configured 0.02 m/m
  const double yaw_per_m = yaw / odom_forward;                // configured 3 deg/m
  std::printf("slip: x %.4f (0.08), lateral %.4f m/m (0.02), yaw %.3f deg/m (3.0) over %.2f m of odometry\n", x_short,
              y_per_m, yaw_per_m * 180 / M_PI, odom_forward);
  EXPECT_NEAR(x_short, -params.slip.systematic(0, 0), 0.2 * 0.08);
  EXPECT_NEAR(y_per_m, params.slip.systematic(1, 0), 0.2 * 0.02);
  EXPECT_NEAR(yaw_per_m, params.slip.systematic(2, 0), 0.2 * params.slip.systematic(2, 0));
}

}  // namespace
}  // namespace hmcl::sim

namespace hmcl::sim {
namespace {

// What a localizer does with the log: torso pose ⊕ URDF chain over the published head joints ⊕
// beam gives points that lie on the world's surfaces (noise-free sensors here).
class EndpointSink : public SimSink {
 public:
  explicit EndpointSink(const BoxWorld& world)
      : world_(world),
        laser_(robot().model->chain(robot().config.torso_link, robot().config.laser_frame)),
        depth_(robot().model->chain(robot().config.torso_link, robot().config.depth_frame)) {}
  void groundTruth(int64_t, const TruthSample& truth) override { torso_ = truth.torso; }
  void jointState(int64_t, const JointSample& joints) override {
    for (size_t i = 0; i < joints.names.size(); ++i) q_[joints.names[i]] = joints.positions[i];
  }
  void imu(int64_t, const ImuSample&) override {}
  void footContact(int64_t, const ContactSample&) override {}
  void laserScan(int64_t, const LaserScan& scan) override {
    const Eigen::Isometry3d sensor = torso_ * laser_.pose(q_);
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      const float r = scan.ranges[i];
      const double a = scan.angle0 + i * scan.angle_step;
      if (r <= 0.02f || r >= 5.6f) continue;  // no return: written as (float) max_range or 0
      worst = std::max(worst, distanceToSurface(sensor * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0)));
      ++points;
    }
  }
  void depthPoints(int64_t, const std::vector<Eigen::Vector3f>& cloud) override {
    const Eigen::Isometry3d sensor = torso_ * depth_.pose(q_);
    for (size_t i = 0; i < cloud.size(); i += 17) {
      worst = std::max(worst, distanceToSurface(sensor * cloud[i].cast<double>()));
      ++points;
    }
  }
  double worst = 0.0;
  int64_t points = 0;

 private:
  double distanceToSurface(const Eigen::Vector3d& p) const { return testing::distanceToSurface(world_, p); }
  const BoxWorld& world_;
  kinematics::KinematicChain laser_, depth_;
  Eigen::Isometry3d torso_ = Eigen::Isometry3d::Identity();
  kinematics::JointPositions q_;
};

TEST(SimLog, SensorEndpointsThroughTheUrdfHeadChainLieOnSurfaces) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  SimParams p = testing::defaultParams();
  p.mocap.position_sigma = p.mocap.rotation_sigma_deg = 0.0;
  p.encoders.sigma_deg = p.encoders.backlash_deg = p.encoders.resolution_deg = 0.0;
  p.laser.range_sigma = p.laser.range_sigma_per_m = p.laser.dropout_probability = p.laser.max_range_probability = 0.0;
  p.depth.depth_sigma_per_m2 = p.depth.dropout_probability = 0.0;
  p.head.yaw_amplitude_deg = 40.0;  // a moving head
  p.head.yaw_period_s = 3.0;
  p.head.pitch_amplitude_deg = 10.0;
  const std::string path =
      writeTemp("short2.yaml", "path:\n  start: {x: 0.9, y: 2.1}\n  segments:\n    - straight: 0.8\n    - turn: 45\n");
  Simulation sim(*world, *robot().model, robot().config, testing::planFile(path, *world, p), p, 1);
  EndpointSink sink(dynamic_cast<const BoxWorld&>(*world));
  sim.run(sink);
  EXPECT_GT(sink.points, 50000);
  EXPECT_LT(sink.worst, 1e-4);  // float ranges and points
}

// The Nao's shipped config keeps the threshold rule (the load-share default ended 1.6 % further off here,
// docs/odometry.md); the two are compared
// on the same slipping, noisy walk (default sim config: slip, encoder noise, 1 N force noise).
TEST(SimOdometry, NaoLoadShareRuleIsWithinTwoPercentOfItsThresholdRule) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  SimParams params = testing::defaultParams();
  params.laser.enabled = params.depth.enabled = false;
  params.mocap.position_sigma = params.mocap.rotation_sigma_deg = 0.0;
  double final_error[2];
  for (int rule = 0; rule < 2; ++rule) {
    auto config = odometry::OdometryConfig::fromConfig(Config::load(sourcePath("config/robots/nao/odometry.yaml")));
    if (rule == 1) config.contact_rule = odometry::OdometryConfig::ContactRule::LoadShare;
    Simulation sim(*world, *robot().model, robot().config,
                   testing::planFile(sourcePath("config/paths/office_5m.yaml"), *world, params), params, 1);
    testing::OdometrySink sink(*robot().model, robot().config, config);
    sim.run(sink);
    const Eigen::Isometry3d align = sink.truth_.front() * sink.odom_.front().inverse();
    final_error[rule] = ((align * sink.odom_.back()).translation() - sink.truth_.back().translation()).norm();
  }
  std::printf("Nao office_5m with slip: final odometry error threshold rule %.4f m, load share %.4f m\n",
              final_error[0], final_error[1]);
  EXPECT_LE(final_error[1], final_error[0] * 1.02);
}

}  // namespace
}  // namespace hmcl::sim
