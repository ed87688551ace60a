// The Unitree G1 in the simulator, from its unmodified URDF and config files only: walking, the
// odometry on its walks (load-share support rule), the waist moving the MID-360 and the D435.
#include "odometry_sink.hpp"
#include "sim_fixture.hpp"

#include "hmcl/sim/lidar3d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace hmcl::sim {
namespace {

using testing::loadWorldFile;
using testing::sourcePath;
using testing::writeTemp;

double yawOf(const Eigen::Isometry3d& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

bool haveG1() {
  return std::filesystem::exists(std::string(HMCL_SHARED_DATA_DIR) + "/robots/g1/g1_29dof_rev_1_0.urdf");
}

struct G1 {
  kinematics::RobotConfig config =
      kinematics::RobotConfig::fromConfig(Config::load(sourcePath("config/robots/g1/robot.yaml")));
  kinematics::RobotModel model = config.loadModel();
};
const G1& g1() {
  static const G1 robot;
  return robot;
}

SimParams g1Params(bool slip) {
  SimParams p = SimParams::fromConfig(Config::load(sourcePath("config/sim/g1_noslip.yaml")));
  p.slip.enabled = slip;
  p.mocap.position_sigma = p.mocap.rotation_sigma_deg = 0.0;
  p.lidar.enabled = p.depth.enabled = false;  // odometry tests need no ray casting
  return p;
}

odometry::OdometryConfig g1Odometry() {
  return odometry::OdometryConfig::fromConfig(Config::load(sourcePath("config/robots/g1/odometry.yaml")));
}

struct Drift {
  double final_error, worst, yaw_error;
};
Drift driftOf(const testing::OdometrySink& sink) {
  const Eigen::Isometry3d align = sink.truth_.front() * sink.odom_.front().inverse();
  Drift d{0, 0, 0};
  for (size_t i = 0; i < sink.truth_.size(); ++i) {
    d.worst = std::max(d.worst, ((align * sink.odom_[i]).translation() - sink.truth_[i].translation()).norm());
  }
  const Eigen::Isometry3d end = align * sink.odom_.back();
  d.final_error = (end.translation() - sink.truth_.back().translation()).norm();
  d.yaw_error = std::abs(std::remainder(yawOf(end) - yawOf(sink.truth_.back()), 2 * M_PI));
  return d;
}

class G1Sim : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveG1()) GTEST_SKIP() << "G1 URDF not in " << HMCL_SHARED_DATA_DIR;
  }
};

TEST_F(G1Sim, NoSlipOdometryWithin1mmPerMetreOnTheOfficeAndTwoLevelWalks) {
  const SimParams params = g1Params(false);
  for (const auto& [world_file, path_file] :
       {std::pair<std::string, std::string>{"office", "office_5m"}, {"two_level", "g1/two_level_lower"}}) {
    const auto world = loadWorldFile(sourcePath("config/worlds/" + world_file + ".yaml"));
    FootstepPlan plan = testing::planFile(sourcePath("config/paths/" + path_file + ".yaml"), *world, params);
    const double length = plan.length;
    Simulation sim(*world, g1().model, g1().config, std::move(plan), params, 1);
    testing::OdometrySink sink(g1().model, g1().config, g1Odometry());
    const SimSummary summary = sim.run(sink);
    const Drift d = driftOf(sink);
    std::printf("G1 %s, no slip: final odometry error %.3e m over %.2f m (worst %.3e m), yaw %.2e rad, %d steps\n",
                path_file.c_str(), d.final_error, length, d.worst, d.yaw_error, summary.steps);
    EXPECT_LT(d.final_error / length, 0.001) << path_file;
    EXPECT_LT(d.worst / length, 0.001) << path_file;
    EXPECT_LT(d.yaw_error, 0.001 * length) << path_file;
  }
}

// With noise-free forces the true load crossover is where the heavier sole changes; the odometry's
// reference must change there (or one tick later, for the hysteresis). With the configured 3 N
// noise it must not chatter: one reference change per step.
TEST_F(G1Sim, SupportSwitchesWhereTheLoadMoves) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  size_t true_crossings = 0;
  for (const double sigma : {0.0, 3.0}) {
    SimParams params = g1Params(false);
    params.contact.force_sigma = sigma;
    FootstepPlan plan = testing::planFile(sourcePath("config/paths/office_5m.yaml"), *world, params);
    Simulation sim(*world, g1().model, g1().config, std::move(plan), params, 1);
    testing::OdometrySink sink(g1().model, g1().config, g1Odometry());
    const SimSummary summary = sim.run(sink);
    std::vector<size_t> switches;
    for (size_t i = 1; i < sink.reference_left_.size(); ++i) {
      if (sink.reference_left_[i] != sink.reference_left_[i - 1]) switches.push_back(i);
    }
    if (sigma == 0.0) {
      std::vector<size_t> crossings;
      bool left = sink.reference_left_.front();
      for (size_t i = 0; i < sink.forces_.size(); ++i) {
        const double d = sink.forces_[i].first - sink.forces_[i].second;
        if ((left && d < 0) || (!left && d > 0)) {
          left = !left;
          crossings.push_back(i);
        }
      }
      ASSERT_EQ(switches.size(), crossings.size());
      for (size_t k = 0; k < switches.size(); ++k) {
        EXPECT_GE(switches[k], crossings[k]) << "switch " << k;
        EXPECT_LE(switches[k], crossings[k] + 1) << "switch " << k;
      }
      true_crossings = crossings.size();
    }
    std::printf("G1 office_5m, force noise %.0f N: %zu reference changes for %d steps\n", sigma, switches.size(),
                summary.steps);
    // Every step but the first (its stance sole is the initial reference) moves the load over once.
    EXPECT_EQ(static_cast<int>(switches.size()), summary.steps - 1);
    EXPECT_EQ(switches.size(), true_crossings);
  }
}

TEST_F(G1Sim, DriftsByTheConfiguredSlipWithin10Percent) {
  const auto world = loadWorldFile(sourcePath("config/worlds/large_floor.yaml"));
  SimParams params = g1Params(true);
  // The systematic slip alone: its random part (2 mm per 15 cm step) would be 9 % of the lateral
  // drift over this walk by itself.
  params.slip.translation_sigma = params.slip.translation_sigma_per_m = 0.0;
  params.slip.yaw_sigma_deg = params.slip.yaw_sigma_per_m_deg = params.slip.yaw_sigma_per_rad = 0.0;
  const std::string path =
      writeTemp("g1_straight8.yaml", "path:\n  start: {x: 2.0, y: 8.0}\n  segments:\n    - straight: 8.0\n");
  FootstepPlan plan = testing::planFile(path, *world, params);
  Simulation sim(*world, g1().model, g1().config, std::move(plan), params, 5);
  testing::OdometrySink sink(g1().model, g1().config, g1Odometry());
  sim.run(sink);
  // The slip is defined at the support sole (it slides and turns about its own origin): at each
  // reference change both soles are down; between two, the true and the odometry's step of the
  // reference sole differ by exactly that sole's slip S_k = truth_step · odom_step⁻¹ (sole frame).
  const auto left = g1().model.chain(g1().config.torso_link, g1().config.left_sole_link);
  const auto right = g1().model.chain(g1().config.torso_link, g1().config.right_sole_link);
  std::vector<size_t> switches;
  for (size_t i = 1; i < sink.reference_left_.size(); ++i) {
    if (sink.reference_left_[i] != sink.reference_left_[i - 1]) switches.push_back(i);
  }
  ASSERT_GT(switches.size(), 40u);
  // The walker's slip per step is systematic · d, d the commanded torso step in the stance sole's
  // frame: between the sole midpoints, from the true soles at the step start to the planned
  // touchdown relative to the stance sole (which slips along: that is the odometry's step).
  Eigen::Vector3d measured = Eigen::Vector3d::Zero(), configured = Eigen::Vector3d::Zero();
  for (size_t k = 0; k + 1 < switches.size(); ++k) {
    auto sole = [&](const std::vector<Eigen::Isometry3d>& torso, size_t i, bool reference) {
      return torso[i] * (sink.reference_left_[i] == reference ? left : right).pose(sink.joints_[i]);
    };
    const size_t a = switches[k], b = switches[k + 1];
    const Eigen::Isometry3d truth_step = sole(sink.truth_, a, true).inverse() * sole(sink.truth_, b, true);
    const Eigen::Isometry3d odom_step = sole(sink.odom_, a, true).inverse() * sole(sink.odom_, b, true);
    const Eigen::Isometry3d slip = truth_step * odom_step.inverse();
    measured += Eigen::Vector3d(slip.translation().x(), slip.translation().y(), yawOf(slip));
    const Eigen::Isometry3d swing_start = sole(sink.truth_, a, true).inverse() * sole(sink.truth_, a, false);
    const Eigen::Vector3d c0 = 0.5 * swing_start.translation(), c1 = 0.5 * odom_step.translation();
    const double yaw0 = 0.5 * yawOf(swing_start), yaw1 = 0.5 * yawOf(odom_step);
    const Eigen::Vector2d delta = Eigen::Rotation2Dd(-yaw0) * Eigen::Vector2d(c1.x() - c0.x(), c1.y() - c0.y());
    configured += params.slip.systematic * Eigen::Vector3d(delta.x(), delta.y(), std::remainder(yaw1 - yaw0, 2 * M_PI));
  }
  const double odom_forward =
      (sink.odom_[switches.front()].inverse() * sink.odom_[switches.back()]).translation().x();
  std::printf("G1 slip over %zu steps, %.2f m of odometry: x %.4f m (configured %.4f), y %.4f m (%.4f), "
              "yaw %.4f rad (%.4f); per odometry metre x %.4f, y %.4f, yaw %.3f deg\n",
              switches.size() - 1, odom_forward, measured.x(), configured.x(), measured.y(), configured.y(),
              measured.z(), configured.z(), measured.x() / odom_forward, measured.y() / odom_forward,
              measured.z() / odom_forward * 180 / M_PI);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(measured[axis], configured[axis], 0.1 * std::abs(configured[axis])) << "axis " << axis;
  }
  // ... which is the configured 8 % short, 2 cm/m lateral and 3 deg/m of the commanded travel.
  EXPECT_NEAR(-measured.x() / odom_forward, 0.08, 0.01);
}

// The odometry's torso frame is configuration: torso_link (the leg chains then run through the
// waist joints) tracks the true torso_link as well as the pelvis does.
TEST_F(G1Sim, TorsoLinkAsTheOdometryFrameThroughTheWaist) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  const SimParams params = g1Params(false);
  FootstepPlan plan = testing::planFile(sourcePath("config/paths/office_5m.yaml"), *world, params);
  const double length = plan.length;
  Simulation sim(*world, g1().model, g1().config, std::move(plan), params, 1);
  kinematics::RobotConfig upper = g1().config;
  upper.torso_link = "torso_link";
  testing::OdometrySink sink(g1().model, upper, g1Odometry());
  sim.run(sink);
  // Ground truth is the pelvis; the true torso_link is it times the waist FK of the (ideal) joints.
  const auto waist = g1().model.chain("pelvis", "torso_link");
  ASSERT_EQ(waist.jointNames().size(), 3u);
  for (size_t i = 0; i < sink.truth_.size(); ++i) sink.truth_[i] = sink.truth_[i] * waist.pose(sink.joints_[i]);
  const Drift d = driftOf(sink);
  std::printf("G1 office_5m, odometry in torso_link: final error %.3e m, worst %.3e m\n", d.final_error, d.worst);
  EXPECT_LT(d.worst / length, 0.001);
}

// MID-360 points through the URDF chain pelvis -> waist -> mid360_link (noise off) lie on the
// world's surfaces; the pattern covers 360 deg x [-7, 52] deg and does not repeat frame to frame.
class LidarSink : public SimSink {
 public:
  explicit LidarSink(const BoxWorld& world)
      : world_(world), lidar_(g1().model.chain(g1().config.torso_link, g1().config.lidar_frame)),
        depth_(g1().model.chain(g1().config.torso_link, g1().config.depth_frame)) {}
  void groundTruth(int64_t, const TruthSample& truth) override { torso_ = truth.torso; }
  void jointState(int64_t, const JointSample& j) override {
    for (size_t i = 0; i < j.names.size(); ++i) q_[j.names[i]] = j.positions[i];
    waist_yaw_min = std::min(waist_yaw_min, q_.at("waist_yaw_joint"));
    waist_yaw_max = std::max(waist_yaw_max, q_.at("waist_yaw_joint"));
  }
  void imu(int64_t, const ImuSample&) override {}
  void footContact(int64_t, const ContactSample&) override {}
  void laserScan(int64_t, const LaserScan&) override { ++scans; }
  void depthPoints(int64_t, const std::vector<Eigen::Vector3f>& cloud) override { check(cloud, depth_, depth_worst); }
  void lidarPoints(int64_t, const std::vector<Eigen::Vector3f>& cloud) override {
    check(cloud, lidar_, lidar_worst);
    for (const auto& p : cloud) {
      const double elevation = std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180 / M_PI;
      min_elevation = std::min(min_elevation, elevation);
      max_elevation = std::max(max_elevation, elevation);
      azimuth_bins |= 1ULL << static_cast<int>((std::atan2(p.y(), p.x()) + M_PI) / (2 * M_PI) * 63.999);
    }
    if (frames == 1) second_frame = cloud;
    if (frames == 0) first_frame = cloud;
    max_points = std::max(max_points, cloud.size());
    ++frames;
  }
  double lidar_worst = 0, depth_worst = 0, min_elevation = 90, max_elevation = -90;
  double waist_yaw_min = 0, waist_yaw_max = 0;
  uint64_t azimuth_bins = 0;
  size_t max_points = 0;
  int frames = 0, scans = 0;
  int64_t lidar_points = 0;
  std::vector<Eigen::Vector3f> first_frame, second_frame;

 private:
  void check(const std::vector<Eigen::Vector3f>& cloud, const kinematics::KinematicChain& chain, double& worst) {
    const Eigen::Isometry3d sensor = torso_ * chain.pose(q_);
    for (size_t i = 0; i < cloud.size(); i += 7) {
      worst = std::max(worst, distanceToSurface(sensor * cloud[i].cast<double>()));
      ++lidar_points;
    }
  }
  double distanceToSurface(const Eigen::Vector3d& p) const { return testing::distanceToSurface(world_, p); }
  const BoxWorld& world_;
  kinematics::KinematicChain lidar_, depth_;
  Eigen::Isometry3d torso_ = Eigen::Isometry3d::Identity();
  kinematics::JointPositions q_;
};

TEST_F(G1Sim, Mid360AndD435PointsThroughTheWaistLieOnSurfaces) {
  const auto world = loadWorldFile(sourcePath("config/worlds/office.yaml"));
  SimParams p = SimParams::fromConfig(Config::load(sourcePath("config/sim/g1_noslip.yaml")));
  p.mocap.position_sigma = p.mocap.rotation_sigma_deg = 0.0;
  p.lidar.range_sigma = p.lidar.dropout_probability = 0.0;
  p.depth.depth_sigma_per_m2 = p.depth.dropout_probability = 0.0;
  const std::string path =
      writeTemp("g1_short.yaml", "path:\n  start: {x: 0.9, y: 2.1}\n  segments:\n    - straight: 1.5\n    - turn: 45\n");
  Simulation sim(*world, g1().model, g1().config, testing::planFile(path, *world, p), p, 1);
  LidarSink sink(dynamic_cast<const BoxWorld&>(*world));
  const SimSummary summary = sim.run(sink);
  std::printf("G1 MID-360: %d frames, up to %zu points, elevation %.2f .. %.2f deg, worst %.2e m off a surface; "
              "D435 worst %.2e m; waist yaw %.1f .. %.1f deg\n",
              sink.frames, sink.max_points, sink.min_elevation, sink.max_elevation, sink.lidar_worst,
              sink.depth_worst, sink.waist_yaw_min * 180 / M_PI, sink.waist_yaw_max * 180 / M_PI);
  EXPECT_EQ(sink.scans, 0);  // no 2D laser on the G1
  EXPECT_EQ(sink.frames, summary.lidar_frames);
  EXPECT_GT(summary.depth_frames, 0);
  EXPECT_EQ(p.lidar.pointsPerFrame(), 2000);
  EXPECT_LE(sink.max_points, 2000u);
  EXPECT_GT(sink.max_points, 1000u);  // the office has no ceiling: rays above the walls find nothing
  EXPECT_LT(sink.lidar_worst, 1e-4);
  EXPECT_LT(sink.depth_worst, 1e-4);
  EXPECT_NEAR(sink.min_elevation, -7.0, 0.5);
  EXPECT_NEAR(sink.max_elevation, 52.0, 0.5);
  EXPECT_EQ(sink.azimuth_bins, ~0ULL);  // all 64 azimuth sectors
  EXPECT_GT(sink.waist_yaw_max * 180 / M_PI, 10.0);
  EXPECT_LT(sink.waist_yaw_min * 180 / M_PI, -10.0);
  // Non-repetitive: the second frame's rays are not the first frame's.
  ASSERT_FALSE(sink.first_frame.empty());
  Lidar3dScanner scanner(p.lidar);
  EXPECT_GT((scanner.direction(0) - scanner.direction(static_cast<uint64_t>(p.lidar.decimation) * 2000)).norm(), 1e-3);
}

}  // namespace
}  // namespace hmcl::sim
