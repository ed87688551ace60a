// The whole filter on an analytic room: tracking with drifting odometry, global localization,
// kidnapped-robot recovery, and an update that explains no particle.
#include "synthetic_world.hpp"

#include "hmcl/localization/filter_setup.hpp"
#include "hmcl/localization/localizer.hpp"
#include "hmcl/localization/pose_conversions.hpp"
#include "hmcl/localization/terms.hpp"
#include "hmcl/observation/observation.hpp"

#include <mrpt/math/wrap2pi.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>

namespace {

using namespace hmcl::localization;
using hmcl::testing::Box;
using mrpt::poses::CPose3D;

constexpr double kTorsoHeight = 0.33;                     // torso above the sole plane [m]
const Eigen::Vector3d kLaserInTorso(0.02, 0.0, 0.21);     // head laser, head straight

double yawError(const CPose3D& a, const CPose3D& b) { return std::abs(mrpt::math::wrapToPi(a.yaw() - b.yaw())); }

class SyntheticWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = hmcl::testing::officeRoom();
    map_ = std::make_unique<hmcl::map::OccupancyMap>(
        hmcl::map::OccupancyMap::fromPoints(hmcl::testing::surfaceSamples(world_, 0.025), 0.05));
    const hmcl::Config empty = hmcl::Config::fromString("{}");
    endpoint_ = std::make_shared<hmcl::observation::EndpointModel>(*map_, hmcl::observation::EndpointParams::fromConfig(empty));
    raycast_ = std::make_shared<hmcl::observation::RaycastModel>(*map_, hmcl::observation::RaycastParams::fromConfig(empty));
    height_ = std::make_shared<hmcl::observation::HeightModel>(*map_, hmcl::observation::HeightParams::fromConfig(empty));
    attitude_ = hmcl::observation::AttitudeParams::fromConfig(hmcl::Config::fromString("sigma_roll: 0.01\nsigma_pitch: 0.01\n"));
  }
  static void TearDownTestSuite() {
    endpoint_.reset();
    raycast_.reset();
    height_.reset();
    map_.reset();
  }

  // A 5 m walk: 4 m along +x, a 90° turn in place, 1 m along +y; truth at 10 Hz.
  static std::vector<CPose3D> walk() {
    std::vector<CPose3D> truth;
    CPose3D p(1.0, 1.5, hmcl::testing::kFaceOffset + kTorsoHeight, 0, 0, 0);
    truth.push_back(p);
    for (int i = 0; i < 200; ++i) truth.push_back(p = p + CPose3D(0.02, 0, 0, 0, 0, 0));
    for (int i = 0; i < 30; ++i) truth.push_back(p = p + CPose3D(0, 0, 0, M_PI / 60, 0, 0));
    for (int i = 0; i < 50; ++i) truth.push_back(p = p + CPose3D(0.02, 0, 0, 0, 0, 0));
    return truth;
  }

  // Odometry that drifts like a slipping Nao: 8 % short, 2 cm/m to the left, 3°/m yaw.
  static std::vector<CPose3D> driftingOdometry(const std::vector<CPose3D>& truth) {
    std::vector<CPose3D> odo{CPose3D(0, 0, kTorsoHeight, 0, 0, 0)};
    for (size_t i = 1; i < truth.size(); ++i) {
      const CPose3D u = truth[i] - truth[i - 1];
      const double d = std::hypot(u.x(), u.y());
      odo.push_back(odo.back() + CPose3D(0.92 * u.x(), u.y() + 0.02 * d, 0, u.yaw() + 0.052 * d, 0, 0));
    }
    return odo;
  }

  struct RunResult {
    double max_xy_error = 0, max_yaw_error = 0, final_xy_error = 0;
    double walked_until_converged = -1;  // [m], -1 if never within 10 cm
    int updates = 0;
    // Corrections in which each term weighed the particles, by the mode the filter was in.
    std::map<std::string, int> weighed_while_global, weighed_while_tracking;
  };

  static RunResult run(Localizer& localizer, const std::vector<CPose3D>& truth, const std::vector<CPose3D>& odo,
                       const hmcl::observation::BeamFilter& filter, size_t skip_checks = 0,
                       const std::vector<CPose3D>* true_for_scan = nullptr) {
    hmcl::testing::PlanarLaser laser;
    mrpt::random::CRandomGenerator rng(11);
    Eigen::Isometry3d laser_in_torso = Eigen::Isometry3d::Identity();
    laser_in_torso.translation() = kLaserInTorso;
    RunResult result;
    double walked = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
      if (i > 0) walked += std::hypot(truth[i].x() - truth[i - 1].x(), truth[i].y() - truth[i - 1].y());
      const CPose3D& scan_pose = true_for_scan ? (*true_for_scan)[i] : truth[i];
      const auto ranges = laser.scan(world_, toIsometry(scan_pose) * laser_in_torso, rng);
      const auto beams = hmcl::observation::beamsFromPlanarScan(ranges, static_cast<float>(laser.rad0()),
                                                                static_cast<float>(laser.radstep()), filter);
      Measurement m;
      m.utime = static_cast<int64_t>(i) * 100000;
      m.odometry = odo[i];
      m.ranges.push_back({"laser", laser_in_torso, beams});
      m.torso_height = kTorsoHeight + 0.002 * rng.drawGaussian1D_normalized();
      m.roll_pitch = Eigen::Vector2d(0.005 * rng.drawGaussian1D_normalized(), 0.005 * rng.drawGaussian1D_normalized());
      const Mode mode = localizer.mode();
      const auto report = localizer.update(m);
      if (!report) continue;
      ++result.updates;
      for (const TermReport& t : report->terms)
        if (t.applied) ++(mode == Mode::Global ? result.weighed_while_global : result.weighed_while_tracking)[t.name];
      EXPECT_FALSE(report->all_unlikely) << "update at " << i;
      const PoseEstimate e = localizer.estimate();
      if (std::getenv("HMCL_TEST_VERBOSE"))
        std::printf("%zu z %.4f (true %.4f) roll %.4f pitch %.4f std z %.4f ess %.1f\n", i, e.mean.z(), scan_pose.z(),
                    e.mean.roll(), e.mean.pitch(), std::sqrt(e.covariance(2, 2)), report->effective_sample_size);
      const double xy = std::hypot(e.mean.x() - scan_pose.x(), e.mean.y() - scan_pose.y());
      if (result.walked_until_converged < 0 && xy < 0.10 && localizer.mode() == Mode::Tracking)
        result.walked_until_converged = walked;
      result.final_xy_error = xy;
      if (i < skip_checks) continue;
      result.max_xy_error = std::max(result.max_xy_error, xy);
      result.max_yaw_error = std::max(result.max_yaw_error, yawError(e.mean, scan_pose));
    }
    std::printf("updates %d, max xy error %.4f m, max yaw error %.3f deg, final xy error %.4f m, converged after %.2f m\n",
                result.updates, result.max_xy_error, result.max_yaw_error * 180 / M_PI, result.final_xy_error,
                result.walked_until_converged);
    return result;
  }

  // One head-laser scan of the room taken from `scan_from` (100 beams), level, at `utime`.
  static Measurement laserMeasurement(int64_t utime, const CPose3D& odometry, const CPose3D& scan_from,
                                      mrpt::random::CRandomGenerator& rng) {
    hmcl::testing::PlanarLaser laser;
    Eigen::Isometry3d laser_in_torso = Eigen::Isometry3d::Identity();
    laser_in_torso.translation() = kLaserInTorso;
    const auto ranges = laser.scan(world_, toIsometry(scan_from) * laser_in_torso, rng);
    Measurement m;
    m.utime = utime;
    m.odometry = odometry;
    m.ranges.push_back({"laser", laser_in_torso,
                        hmcl::observation::beamsFromPlanarScan(ranges, float(laser.rad0()), float(laser.radstep()),
                                                               beamFilter(100))});
    m.torso_height = kTorsoHeight;
    m.roll_pitch = Eigen::Vector2d::Zero();
    return m;
  }

  static LocalizerParams params(size_t particles) {
    LocalizerParams p;
    p.num_particles = particles;
    p.seed = 42;
    p.threads = 2;
    return p;
  }

  static hmcl::observation::BeamFilter beamFilter(int beams) {
    hmcl::observation::BeamFilter f = hmcl::observation::BeamFilter::fromConfig(hmcl::Config::fromString("{}"));
    f.max_beams = beams;
    return f;
  }

  static inline std::vector<Box> world_;
  static inline std::unique_ptr<hmcl::map::OccupancyMap> map_;
  static inline std::shared_ptr<hmcl::observation::EndpointModel> endpoint_;
  static inline std::shared_ptr<hmcl::observation::RaycastModel> raycast_;
  static inline std::shared_ptr<hmcl::observation::HeightModel> height_;
  static inline hmcl::observation::AttitudeParams attitude_;

  // The range model on the laser, torso height and IMU attitude: the shipped configurations' terms.
  static std::vector<std::shared_ptr<const ObservationTerm>> terms(std::shared_ptr<const hmcl::observation::RangeModel> range) {
    const bool raycasting = range == raycast_;
    return {std::make_shared<RangeTerm>(raycasting ? "raycast" : "endpoint", "laser", range, raycasting),
            std::make_shared<HeightTerm>(height_), std::make_shared<AttitudeTerm>(attitude_)};
  }
  static Localizer makeLocalizer(const LocalizerParams& p, std::shared_ptr<const hmcl::observation::RangeModel> range) {
    return Localizer(p, MotionModel(), terms(std::move(range)), height_);
  }
};

Matrix6d initialCovariance() {
  Matrix6d cov = Matrix6d::Zero();
  cov.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.01 * 0.01, 0.01 * 0.01, 0.01 * 0.01, 0.05 * 0.05;
  return cov;
}

TEST_F(SyntheticWorld, RaycastingTracksDriftingOdometryWithin5cmAnd3deg) {
  const auto truth = walk();
  Localizer localizer = makeLocalizer(params(500), raycast_);
  localizer.initializeGaussian(truth[0], initialCovariance());
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(100));
  EXPECT_GT(r.updates, 50);
  EXPECT_LT(r.max_xy_error, 0.05);
  EXPECT_LT(r.max_yaw_error, 3.0 * M_PI / 180.0);
  const PoseEstimate e = localizer.estimate();
  EXPECT_NEAR(e.mean.z(), hmcl::testing::kFaceOffset + kTorsoHeight, 0.03);
  EXPECT_GT(e.covariance(0, 0), 0.0);  // a real covariance, not zero
}

TEST_F(SyntheticWorld, EndpointTracksDriftingOdometryWithin5cmAnd3deg) {
  const auto truth = walk();
  Localizer localizer = makeLocalizer(params(500), endpoint_);
  localizer.initializeGaussian(truth[0], initialCovariance());
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(100));
  EXPECT_LT(r.max_xy_error, 0.05);
  EXPECT_LT(r.max_yaw_error, 3.0 * M_PI / 180.0);
}

TEST_F(SyntheticWorld, SameSeedGivesIdenticalResultsForOneAndTwoThreadsAndTwoThreadsRun) {
  // 10,000 particles × 60 beams is above the parallel threshold: the second run really uses two
  // threads (the update report says how many ran), and every particle's weight must not change.
  const auto truth = walk();
  const auto odo = driftingOdometry(truth);
  hmcl::testing::PlanarLaser laser;
  Eigen::Isometry3d laser_in_torso = Eigen::Isometry3d::Identity();
  laser_in_torso.translation() = kLaserInTorso;
  std::vector<std::vector<double>> log_weights(2), log_likelihoods(2);
  std::vector<double> xs;
  for (int threads : {1, 2}) {
    LocalizerParams p = params(10000);
    p.threads = threads;
    Localizer localizer = makeLocalizer(p, endpoint_);
    localizer.initializeGaussian(truth[0], initialCovariance());
    mrpt::random::CRandomGenerator rng(11);
    int updates = 0;
    for (size_t i = 0; i < 40; ++i) {
      const auto ranges = laser.scan(world_, toIsometry(truth[i]) * laser_in_torso, rng);
      Measurement m;
      m.utime = static_cast<int64_t>(i) * 100000;
      m.odometry = odo[i];
      m.ranges.push_back({"laser", laser_in_torso,
                          hmcl::observation::beamsFromPlanarScan(ranges, float(laser.rad0()), float(laser.radstep()), beamFilter(60))});
      m.torso_height = kTorsoHeight;
      m.roll_pitch = Eigen::Vector2d(0, 0);
      const auto report = localizer.update(m);
      if (!report) continue;
      ++updates;
      ASSERT_EQ(report->threads_used, threads) << "update " << i;
      // The reweighting of the updated particles, bit for bit (resampling would hide differences).
      std::vector<double> values;
      UpdateReport again;
      localizer.reweigh(m, values, &again);
      ASSERT_EQ(again.threads_used, threads);
      log_likelihoods[size_t(threads - 1)].insert(log_likelihoods[size_t(threads - 1)].end(), values.begin(), values.end());
      ASSERT_EQ(report->terms.size(), 3u);
      EXPECT_EQ(report->terms[0].name, "endpoint(laser)");
      EXPECT_EQ(report->terms[0].readings, 60u);
    }
    EXPECT_GE(updates, 14);
    for (size_t i = 0; i < localizer.particles().size(); ++i) log_weights[size_t(threads - 1)].push_back(localizer.particles().logWeight(i));
    xs.push_back(localizer.estimate().mean.x());
    xs.push_back(localizer.estimate().mean.yaw());
  }
  ASSERT_EQ(log_weights[0].size(), 10000u);
  EXPECT_EQ(log_weights[0], log_weights[1]);
  ASSERT_EQ(log_likelihoods[0].size(), log_likelihoods[1].size());
  for (size_t k = 0; k < log_likelihoods[0].size(); ++k) ASSERT_EQ(log_likelihoods[0][k], log_likelihoods[1][k]) << k;
  EXPECT_EQ(xs[0], xs[2]);
  EXPECT_EQ(xs[1], xs[3]);
}

TEST_F(SyntheticWorld, GlobalLocalizationConvergesWithin3m) {
  const auto truth = walk();
  LocalizerParams p = params(1000);
  p.global_num_particles = 30000;
  Localizer localizer = makeLocalizer(p, endpoint_);
  localizer.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  EXPECT_EQ(localizer.mode(), Mode::Global);
  EXPECT_EQ(localizer.particles().size(), 30000u);
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(60), truth.size());
  ASSERT_GE(r.walked_until_converged, 0.0) << "never converged";
  EXPECT_LE(r.walked_until_converged, 3.0);
  EXPECT_LT(r.final_xy_error, 0.10);
  EXPECT_EQ(localizer.particles().size(), 1000u);  // reduced once converged
}

// global_particles_per_m2: the start count follows the standable floor area (cells × spacing²),
// never below global_num_particles; 0 keeps the fixed count.
TEST_F(SyntheticWorld, GlobalParticleCountGrowsWithTheFloorArea) {
  LocalizerParams p = params(500);
  p.global_num_particles = 1000;
  Localizer fixed = makeLocalizer(p, endpoint_);
  fixed.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  EXPECT_EQ(fixed.particles().size(), 1000u);
  const double area = fixed.standableArea();
  ASSERT_GT(area, 10.0);
  p.global_particles_per_m2 = 4000.0 / area;  // 4000 particles on this floor
  Localizer dense = makeLocalizer(p, endpoint_);
  dense.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  EXPECT_NEAR(double(dense.particles().size()), 4000.0, 1.0);
  p.global_particles_per_m2 = 100.0 / area;  // fewer than global_num_particles: the fixed count
  Localizer sparse = makeLocalizer(p, endpoint_);
  sparse.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  EXPECT_EQ(sparse.particles().size(), 1000u);
}

// Two range sensors in one filter (a lidar and a depth camera), the second's view 1 cm after the
// first's: with filter.update.per_source_correction each corrects once the robot moved
// min_distance since that sensor's own last correction; with the default one gate for all, the
// second is propagated only (the G1 fused in geb079: 2.67 cm mean xy, 1.64 cm per source).
TEST_F(SyntheticWorld, PerSourceCorrectionLetsEachSensorCorrectAfterItsOwnMotion) {
  for (const bool per_source : {false, true}) {
    LocalizerParams p = params(200);
    p.update.per_source_correction = per_source;
    auto first = std::make_shared<RangeTerm>("endpoint", "laser", endpoint_);
    auto second = std::make_shared<RangeTerm>("endpoint", "depth", endpoint_);
    Localizer localizer(p, MotionModel(), {first, second, std::make_shared<HeightTerm>(height_)}, height_);
    const CPose3D start(1.0, 1.5, hmcl::testing::kFaceOffset + kTorsoHeight, 0, 0, 0);
    localizer.initializeGaussian(start, initialCovariance());
    mrpt::random::CRandomGenerator rng(5);
    std::map<std::string, int> corrections;
    for (int k = 0; k < 20; ++k) {  // 6 cm steps (min_distance 5 cm)
      for (const std::string sensor : {"laser", "depth"}) {
        const double x = 0.06 * k + (sensor == "depth" ? 0.01 : 0.0);
        Measurement m = laserMeasurement(int64_t(k) * 300000 + (sensor == "depth" ? 100000 : 0),
                                         CPose3D(x, 0, kTorsoHeight, 0, 0, 0), start + CPose3D(x, 0, 0, 0, 0, 0), rng);
        m.ranges.front().sensor = sensor;
        const auto report = localizer.update(m);
        ASSERT_TRUE(report) << sensor << " at step " << k << ": due by its own motion";
        if (report->corrected) ++corrections[sensor];
      }
    }
    EXPECT_EQ(corrections["laser"], 20) << "per_source " << per_source;
    EXPECT_EQ(corrections["depth"], per_source ? 20 : 0);
    EXPECT_LT(std::hypot(localizer.estimate().mean.x() - 2.15, localizer.estimate().mean.y() - 1.5), 0.05);
  }
}

// A ray-casting filter that searches globally with the likelihood field (`when: global` /
// `when: tracking` on the two range terms): each weighs only in its mode, and it converges.
TEST_F(SyntheticWorld, TermsWeighOnlyInTheirModes) {
  const auto truth = walk();
  LocalizerParams p = params(1000);
  p.global_num_particles = 30000;
  auto search = std::make_shared<RangeTerm>("endpoint", "laser", endpoint_);
  auto track = std::make_shared<RangeTerm>("raycast", "laser", raycast_, true);
  search->when = TermWhen::Global, track->when = TermWhen::Tracking;
  Localizer localizer(p, MotionModel(), {search, track, std::make_shared<HeightTerm>(height_), std::make_shared<AttitudeTerm>(attitude_)},
                      height_);
  localizer.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(60), truth.size());
  ASSERT_GE(r.walked_until_converged, 0.0) << "never converged";
  EXPECT_LE(r.walked_until_converged, 3.0);
  EXPECT_LT(r.final_xy_error, 0.10);
  const auto count = [](const std::map<std::string, int>& m, const std::string& name) {
    const auto it = m.find(name);
    return it == m.end() ? 0 : it->second;
  };
  EXPECT_GT(count(r.weighed_while_global, "endpoint(laser)"), 0);
  EXPECT_EQ(count(r.weighed_while_global, "raycast(laser)"), 0);
  EXPECT_GT(count(r.weighed_while_tracking, "raycast(laser)"), 10);
  EXPECT_EQ(count(r.weighed_while_tracking, "endpoint(laser)"), 0);
  EXPECT_EQ(count(r.weighed_while_global, "height"), count(r.weighed_while_global, "endpoint(laser)"));  // always
}

TEST_F(SyntheticWorld, KldGlobalLocalizationStartsAtMaxAndShrinks) {
  const auto truth = walk();
  LocalizerParams p = params(1000);
  p.resample.kld.enabled = true;
  p.resample.kld.min_particles = 300;
  p.resample.kld.max_particles = 30000;
  Localizer localizer = makeLocalizer(p, endpoint_);
  localizer.initializeGlobal(kTorsoHeight, 0.0, 0.0);
  EXPECT_EQ(localizer.particles().size(), 30000u);
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(60), truth.size());
  ASSERT_GE(r.walked_until_converged, 0.0) << "never converged";
  EXPECT_LT(r.final_xy_error, 0.10);
  EXPECT_GE(localizer.particles().size(), 300u);
  EXPECT_LT(localizer.particles().size(), 3000u);
}

TEST_F(SyntheticWorld, KidnappedRobotIsRecovered) {
  // After 1.6 m the robot is carried 1.2 m sideways and turned; odometry does not see it.
  const auto truth = walk();
  const size_t kidnap_at = 80;
  const CPose3D jump(0.0, 1.2, 0.0, 0.5, 0, 0);
  std::vector<CPose3D> kidnapped = truth;
  for (size_t i = kidnap_at; i < truth.size(); ++i) kidnapped[i] = (truth[kidnap_at] + jump) + (truth[i] - truth[kidnap_at]);
  LocalizerParams p = params(2000);
  Localizer localizer = makeLocalizer(p, endpoint_);
  localizer.initializeGaussian(truth[0], initialCovariance());
  const RunResult r = run(localizer, truth, driftingOdometry(truth), beamFilter(60), truth.size(), &kidnapped);
  EXPECT_LT(r.final_xy_error, 0.10) << "not recovered";
}

// A range model that explains nothing (every likelihood non-finite or vanishing).
class HopelessModel : public hmcl::observation::RangeModel {
 public:
  void logLikelihoods(const Eigen::Isometry3f*, size_t n, const hmcl::observation::Beams&, double* out) const override {
    for (size_t i = 0; i < n; ++i) out[i] = i % 2 ? -INFINITY : NAN;
  }
};

TEST_F(SyntheticWorld, UpdateThatExplainsNoParticleKeepsParticlesAndReportsIt) {
  LocalizerParams p = params(100);
  p.lost.after = 0;  // LOST at the first update that disagrees (default: once it lasts 4 s)
  Localizer localizer(p, MotionModel(),
                      {std::make_shared<RangeTerm>("hopeless", "laser", std::make_shared<HopelessModel>())});
  localizer.initializeGaussian(CPose3D(2, 2, kTorsoHeight, 0, 0, 0), initialCovariance());
  hmcl::observation::Beams beams = hmcl::observation::beamsFromPlanarScan({1.0f, 2.0f}, 0.0f, 0.1f, beamFilter(0));
  Measurement m;
  m.utime = 0;
  m.ranges.push_back({"laser", Eigen::Isometry3d::Identity(), beams});
  const auto before = localizer.particles().pose(17).position;
  const auto report = localizer.update(m);
  ASSERT_TRUE(report);
  EXPECT_TRUE(report->all_unlikely);
  EXPECT_EQ(localizer.mode(), Mode::Lost);
  EXPECT_EQ(localizer.particles().size(), 100u);
  EXPECT_EQ(localizer.particles().pose(17).position.x(), before.x());
  for (size_t i = 0; i < localizer.particles().size(); ++i) ASSERT_TRUE(std::isfinite(localizer.particles().logWeight(i)));
  EXPECT_NEAR(report->effective_sample_size, 100.0, 1e-9);
}

// Issue 13: standing still is no new evidence. A 1 m walk, then 60 s at one pose with an update
// every 2 s (max_interval): at least half of the particles stay distinct and the estimate moves
// < 1 cm. With both motion triggers off every update corrects, and the same view counted again and
// again collapses the cloud (the second run shows that the first can fail).
TEST_F(SyntheticWorld, StandingStillForOneMinuteNeitherCollapsesNorMoves) {
  const auto walkThenStand = [&](bool motion_triggers) {
    LocalizerParams p = params(500);
    if (!motion_triggers) p.update.min_distance = p.update.min_rotation = -1;
    Localizer localizer = makeLocalizer(p, raycast_);
    mrpt::random::CRandomGenerator rng(5);
    const std::vector<CPose3D> truth = walk();
    localizer.initializeGaussian(truth.front(), initialCovariance());
    std::optional<CPose3D> stand_start;
    const size_t walked = 50;  // 1 m
    for (size_t k = 0; k <= walked + 30; ++k) {  // then 30 updates 2 s apart: 60 s
      const size_t i = std::min(k, walked);
      const int64_t utime = k <= walked ? int64_t(k) * 100000 : int64_t(walked) * 100000 + int64_t(k - walked) * 2000000;
      // Standing, each scan's sensor noise differs: a new view of the same scene.
      const Measurement m = laserMeasurement(utime, truth[i] - truth.front() + CPose3D(0, 0, kTorsoHeight, 0, 0, 0),
                                             truth[i], rng);
      const auto report = localizer.update(m);
      if (k > walked) {
        EXPECT_TRUE(report) << "max_interval makes every standing update due";
      }
      if (k == walked + 1) stand_start = localizer.estimate().mean;  // propagated to the standing pose
    }
    std::set<std::array<double, 3>> distinct;
    for (const Pose& q : localizer.particles().poses()) distinct.insert({q.position.x(), q.position.y(), q.yaw()});
    const CPose3D last = localizer.estimate().mean;
    const double moved = std::hypot(last.x() - stand_start->x(), last.y() - stand_start->y());
    std::printf("motion triggers %s: after the stand %zu of 500 distinct, estimate moved %.4f m\n",
                motion_triggers ? "on" : "off", distinct.size(), moved);
    return std::make_pair(distinct.size(), moved);
  };
  const auto [distinct, moved] = walkThenStand(true);
  EXPECT_GE(distinct, 250u);
  EXPECT_LT(moved, 0.01);
  const auto [collapsed, unused] = walkThenStand(false);
  EXPECT_LT(collapsed, 250u) << "every view counted: the cloud should collapse";
}

// Issue 13: recovery cannot hurt tracking. Scans taken elsewhere for two seconds (as if a door
// opened onto a room the map lacks) make augmented MCL's evidence drop: the probe starts, but its
// particles never enter the estimate, and a short spell of bad scans cannot make it replace the
// cloud. `switch_at_once` lowers the switch rule to one winning update: then it does switch (the
// check that this test exercises the rule).
TEST_F(SyntheticWorld, ScansThatFitElsewhereForTwoSecondsDoNotMoveTheEstimate) {
  const auto worstDuringTheSpell = [&](bool switch_at_once, int& switches) {
    LocalizerParams p = params(500);
    if (switch_at_once) {
      p.recovery_switch_updates = 1, p.recovery_switch_evidence = 0;
      p.recovery_switch_distance = p.recovery_switch_rotation = 0;  // no travel needed
      p.lost.track_agreement = 1.01;                                // nor a disagreeing cloud
    }
    Localizer localizer = makeLocalizer(p, raycast_);
    mrpt::random::CRandomGenerator rng(7);
    const std::vector<CPose3D> truth = walk();
    localizer.initializeGaussian(truth.front(), initialCovariance());
    double worst = 0;
    switches = 0;
    for (size_t i = 0; i < truth.size(); ++i) {
      const bool elsewhere = i >= 100 && i < 120;  // 2 s, 40 cm walked
      const CPose3D from = elsewhere ? CPose3D(3.0, 3.0, truth[i].z(), M_PI / 2, 0, 0) : truth[i];
      const Measurement m =
          laserMeasurement(int64_t(i) * 100000, truth[i] - truth.front() + CPose3D(0, 0, kTorsoHeight, 0, 0, 0), from, rng);
      const auto report = localizer.update(m);
      if (!report) continue;
      switches += report->switched;
      const CPose3D e = localizer.estimate().mean;
      if (i >= 100 && i < 140) worst = std::max(worst, std::hypot(e.x() - truth[i].x(), e.y() - truth[i].y()));
    }
    return worst;
  };
  int switches = 0;
  const double worst = worstDuringTheSpell(false, switches);
  std::printf("shipped rule: worst xy error during and after the spell %.3f m, %d switches\n", worst, switches);
  EXPECT_LT(worst, 0.10);
  EXPECT_EQ(switches, 0);
  const double hurt = worstDuringTheSpell(true, switches);
  std::printf("switch at once: worst %.3f m, %d switches\n", hurt, switches);
  EXPECT_GT(switches, 0) << "with a one-update switch rule the probe should take over";
}

// Issue 13 item 2: the map's own error widens the reported covariance and nothing else; from a
// configuration it defaults to the map resolution / sqrt(24).
TEST_F(SyntheticWorld, MapSigmaWidensOnlyTheReportedCovariance) {
  const auto truth = walk();
  const std::vector<CPose3D> short_walk(truth.begin(), truth.begin() + 40);
  LocalizerParams plain = params(300), widened = params(300);
  plain.map_sigma = 0, widened.map_sigma = 0.03;
  Localizer a = makeLocalizer(plain, endpoint_), b = makeLocalizer(widened, endpoint_);
  a.initializeGaussian(truth[0], initialCovariance());
  b.initializeGaussian(truth[0], initialCovariance());
  const auto odometry = driftingOdometry(short_walk);
  run(a, short_walk, odometry, beamFilter(60));
  run(b, short_walk, odometry, beamFilter(60));
  ASSERT_EQ(a.particles().poses().size(), b.particles().poses().size());
  for (size_t i = 0; i < a.particles().poses().size(); ++i)
    ASSERT_EQ(a.particles().poses()[i].position, b.particles().poses()[i].position) << i;
  EXPECT_EQ(a.estimate().mean, b.estimate().mean);
  const Matrix6d difference = b.estimate().covariance - a.estimate().covariance;
  Matrix6d expected = Matrix6d::Zero();
  expected(0, 0) = expected(1, 1) = expected(2, 2) = 0.03 * 0.03;  // x, y and z (not planar)
  EXPECT_LT((difference - expected).cwiseAbs().maxCoeff(), 1e-12) << difference;

  const hmcl::Config config = hmcl::Config::fromString("observation:\n  - {type: height}\n");
  EXPECT_NEAR(buildFilter(config, map_.get()).params.map_sigma, 0.05 / std::sqrt(24.0), 1e-12);
  EXPECT_EQ(buildFilter(hmcl::Config::fromString("filter: {map_sigma: 0}\n"), map_.get()).params.map_sigma, 0.0);
}

TEST_F(SyntheticWorld, TermWhenIsReadFromTheConfig) {
  const FilterSetup setup = buildFilter(
      hmcl::Config::fromString("observation:\n  - {type: height, when: global}\n  - {type: height, when: tracking}\n"
                               "  - {type: height}\n"),
      map_.get());
  ASSERT_EQ(setup.terms.size(), 3u);
  EXPECT_EQ(setup.terms[0]->when, TermWhen::Global);
  EXPECT_EQ(setup.terms[1]->when, TermWhen::Tracking);
  EXPECT_EQ(setup.terms[2]->when, TermWhen::Always);
  try {
    buildFilter(hmcl::Config::fromString("observation:\n  - {type: height, when: sometimes}\n"), map_.get());
    ADD_FAILURE() << "no error for when: sometimes";
  } catch (const hmcl::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("observation.0.when"));
  }
}

// Issue 13 item 7: a planar robot is one switch. Global localization and recovery keep z, roll
// and pitch; the initial spread and the motion model leave them alone.
TEST_F(SyntheticWorld, PlanarRobotKeepsItsHeightAndAttitude) {
  LocalizerParams p = params(300);
  p.planar = true;
  p.global_num_particles = 3000;
  Localizer localizer(p, MotionModel(), {std::make_shared<RangeTerm>("raycast", "laser", raycast_, true)}, height_);
  localizer.initializeGaussian(CPose3D(1.0, 1.5, 0.4, 0, 0, 0), initialCovariance());
  for (const Pose& q : localizer.particles().poses()) {
    ASSERT_NEAR(q.position.z(), 0.4, 1e-5);
    ASSERT_NEAR(q.rollPitch().norm(), 0.0, 1e-5);
  }
  localizer.initializeGlobal(0.4, 0.0, 0.0);
  std::set<long> levels;
  for (const Pose& q : localizer.particles().poses()) levels.insert(std::lround(q.position.z() * 100));
  EXPECT_EQ(levels.size(), 1u) << "a planar robot's global start is on one floor";
}

}  // namespace

// Beam skipping: a box that is in the world but not in the map takes the beams that hit it out of
// the weights while the filter tracks (and only then), the remaining beams scored as without the
// box; a cloud that the whole scan disagrees with keeps every beam.
TEST_F(SyntheticWorld, BeamSkippingDropsBeamsOnAnUnmappedBoxOnlyWhileTracking) {
  std::vector<Box> world = world_;
  const Box unmapped{{3.0, 0.8, 0.0}, {3.4, 2.2, 1.2}};  // 1.5 m ahead of the laser
  world.push_back(unmapped);
  const CPose3D truth(1.5, 1.5, hmcl::testing::kFaceOffset + kTorsoHeight, 0, 0, 0);
  mrpt::random::CRandomGenerator rng(7);
  hmcl::testing::PlanarLaser laser;
  Eigen::Isometry3d laser_in_torso = Eigen::Isometry3d::Identity();
  laser_in_torso.translation() = kLaserInTorso;
  Measurement m;
  m.ranges.push_back({"laser", laser_in_torso,
                      hmcl::observation::beamsFromPlanarScan(laser.scan(world, toIsometry(truth) * laser_in_torso, rng),
                                                             float(laser.rad0()), float(laser.radstep()), beamFilter(100))});
  const hmcl::observation::Beams& beams = m.ranges[0].beams;
  // The beams that end on the box (reference: their endpoint at the truth lies on its surface).
  std::vector<uint8_t> on_box(beams.size(), 0);
  size_t num_on_box = 0;
  for (size_t k = 0; k < beams.size(); ++k) {
    const Eigen::Vector3d end = toIsometry(truth) * laser_in_torso * (double(beams.ranges[k]) * beams.directions[k].cast<double>());
    on_box[k] = !beams.max_range[k] && (end.array() > unmapped.min.array() - 0.03).all() &&
                (end.array() < unmapped.max.array() + 0.03).all();
    num_on_box += on_box[k];
  }
  ASSERT_GE(num_on_box, 8u);
  ParticleSet near;
  std::vector<Pose> poses;
  for (int i = 0; i < 64; ++i)
    poses.push_back(Pose::fromCPose3D(truth + CPose3D(0.01 * rng.drawGaussian1D_normalized(),
                                                      0.01 * rng.drawGaussian1D_normalized(), 0,
                                                      0.005 * rng.drawGaussian1D_normalized(), 0, 0)));
  near.assign(poses);
  BeamSkipping skipping;
  skipping.enabled = true;
  for (const bool raycasting : {false, true}) {
    std::shared_ptr<const hmcl::observation::RangeModel> model = raycast_;
    if (!raycasting) model = endpoint_;
    const RangeTerm plain("t", "laser", model, raycasting), skipper("t", "laser", model, raycasting, skipping);
    TermScratch scratch;
    std::vector<double> unweighted(poses.size()), skipped(poses.size()), reference(poses.size());
    plain.logLikelihoods(near, 0, poses.size(), m, scratch, unweighted.data());
    // Tracking: exactly the box's beams go (the rest of the room is mapped).
    skipper.prepare(near, m, /*tracking=*/true);
    EXPECT_EQ(skipper.skippedBeams(), num_on_box) << (raycasting ? "raycast" : "endpoint");
    skipper.logLikelihoods(near, 0, poses.size(), m, scratch, skipped.data());
    Measurement without = m;
    hmcl::observation::Beams& kept = without.ranges[0].beams;
    kept.weights.assign(beams.size(), 1.f);
    for (size_t k = 0; k < beams.size(); ++k)
      if (on_box[k]) kept.weights[k] = 0.f;
    plain.logLikelihoods(near, 0, poses.size(), without, scratch, reference.data());
    for (size_t i = 0; i < poses.size(); ++i) {
      EXPECT_NEAR(skipped[i], reference[i], 1e-6 * std::abs(reference[i])) << i;
      EXPECT_NE(skipped[i], unweighted[i]) << i;
    }
    // Not tracking (a global search, a probe): nothing skipped.
    skipper.prepare(near, m, /*tracking=*/false);
    EXPECT_EQ(skipper.skippedBeams(), 0u);
    skipper.logLikelihoods(near, 0, poses.size(), m, scratch, skipped.data());
    EXPECT_EQ(skipped, unweighted);
    // A cloud outside the room: every beam disagrees, so the cloud is wrong, not the map: all kept.
    ParticleSet off;
    std::vector<Pose> off_poses;
    for (const Pose& p : poses) off_poses.push_back(p.compose(Pose::fromCPose3D(CPose3D(20.0, 0, 0, 0, 0, 0))));
    off.assign(off_poses);
    skipper.prepare(off, m, /*tracking=*/true);
    EXPECT_EQ(skipper.skippedBeams(), 0u);
  }
}
