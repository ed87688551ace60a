// The filter's steps on their own: motion sampling, weights, resampling, estimate, time sync.
#include "hmcl/geometry/geometry.hpp"
#include "hmcl/localization/drift_learner.hpp"
#include "hmcl/localization/input_checks.hpp"
#include "hmcl/localization/measurement_sync.hpp"
#include "hmcl/localization/motion_model.hpp"
#include "hmcl/localization/kld.hpp"
#include "hmcl/localization/localizer.hpp"
#include "hmcl/localization/parallel_chunks.hpp"
#include "hmcl/localization/particle_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace {

using namespace hmcl::localization;
using mrpt::poses::CPose3D;

std::vector<Pose> posesOf(const std::vector<CPose3D>& poses) {
  std::vector<Pose> out;
  for (const CPose3D& p : poses) out.push_back(Pose::fromCPose3D(p));
  return out;
}

TEST(MotionModel, SamplesHaveCalibratedMeanAndConfiguredSpread) {
  MotionModelParams p;
  p.drift_matrix << 1.1, 0.0, 0.0, 0.05, 1.0, 0.0, 0.0, 0.0, 0.9;
  p.noise_matrix << 0.1, 0.0, 0.0, 0.0, 0.05, 0.0, 0.2, 0.0, 0.1;
  p.z_noise_per_m = 0.02;
  const MotionModel model(p);
  const CPose3D u(0.1, 0.0, 0.001, 0.05, 0.0, 0.0);  // 10 cm forward, 0.05 rad left
  const Eigen::Vector3d mean = model.calibratedPlanar(u);
  EXPECT_NEAR(mean.x(), 0.11, 1e-12);
  EXPECT_NEAR(mean.y(), 0.005, 1e-12);
  EXPECT_NEAR(mean.z(), 0.045, 1e-12);
  const Eigen::Vector3d sigma = model.planarStdDev(mean);
  EXPECT_NEAR(sigma.x(), 0.011, 1e-12);
  EXPECT_NEAR(sigma.y(), 0.00025, 1e-12);
  EXPECT_NEAR(sigma.z(), 0.2 * 0.11 + 0.1 * 0.045, 1e-12);

  mrpt::random::CRandomGenerator rng(7);
  const int n = 40000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  double z_sum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const CPose3D s = model.sample(u, rng);
    const Eigen::Vector3d v(s.x(), s.y(), s.yaw());
    sum += v;
    sum_sq += v.cwiseProduct(v);
    z_sum_sq += (s.z() - 0.001) * (s.z() - 0.001);
  }
  const Eigen::Vector3d m = sum / n;
  const Eigen::Vector3d sd = (sum_sq / n - m.cwiseProduct(m)).cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m(k), mean(k), 4 * sigma(k) / std::sqrt(n)) << k;
    EXPECT_NEAR(sd(k), sigma(k), 0.02 * sigma(k)) << k;
  }
  const double distance = std::hypot(mean.x(), mean.y());
  EXPECT_NEAR(std::sqrt(z_sum_sq / n), 0.02 * distance, 0.02 * 0.02 * distance);
}

// The learner recovers a known drift from (prediction, estimate) pairs of a walk with straight
// legs and turns in place, with estimate noise whose differences telescope (as a filter's do).
TEST(DriftLearner, RecoversAKnownDriftFromNoisyEstimateIncrements) {
  using hmcl::localization::DriftLearner;
  using hmcl::localization::DriftLearningParams;
  Eigen::Matrix3d truth;  // 8 % short steps, 2 cm/m to the left, 0.05 rad/m yaw drift, turns 5 % short
  truth << 0.92, 0.0, 0.0, 0.02, 1.0, 0.0, 0.05, 0.0, 0.95;
  DriftLearningParams params;
  params.enabled = true, params.prior_m = 0.5;
  DriftLearner learner(params);
  EXPECT_TRUE(learner.correction().isIdentity());
  EXPECT_EQ(learner.summary(), "");
  mrpt::random::CRandomGenerator rng(7);
  double previous_error[3] = {0, 0, 0};
  for (int step = 0; step < 600; ++step) {
    const bool turning = step % 40 >= 32;  // 32 steps of 5 cm, then 8 of 0.2 rad
    const Eigen::Vector3d v = turning ? Eigen::Vector3d(0.0, 0.0, 0.2) : Eigen::Vector3d(0.05, 0.003, 0.0);
    Eigen::Vector3d e = truth * v;
    for (int k = 0; k < 3; ++k) {  // estimate error: 1 cm / 0.01 rad, new each step
      const double error = 0.01 * rng.drawGaussian1D_normalized();
      e[k] += error - previous_error[k];
      previous_error[k] = error;
    }
    learner.add(v, e);
  }
  const Eigen::Matrix3d& c = learner.correction();
  EXPECT_NEAR(c(0, 0), 0.92, 0.01);
  EXPECT_NEAR(c(1, 0), 0.02, 0.01);
  EXPECT_NEAR(c(2, 0), 0.05, 0.01);
  EXPECT_NEAR(c(2, 2), 0.95, 0.01);
  EXPECT_NEAR(c(0, 2), 0.0, 0.01);
  EXPECT_EQ(learner.pairs(), 600u);
  EXPECT_NE(learner.summary().find("x scale 0.9"), std::string::npos) << learner.summary();
}

// A warm start goes on from the saved correction, and new motion moves it as if it had been learned.
TEST(DriftLearner, RestoredCorrectionIsKeptAndLearnedOn) {
  using hmcl::localization::DriftLearner;
  using hmcl::localization::DriftLearningParams;
  DriftLearningParams params;
  params.enabled = true, params.prior_m = 0.5;
  DriftLearner learner(params);
  Eigen::Matrix3d saved = Eigen::Matrix3d::Identity();
  saved(0, 0) = 0.92, saved(2, 0) = 0.05;
  learner.restore(saved, 40.0);
  EXPECT_TRUE(learner.correction().isApprox(saved));
  EXPECT_EQ(learner.metresLearned(), 40.0);
  learner.add(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.046, 0, 0.0025));  // the same drift
  EXPECT_NEAR(learner.correction()(0, 0), 0.92, 0.005);  // shrunk by prior / window at most
  EXPECT_NEAR(learner.correction()(2, 0), 0.05, 0.005);
  saved(0, 0) = 0.2;  // out of bounds: clamped as a learned one is
  learner.restore(saved, 5.0);
  EXPECT_DOUBLE_EQ(learner.correction()(0, 0), 1.0 - params.max_correction);
}

TEST(DriftLearner, StaysWithinItsBoundsAndIgnoresNoMotion) {
  using hmcl::localization::DriftLearner;
  using hmcl::localization::DriftLearningParams;
  DriftLearningParams params;
  params.enabled = true, params.max_correction = 0.25;
  DriftLearner learner(params);
  learner.add(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0, 0));  // standing: nothing to learn
  learner.add(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(NAN, 0, 0));
  EXPECT_EQ(learner.pairs(), 0u);
  EXPECT_TRUE(learner.correction().isIdentity());
  for (int i = 0; i < 400; ++i) learner.add(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.025, 0, 0));  // half
  EXPECT_DOUBLE_EQ(learner.correction()(0, 0), 0.75);  // clamped, not 0.5
  // Forgetting: after a further 60 m (3 windows) of true odometry the old drift has faded.
  for (int i = 0; i < 1200; ++i) learner.add(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.05, 0, 0));
  EXPECT_NEAR(learner.correction()(0, 0), 1.0, 0.03);
  learner.reset();
  EXPECT_TRUE(learner.correction().isIdentity());
}

TEST(ParticleSet, EffectiveSampleSizeAndNonFiniteLikelihoods) {
  ParticleSet set;
  set.assign(std::vector<Pose>(100));
  EXPECT_NEAR(set.effectiveSampleSize(), 100.0, 1e-9);
  std::vector<double> ll(100, -1000.0);
  ll[3] = 0.0;
  ll[7] = NAN;
  ll[9] = -INFINITY;
  set.addLogLikelihoods(ll);
  EXPECT_NEAR(set.effectiveSampleSize(), 1.0, 1e-9);
  for (size_t i = 0; i < set.size(); ++i) EXPECT_TRUE(std::isfinite(set.logWeight(i))) << i;
  EXPECT_DOUBLE_EQ(set.logWeight(3), 0.0);
  EXPECT_DOUBLE_EQ(set.logWeight(7), -1000.0);  // non-finite counts as the worst finite value
  // Two equal halves: N_eff = 2.
  std::vector<double> two(100, -INFINITY);
  ParticleSet pair;
  pair.assign(std::vector<Pose>(100));
  for (int i = 0; i < 100; ++i) two[i] = i < 2 ? -5.0 : -800.0;
  pair.addLogLikelihoods(two);
  EXPECT_NEAR(pair.effectiveSampleSize(), 2.0, 1e-6);
}

TEST(ParticleSet, LowVarianceResamplingKeepsEveryCountWithinOneOfItsExpectation) {
  const int groups = 4, per_group = 250, n = groups * per_group;
  std::vector<CPose3D> poses;
  std::vector<double> ll;
  const double w[groups] = {0.1, 0.2, 0.3, 0.4};
  for (int g = 0; g < groups; ++g)
    for (int k = 0; k < per_group; ++k) {
      poses.emplace_back(g, 0, 0, 0, 0, 0);
      ll.push_back(std::log(w[g] / per_group));
    }
  mrpt::random::CRandomGenerator rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    ParticleSet set;
    set.assign(posesOf(poses));
    set.addLogLikelihoods(ll);
    set.resample(ResamplingScheme::LowVariance, rng);
    ASSERT_EQ(set.size(), static_cast<size_t>(n));
    std::map<int, int> counts;
    for (size_t i = 0; i < set.size(); ++i) ++counts[static_cast<int>(set.pose(i).position.x())];
    for (int g = 0; g < groups; ++g) EXPECT_NEAR(counts[g], w[g] * n, 1.0) << "group " << g;
    EXPECT_NEAR(set.effectiveSampleSize(), n, 1e-6);  // equal weights afterwards
  }
}

TEST(ParticleSet, MultinomialResamplingIsUnbiasedButNoisier) {
  std::vector<CPose3D> poses;
  std::vector<double> ll;
  for (int k = 0; k < 1000; ++k) {
    poses.emplace_back(k < 500 ? 0 : 1, 0, 0, 0, 0, 0);
    ll.push_back(k < 500 ? std::log(0.25) : std::log(0.75));
  }
  mrpt::random::CRandomGenerator rng(5);
  double total = 0;
  for (int trial = 0; trial < 20; ++trial) {
    ParticleSet set;
    set.assign(posesOf(poses));
    set.addLogLikelihoods(ll);
    set.resample(ResamplingScheme::Multinomial, rng);
    int ones = 0;
    for (size_t i = 0; i < set.size(); ++i) ones += set.pose(i).position.x() > 0.5;
    total += ones;
  }
  EXPECT_NEAR(total / 20.0, 750.0, 10.0);
}

TEST(PoseEstimate, WeightedRotationMeanAndCovariance) {
  ParticleSet set;
  set.assign(posesOf({CPose3D(1, 2, 0.3, 0.1, 0, 0), CPose3D(3, 2, 0.3, -0.1, 0, 0)}));
  set.addLogLikelihoods({std::log(0.75), std::log(0.25)});
  const PoseEstimate e = estimatePose(set);
  EXPECT_NEAR(e.mean.x(), 1.5, 1e-9);
  EXPECT_NEAR(e.mean.y(), 2.0, 1e-9);
  EXPECT_NEAR(e.mean.z(), 0.3, 1e-9);
  EXPECT_NEAR(e.mean.yaw(), 0.05, 2e-4);  // weighted, not the unweighted 0
  EXPECT_NEAR(e.covariance(0, 0), 0.75 * 0.25 + 0.25 * 2.25, 1e-9);
  EXPECT_NEAR(e.covariance(5, 5), 0.75 * 0.05 * 0.05 + 0.25 * 0.15 * 0.15, 1e-5);
  EXPECT_NEAR(e.covariance(0, 5), 0.75 * (-0.5) * 0.05 + 0.25 * 1.5 * (-0.15), 1e-5);
  EXPECT_NEAR(e.covariance(3, 3), 0.0, 1e-12);
}

TEST(PoseEstimate, RotationMeanAcrossPlusMinusPi) {
  ParticleSet set;
  set.assign(posesOf({CPose3D(0, 0, 0, M_PI - 0.05, 0, 0), CPose3D(0, 0, 0, -M_PI + 0.05, 0, 0)}));
  const PoseEstimate e = estimatePose(set);
  EXPECT_NEAR(std::abs(e.mean.yaw()), M_PI, 1e-6);  // averaging the angles would give 0
  EXPECT_NEAR(e.covariance(5, 5), 0.05 * 0.05, 1e-6);
}

// Issue 13: the estimate of a multimodal cloud is its heaviest cluster's, not the mean between them.
Pose poseAt(double x, double y, double yaw) {
  return {Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(x, y, 0.3)};
}

TEST(ClusteredEstimate, TwoHypothesesGiveTheHeavierOneNotTheMeanBetween) {
  std::vector<Pose> poses;
  mrpt::random::CRandomGenerator rng(3);
  for (int i = 0; i < 300; ++i) poses.push_back(poseAt(1 + 0.05 * rng.drawGaussian1D_normalized(), 2, 0.1));
  for (int i = 0; i < 200; ++i) poses.push_back(poseAt(9 + 0.05 * rng.drawGaussian1D_normalized(), 2, 0.1));
  ParticleSet set;
  set.assign(poses);
  const ClusteredEstimate e = estimateDominantCluster(set, ClusterParams{});
  EXPECT_NEAR(e.estimate.mean.x(), 1.0, 0.02);  // the plain mean is at 4.2, in between
  EXPECT_NEAR(estimatePose(set).mean.x(), 4.2, 0.02);
  EXPECT_NEAR(e.weight, 0.6, 1e-9);
  EXPECT_EQ(e.particles, 300u);
  EXPECT_EQ(e.hypotheses, 2u);
  EXPECT_LT(e.estimate.covariance(0, 0), 0.01);
  // The same place facing the other way is another hypothesis (a corridor's mirror image).
  for (int i = 300; i < 500; ++i) poses[i] = poseAt(1, 2, 0.1 + M_PI);
  set.assign(poses);
  const ClusteredEstimate mirrored = estimateDominantCluster(set, ClusterParams{});
  EXPECT_EQ(mirrored.hypotheses, 2u);
  EXPECT_NEAR(mirrored.estimate.mean.yaw(), 0.1, 1e-6);
  // Hypotheses 20 km apart: cells found by hashing, not through the dense index over the bounding box.
  for (int i = 300; i < 500; ++i) poses[i] = poseAt(20000 + 0.05 * rng.drawGaussian1D_normalized(), 2, 0.1);
  set.assign(poses);
  const ClusteredEstimate far = estimateDominantCluster(set, ClusterParams{});
  EXPECT_EQ(far.hypotheses, 2u);
  EXPECT_EQ(far.particles, 300u);
  EXPECT_NEAR(far.estimate.mean.x(), 1.0, 0.02);
}

TEST(ClusteredEstimate, OneConnectedCloudIsOneClusterWhateverItsExtent) {
  // A 3 m long, connected line of particles across yaw ±π: one cluster, the plain weighted mean.
  std::vector<Pose> poses;
  for (int i = 0; i < 301; ++i) poses.push_back(poseAt(0.01 * i, 0, i % 2 ? M_PI - 0.01 : -M_PI + 0.01));
  ParticleSet set;
  set.assign(poses);
  const ClusteredEstimate e = estimateDominantCluster(set, ClusterParams{});
  EXPECT_EQ(e.hypotheses, 1u);
  EXPECT_EQ(e.particles, 301u);
  EXPECT_NEAR(e.estimate.mean.x(), estimatePose(set).mean.x(), 1e-12);
  // Compact (the fast path) and spread clouds agree with estimatePose when there is one cluster.
  std::vector<Pose> compact(poses.begin(), poses.begin() + 20);
  set.assign(compact);
  EXPECT_NEAR(estimateDominantCluster(set, ClusterParams{}).estimate.mean.x(), estimatePose(set).mean.x(), 1e-12);
}

TEST(MeasurementSync, ScanWaitsForLaterOdometryAndInterpolates) {
  MeasurementSync sync(/*use_joints=*/true, /*use_imu=*/true);
  sync.addOdometry(1000, CPose3D(0, 0, 0.30, 0, 0, 0), 0.30);
  sync.addImu(1000, 0.0, 0.0);
  sync.addJoints(1000, {0.0});
  hmcl::observation::Beams beams;
  sync.addScan("laser", 1500, beams);
  EXPECT_FALSE(sync.takeReady());  // odometry at 1500 not there yet
  sync.addOdometry(2000, CPose3D(0.1, 0, 0.32, 0.2, 0, 0), 0.32);
  EXPECT_FALSE(sync.takeReady());  // IMU and joints not yet either
  sync.addImu(2000, 0.02, -0.04);
  sync.addJoints(2000, {0.5});
  const auto ready = sync.takeReady();
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->utime, 1500);
  EXPECT_NEAR(ready->odometry.x(), 0.05, 1e-12);
  EXPECT_NEAR(ready->odometry.yaw(), 0.1, 1e-9);
  EXPECT_NEAR(ready->torso_height, 0.31, 1e-12);
  EXPECT_NEAR(ready->roll_pitch->x(), 0.01, 1e-12);
  EXPECT_NEAR(ready->roll_pitch->y(), -0.02, 1e-12);
  EXPECT_NEAR(ready->joints[0], 0.25, 1e-12);
  EXPECT_FALSE(sync.takeReady());
}

TEST(MeasurementSync, NewerScanSupersedesAndEarlyScanIsCounted) {
  MeasurementSync sync(false, false);
  hmcl::observation::Beams beams;
  sync.addOdometry(1000, CPose3D(), 0.3);
  sync.addScan("laser", 500, beams);  // before any odometry: can never be completed
  EXPECT_EQ(sync.stats().scans_before_odometry, 1);
  sync.addScan("laser", 1200, beams);
  sync.addScan("laser", 1300, beams);  // supersedes 1200
  sync.addScan("laser", 1250, beams);  // older than the pending one: dropped
  sync.addOdometry(1400, CPose3D(), 0.3);
  const auto ready = sync.takeReady();
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->utime, 1300);
  EXPECT_EQ(sync.stats().scans_superseded, 2);
  EXPECT_EQ(sync.stats().scans_in, 4);
}

}  // namespace

namespace {


TEST(StreamClock, OneAbsurdStampNeitherStallsNorPoisonsTheStream) {
  hmcl::StreamClock clock(5000000);
  EXPECT_EQ(clock.check(1000), hmcl::StreamClock::Verdict::Accept);
  EXPECT_EQ(clock.check(2000), hmcl::StreamClock::Verdict::Accept);
  EXPECT_EQ(clock.check(2000), hmcl::StreamClock::Verdict::Backwards);
  EXPECT_EQ(clock.check(1500), hmcl::StreamClock::Verdict::Backwards);
  EXPECT_EQ(clock.check(int64_t(1) << 62), hmcl::StreamClock::Verdict::Jump);
  EXPECT_EQ(clock.check(3000), hmcl::StreamClock::Verdict::Accept);  // the true stream goes on
  EXPECT_EQ(clock.check(-(int64_t(1) << 62)), hmcl::StreamClock::Verdict::Jump);
  EXPECT_EQ(clock.check(4000), hmcl::StreamClock::Verdict::Accept);
  EXPECT_EQ(clock.newest(), 4000);
}

TEST(StreamClock, AConfirmedJumpIsANewTimeline) {
  hmcl::StreamClock clock(5000000, 3);
  clock.check(1000000000);
  EXPECT_EQ(clock.check(10), hmcl::StreamClock::Verdict::Jump);  // a log restarted from 0
  EXPECT_EQ(clock.check(20), hmcl::StreamClock::Verdict::Jump);
  EXPECT_EQ(clock.check(30), hmcl::StreamClock::Verdict::NewTimeline);
  EXPECT_EQ(clock.check(40), hmcl::StreamClock::Verdict::Accept);
}

TEST(MeasurementSync, RejectsNonFiniteAndOutOfOrderSamplesAndCountsThem) {
  MeasurementSync sync(true, true);
  EXPECT_TRUE(sync.addOdometry(1000, CPose3D(), 0.3));
  EXPECT_FALSE(sync.addOdometry(2000, CPose3D(NAN, 0, 0, 0, 0, 0), 0.3));
  EXPECT_FALSE(sync.addOdometry(2000, CPose3D(), INFINITY));
  EXPECT_FALSE(sync.addOdometry(500, CPose3D(), 0.3));  // time backwards
  EXPECT_FALSE(sync.addImu(1000, NAN, 0));
  EXPECT_FALSE(sync.addJoints(1000, {0.1, NAN}));
  EXPECT_TRUE(sync.addImu(1000, 0, 0));
  EXPECT_FALSE(sync.addImu(1000, 0, 0));  // duplicate
  EXPECT_EQ(sync.stats().non_finite, 4);
  EXPECT_EQ(sync.stats().time_backwards, 2);
  EXPECT_EQ(sync.stats().rejected(), 6);
}

TEST(MeasurementSync, AScanFromTheFarFutureDoesNotBlockTheTrueOnes) {
  MeasurementSync sync(false, false);
  hmcl::observation::Beams beams;
  sync.addOdometry(1000000, CPose3D(), 0.3);
  EXPECT_FALSE(sync.addScan("laser", int64_t(1) << 60, beams));
  EXPECT_EQ(sync.stats().scans_future, 1);
  EXPECT_TRUE(sync.addScan("laser", 1050000, beams));
  EXPECT_TRUE(sync.addOdometry(1100000, CPose3D(0.1, 0, 0, 0, 0, 0), 0.3));
  const auto ready = sync.takeReady();
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->utime, 1050000);
  EXPECT_NEAR(ready->odometry.x(), 0.05, 1e-9);
}

TEST(InputChecks, RejectWhatTheFilterMustNotSee) {
  using namespace hmcl::localization;
  const double pos[3] = {1, 2, 3}, unit[4] = {1, 0, 0, 0}, zero[4] = {0, 0, 0, 0}, nan_pos[3] = {NAN, 0, 0};
  EXPECT_TRUE(checkedPose(pos, unit));
  EXPECT_FALSE(checkedPose(pos, zero));
  EXPECT_FALSE(checkedPose(nan_pos, unit));
  double cov[6][6] = {};
  for (int k = 0; k < 6; ++k) cov[k][k] = 0.01;
  EXPECT_TRUE(checkedCovariance(cov));
  cov[2][2] = -1;  // not positive definite
  EXPECT_FALSE(checkedCovariance(cov));
  cov[2][2] = 0.01, cov[0][1] = 5;  // not symmetric
  EXPECT_FALSE(checkedCovariance(cov));
  cov[0][1] = 0, cov[3][3] = NAN;
  EXPECT_FALSE(checkedCovariance(cov));
  // Finite but absurd (an INITIAL_POSE found by fuzzing put particles at 3·10²⁶² m, where the
  // cluster's cell index overflowed int32): positions beyond 1000 km and σ beyond 1000 km are refused.
  const double far_pos[3] = {0, 0, 3.4e262}, edge_pos[3] = {-1e6, 1e6, 0}, past_edge[3] = {1.0000001e6, 0, 0};
  EXPECT_FALSE(checkedPose(far_pos, unit));
  EXPECT_TRUE(checkedPose(edge_pos, unit));
  EXPECT_FALSE(checkedPose(past_edge, unit));
  cov[3][3] = 0.01, cov[2][2] = 1e12;
  EXPECT_TRUE(checkedCovariance(cov));
  cov[2][2] = 1.01e12;
  EXPECT_FALSE(checkedCovariance(cov));
  cov[2][2] = 0.01, cov[5][0] = -2.36e306;  // below the diagonal only: |c - cᵀ|² overflows to inf
  EXPECT_FALSE(checkedCovariance(cov));
  cov[5][0] = 0;
  EXPECT_TRUE(checkedCovariance(cov));
  EXPECT_EQ(hmcl::geometry::saturatedFloor(-0.5), -1);
  EXPECT_EQ(hmcl::geometry::saturatedFloor(3.4e262), 1 << 30);
  EXPECT_EQ(hmcl::geometry::saturatedFloor(-3.4e262), -(1 << 30));
  EXPECT_EQ(hmcl::geometry::saturatedFloor(NAN), 0);
  const auto q = chainJointPositions({"HeadYaw", "HeadPitch"}, {"HeadPitch", "LKneePitch", "HeadYaw"}, {0.2f, 1.f, 0.1f});
  ASSERT_TRUE(q);
  EXPECT_NEAR((*q)[0], 0.1, 1e-6);
  EXPECT_NEAR((*q)[1], 0.2, 1e-6);
  EXPECT_FALSE(chainJointPositions({"HeadYaw", "HeadPitch"}, {"HeadYaw"}, {0.1f}));
  EXPECT_FALSE(chainJointPositions({"HeadYaw"}, {"HeadYaw"}, {NAN}));
}

using namespace hmcl::localization;
using mrpt::poses::CPose3D;

TEST(ParticleSet, WeightsEssResamplingAndEstimateAreTheSameOnOneAndTwoThreads) {
  // 50,000 particles: 7 chunks of kParticleChunk, so the two-thread sets really split the loops.
  const size_t n = 50000;
  ASSERT_GT(particleChunks(n), 2u);
  std::vector<Pose> poses(n);
  std::vector<double> ll(n);
  mrpt::random::CRandomGenerator gen(3);
  for (size_t i = 0; i < n; ++i) {
    poses[i].position = Eigen::Vector3d(gen.drawGaussian1D(0, 0.3), gen.drawGaussian1D(0, 0.3), 0.3);
    poses[i].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(gen.drawGaussian1D(0, 0.2), Eigen::Vector3d::UnitZ()));
    ll[i] = i % 977 == 0 ? -INFINITY : -50 * poses[i].position.head<2>().squaredNorm();
  }
  ParticleSet one, two;
  two.setThreads(2);
  ASSERT_EQ(two.threads(), 2);
  one.assign(poses), two.assign(poses);
  one.addLogLikelihoods(ll), two.addLogLikelihoods(ll);
  EXPECT_EQ(one.logWeightSum(), two.logWeightSum());
  for (size_t i = 0; i < n; i += 101) ASSERT_EQ(one.normalizedWeights()[i], two.normalizedWeights()[i]) << i;
  EXPECT_EQ(one.effectiveSampleSize(), two.effectiveSampleSize());
  const ClusteredEstimate e1 = estimateDominantCluster(one, ClusterParams{}, 1);
  const ClusteredEstimate e2 = estimateDominantCluster(two, ClusterParams{}, 2);
  EXPECT_EQ(e1.particles, e2.particles);
  EXPECT_EQ(e1.estimate.mean.x(), e2.estimate.mean.x());
  EXPECT_EQ(e1.estimate.covariance(5, 5), e2.estimate.covariance(5, 5));
  mrpt::random::CRandomGenerator r1(5), r2(5);
  one.resample(ResamplingScheme::LowVariance, r1), two.resample(ResamplingScheme::LowVariance, r2);
  for (size_t i = 0; i < n; i += 97) ASSERT_EQ(one.pose(i).position.x(), two.pose(i).position.x()) << i;
  // The weights are those of a plain serial normalisation (a -inf counts as the lowest finite
  // log-likelihood), to rounding.
  double lowest = INFINITY, highest = -INFINITY;
  for (double l : ll)
    if (std::isfinite(l)) lowest = std::min(lowest, l), highest = std::max(highest, l);
  double sum = 0;
  for (double l : ll) sum += std::exp((std::isfinite(l) ? l : lowest) - highest);
  ParticleSet fresh;
  fresh.setThreads(2);
  fresh.assign(poses);
  fresh.addLogLikelihoods(ll);
  for (size_t i = 0; i < n; i += 1013) {
    const double expected = std::exp((std::isfinite(ll[i]) ? ll[i] : lowest) - highest) / sum;
    ASSERT_NEAR(fresh.normalizedWeights()[i], expected, 1e-12 * expected) << i;
  }
}

TEST(ParticleSet, LogWeightSumNormalizesAndResamplingUsesOnlyTheGivenGenerator) {
  ParticleSet set;
  set.assign(std::vector<Pose>(4));
  set.addLogLikelihoods({std::log(0.1), std::log(0.2), std::log(0.3), std::log(0.4)});
  EXPECT_DOUBLE_EQ(set.logWeight(3), 0.0);  // shifted: the largest is 0
  for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(set.logWeight(i) - set.logWeightSum(), std::log(0.1 * (i + 1)), 1e-12);
  // Two sets resampled with equally seeded generators agree whatever else draws from MRPT's
  // process-wide generator in between.
  std::vector<Pose> poses(1000);
  std::vector<double> ll(1000);
  for (size_t i = 0; i < poses.size(); ++i) poses[i].position.x() = double(i), ll[i] = -0.01 * double(i);
  ParticleSet a, b;
  a.assign(poses), b.assign(poses);
  a.addLogLikelihoods(ll), b.addLogLikelihoods(ll);
  mrpt::random::CRandomGenerator ra(9), rb(9);
  a.resample(ResamplingScheme::Multinomial, ra);
  mrpt::random::getRandomGenerator().randomize(123);
  for (int k = 0; k < 100; ++k) mrpt::random::getRandomGenerator().drawUniform32bit();
  b.resample(ResamplingScheme::Multinomial, rb);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.pose(i).position.x(), b.pose(i).position.x()) << i;
}

TEST(PoseEstimate, ConvertsToMrptParticlesAndGaussian) {
  ParticleSet set;
  std::vector<Pose> poses;
  std::vector<double> ll;
  mrpt::random::CRandomGenerator rng(4);
  for (int i = 0; i < 2000; ++i) {
    poses.push_back(Pose::fromCPose3D(CPose3D(1 + 0.1 * rng.drawGaussian1D_normalized(), 2 + 0.05 * rng.drawGaussian1D_normalized(),
                                              0.3, 0.7 + 0.05 * rng.drawGaussian1D_normalized(),
                                              0.02 * rng.drawGaussian1D_normalized(), 0.01 * rng.drawGaussian1D_normalized())));
    ll.push_back(-0.5 * std::pow(0.001 * i, 2));
  }
  set.assign(poses);
  set.addLogLikelihoods(ll);
  const PoseEstimate e = estimatePose(set);
  const mrpt::poses::CPose3DPDFParticles pdf = toMrptParticles(set);
  ASSERT_EQ(pdf.size(), set.size());
  double sum = 0;
  for (const auto& p : pdf.m_particles) sum += std::exp(p.log_w);
  EXPECT_NEAR(sum, 1.0, 1e-12);  // normalized log weights
  const auto [mrpt_cov, mrpt_mean] = pdf.getCovarianceAndMean();
  EXPECT_NEAR(mrpt_mean.x(), e.mean.x(), 1e-9);
  EXPECT_NEAR(mrpt_mean.y(), e.mean.y(), 1e-9);
  EXPECT_NEAR(mrpt_mean.yaw(), e.mean.yaw(), 1e-3);  // MRPT averages angles, we rotations
  const mrpt::poses::CPose3DPDFGaussian g = e.toMrptGaussian();
  EXPECT_NEAR(g.mean.x(), e.mean.x(), 1e-12);
  // MRPT's order is x, y, z, yaw, pitch, roll: its yaw variance is ours about z, and it agrees
  // with MRPT's own covariance of the particles.
  EXPECT_NEAR(g.cov(0, 0), e.covariance(0, 0), 1e-12);
  EXPECT_NEAR(g.cov(3, 3), mrpt_cov(3, 3), 0.02 * mrpt_cov(3, 3));
  EXPECT_NEAR(g.cov(4, 4), mrpt_cov(4, 4), 0.05 * mrpt_cov(4, 4));
  EXPECT_NEAR(g.cov(5, 5), mrpt_cov(5, 5), 0.05 * mrpt_cov(5, 5));
  {  // weighted covariance of x and yaw by hand
    const std::vector<double> w = set.normalizedWeights();
    double mx = 0, myaw = 0, cxy = 0, cyy = 0;
    for (size_t i = 0; i < w.size(); ++i) mx += w[i] * set.pose(i).position.x(), myaw += w[i] * set.pose(i).yaw();
    for (size_t i = 0; i < w.size(); ++i) {
      cxy += w[i] * (set.pose(i).position.x() - mx) * (set.pose(i).yaw() - myaw);
      cyy += w[i] * (set.pose(i).yaw() - myaw) * (set.pose(i).yaw() - myaw);
    }
    // The x-yaw cross term against the weighted covariance computed here (MRPT's
    // getCovarianceAndMean gives a different cross term, -2.2e-5 against 1.94e-4 by hand).
    EXPECT_NEAR(g.cov(0, 3), cxy, 1e-3 * std::sqrt(mrpt_cov(0, 0) * mrpt_cov(3, 3)));
    EXPECT_NEAR(g.cov(3, 3), cyy, 1e-3 * cyy);
  }
}

TEST(Policies, UpdateTriggersAndResampleWhen) {
  UpdatePolicy u;  // defaults: 5 cm, 0.1 rad, 2 s, every_n off
  EXPECT_FALSE(u.due(CPose3D(0.04, 0, 0, 0.05, 0, 0), 1.0, 7));
  EXPECT_TRUE(u.due(CPose3D(0.03, 0.04, 0, 0, 0, 0), 1.0, 1));  // 5 cm
  EXPECT_TRUE(u.due(CPose3D(0, 0, 0, -0.1, 0, 0), 1.0, 1));
  EXPECT_TRUE(u.due(CPose3D(), 2.0, 1));
  u = UpdatePolicy::fromConfig(hmcl::Config::fromString("{min_distance: -1, min_rotation: -1, max_interval: -1, every_n: 3}"));
  EXPECT_FALSE(u.due(CPose3D(10, 0, 0, 3, 0, 0), 100.0, 2));  // motion and time triggers off
  EXPECT_TRUE(u.due(CPose3D(), 0.0, 3));
  // Which updates correct: with no motion trigger every one; by default only after 5 cm or 0.1 rad.
  EXPECT_TRUE(u.movedEnough(CPose3D()));
  EXPECT_FALSE(UpdatePolicy{}.movedEnough(CPose3D(0.04, 0, 0, 0.05, 0, 0)));
  EXPECT_TRUE(UpdatePolicy{}.movedEnough(CPose3D(0.05, 0, 0, 0, 0, 0)));
  ResamplePolicy r;
  EXPECT_TRUE(r.due(249.0, 500, 1));
  EXPECT_FALSE(r.due(250.0, 500, 1));
  r = ResamplePolicy::fromConfig(hmcl::Config::fromString("{when: every_n, every_n: 4, scheme: multinomial}"));
  EXPECT_EQ(r.scheme, ResamplingScheme::Multinomial);
  EXPECT_FALSE(r.due(1.0, 500, 3));
  EXPECT_TRUE(r.due(500.0, 500, 4));
  r = ResamplePolicy::fromConfig(hmcl::Config::fromString("{when: always}"));
  EXPECT_TRUE(r.due(500.0, 500, 1));
  EXPECT_THROW(ResamplePolicy::fromConfig(hmcl::Config::fromString("{when: sometimes}")), hmcl::ConfigError);
}

TEST(Kld, BoundFormulaExactValues) {
  EXPECT_NEAR(standardNormalQuantile(0.99), 2.3263478740408408, 1e-12);
  EXPECT_EQ(kldBound(1, 0.05, 0.01), 0.0);
  EXPECT_NEAR(kldBound(2, 0.05, 0.01), 65.85773096926759, 1e-9);
  EXPECT_NEAR(kldBound(10, 0.05, 0.01), 216.96605313273434, 1e-9);
  EXPECT_NEAR(kldBound(50, 0.05, 0.01), 749.3758749425826, 1e-9);
}

// `bins` equally weighted groups of particles, each group in its own (x, y, yaw, z) bin.
ParticleSet groups(int bins, int per_bin, bool stack_in_z = false) {
  std::vector<Pose> poses;
  for (int b = 0; b < bins; ++b)
    for (int k = 0; k < per_bin; ++k) {
      Pose p;
      p.position = stack_in_z ? Eigen::Vector3d(0.05, 0.05, 0.3 + 1.0 * b) : Eigen::Vector3d(0.05 + 0.1 * b, 0.05, 0.3);
      poses.push_back(p);
    }
  ParticleSet set;
  set.assign(poses);
  return set;
}

TEST(Kld, ParticleCountFollowsTheBoundForTheOccupiedBins) {
  KldParams p;
  p.enabled = true, p.min_particles = 10, p.max_particles = 100000;  // epsilon 0.05, delta 0.01, bins 0.1 m
  mrpt::random::CRandomGenerator rng(1);
  for (const auto& [bins, expected] : std::vector<std::pair<int, size_t>>{{1, 10}, {2, 66}, {10, 217}, {50, 750}}) {
    ParticleSet set = groups(bins, 200);
    EXPECT_EQ(kldResample(set, p, rng), size_t(bins));
    EXPECT_EQ(set.size(), expected) << bins << " bins";
    EXPECT_NEAR(set.effectiveSampleSize(), double(expected), 1e-6);  // equal weights afterwards
  }
  // Levels of a multi-level map are bins of their own (bin_z 0.5 m): two levels, same x, y, yaw.
  ParticleSet levels = groups(2, 200, /*stack_in_z=*/true);
  EXPECT_EQ(kldResample(levels, p, rng), 2u);
  EXPECT_EQ(levels.size(), 66u);
  // min and max bound the count.
  p.max_particles = 100;
  ParticleSet many = groups(50, 20);
  kldResample(many, p, rng);
  EXPECT_EQ(many.size(), 100u);
  p.min_particles = 80, p.max_particles = 1000;
  ParticleSet two = groups(2, 100);
  kldResample(two, p, rng);
  EXPECT_EQ(two.size(), 80u);  // the bound (66) is below min_particles
}

}  // namespace
