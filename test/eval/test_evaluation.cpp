// The evaluation core on hand-made trajectories whose errors are known in closed form.
#include "hmcl/eval/evaluation.hpp"

#include "hmcl/geometry/geometry.hpp"
#include "hmcl/eval/plots.hpp"
#include "hmcl/eval/report.hpp"
#include "hmcl/eval/trajectory.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace {

using hmcl::eval::StampedPose;
using hmcl::eval::Trajectory;

constexpr int64_t kStart = 1700000000000000;  // a realistic epoch utime [us]

Eigen::Quaterniond fromRpy(double roll, double pitch, double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
}

StampedPose pose(int64_t utime, double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  StampedPose p;
  p.utime = utime;
  p.position = Eigen::Vector3d(x, y, z);
  p.orientation = fromRpy(roll, pitch, yaw);
  return p;
}

TEST(WrapAngle, MapsIntoHalfOpenIntervalMinusPiToPi) {
  EXPECT_DOUBLE_EQ(hmcl::eval::wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(hmcl::eval::wrapAngle(-M_PI), M_PI);
  EXPECT_DOUBLE_EQ(hmcl::eval::wrapAngle(1.5 * M_PI), -0.5 * M_PI);
  EXPECT_DOUBLE_EQ(hmcl::eval::wrapAngle(-1.5 * M_PI), 0.5 * M_PI);
  EXPECT_NEAR(hmcl::eval::wrapAngle(0.1 + 4 * M_PI), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(hmcl::eval::wrapAngle(-0.3), -0.3);
}

TEST(RollPitchYaw, InvertsTheZyxComposition) {
  const Eigen::Vector3d rpy = hmcl::geometry::rollPitchYaw(fromRpy(0.1, -0.2, 2.5).toRotationMatrix());
  EXPECT_NEAR(rpy[0], 0.1, 1e-12);
  EXPECT_NEAR(rpy[1], -0.2, 1e-12);
  EXPECT_NEAR(rpy[2], 2.5, 1e-12);
}

TEST(Trajectory, SortsByTimeAndKeepsTheLastPoseOfEqualTimes) {
  const Trajectory t({pose(30, 3, 0, 0), pose(10, 1, 0, 0), pose(30, 4, 0, 0), pose(20, 2, 0, 0)});
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.duplicatesDropped(), 1u);
  EXPECT_EQ(t[0].utime, 10);
  EXPECT_EQ(t[1].utime, 20);
  EXPECT_EQ(t[2].utime, 30);
  EXPECT_EQ(t[2].position.x(), 4.0);
}

TEST(Trajectory, RejectsNonFinitePoses) {
  StampedPose bad = pose(1, NAN, 0, 0);
  EXPECT_THROW(Trajectory({bad}), hmcl::eval::EvalError);
  StampedPose zero_q = pose(1, 0, 0, 0);
  zero_q.orientation.coeffs().setZero();
  EXPECT_THROW(Trajectory({zero_q}), hmcl::eval::EvalError);
}

TEST(Trajectory, InterpolatesPositionLinearlyAndRotationBySlerp) {
  const Trajectory t({pose(kStart, 0, 0, 0, 0, 0, 0), pose(kStart + 1000000, 2, 4, 6, 0, 0, M_PI / 2)});
  const auto p = t.interpolate(kStart + 250000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->utime, kStart + 250000);
  EXPECT_NEAR(p->position.x(), 0.5, 1e-12);
  EXPECT_NEAR(p->position.y(), 1.0, 1e-12);
  EXPECT_NEAR(p->position.z(), 1.5, 1e-12);
  EXPECT_NEAR(hmcl::geometry::rollPitchYaw(p->orientation.toRotationMatrix())[2], M_PI / 8, 1e-12);
  // On a sample: that sample.
  EXPECT_NEAR(t.interpolate(kStart + 1000000)->position.z(), 6.0, 0);
  // Outside the span, or across a gap longer than allowed: nothing.
  EXPECT_FALSE(t.interpolate(kStart - 1).has_value());
  EXPECT_FALSE(t.interpolate(kStart + 1000001).has_value());
  EXPECT_FALSE(t.interpolate(kStart + 500000, 999999).has_value());
  EXPECT_TRUE(t.interpolate(kStart + 500000, 1000000).has_value());
}

TEST(PoseError, IsEstimateMinusTruthPerQuantity) {
  const StampedPose truth = pose(0, 1.0, 2.0, 0.3, 0.01, 0.02, 0.5);
  const StampedPose est = pose(0, 1.3, 2.4, 0.1, 0.03, -0.01, 0.6);
  const hmcl::eval::PoseError e = hmcl::eval::poseError(est, truth);
  EXPECT_NEAR(e.xy, 0.5, 1e-12);
  EXPECT_NEAR(e.z, -0.2, 1e-12);
  EXPECT_NEAR(e.roll, 0.02, 1e-12);
  EXPECT_NEAR(e.pitch, -0.03, 1e-12);
  EXPECT_NEAR(e.yaw, 0.1, 1e-12);
  // The relative rotation's angle, not the sum of the Euler differences.
  const double expected_angle = Eigen::AngleAxisd(truth.orientation.conjugate() * est.orientation).angle();
  EXPECT_NEAR(e.angle, expected_angle, 1e-12);
  EXPECT_GT(e.angle, 0.1);
}

TEST(PoseError, WrapsYawAcrossPlusMinusPi) {
  const double deg = M_PI / 180;
  const hmcl::eval::PoseError e =
      hmcl::eval::poseError(pose(0, 0, 0, 0, 0, 0, -179 * deg), pose(0, 0, 0, 0, 0, 0, 179 * deg));
  EXPECT_NEAR(e.yaw, 2 * deg, 1e-12);
  EXPECT_NEAR(e.angle, 2 * deg, 1e-12);
  EXPECT_EQ(e.xy, 0.0);
}

TEST(ComputeStats, MeanStdRmseMaxOfAbsoluteValues) {
  const hmcl::eval::ErrorStats s = hmcl::eval::computeStats(std::vector<double>{3, -4, 0, 1});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.stddev, std::sqrt(2.5));  // population std of {3, 4, 0, 1}
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(6.5));
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  const hmcl::eval::ErrorStats none = hmcl::eval::computeStats(std::vector<double>{});
  EXPECT_EQ(none.count, 0u);
  EXPECT_TRUE(std::isnan(none.mean));
}

// Ground truth: 10 s straight along x at 0.5 m/s, 100 Hz. Estimates at 10 Hz, 0.3 m off in y for
// the first 2 s and 0.05 m after, 1 cm high. Odometry: in a frame rotated 30° and shifted, and
// over-reading x by 10 %.
class StraightWalk : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<StampedPose> truth, estimates, odometry;
    for (int i = 0; i <= 1000; ++i) truth.push_back(pose(kStart + i * 10000, 0.005 * i, 0, 0.3));
    estimates.push_back(pose(kStart - 500000, 0, 0, 0.3));  // before the ground truth: unmatched
    for (int i = 0; i < 100; ++i) {
      const double y = i < 20 ? 0.3 : 0.05;
      estimates.push_back(pose(kStart + i * 100000, 0.05 * i, y, 0.31, 0, 0, 0));
    }
    estimates.push_back(pose(kStart + 10500000, 5.25, 0, 0.3));  // after: unmatched
    Eigen::Isometry3d odom_from_map = Eigen::Isometry3d::Identity();
    odom_from_map.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    odom_from_map.translation() = Eigen::Vector3d(1, 2, -0.1);
    for (int i = 0; i <= 1000; ++i) {
      const StampedPose in_map = pose(kStart + i * 10000, 0.0055 * i, 0, 0.3);
      odometry.push_back(StampedPose::fromIsometry(in_map.utime, odom_from_map * in_map.isometry()));
    }
    odom_from_map_ = odom_from_map;
    result_ = hmcl::eval::evaluate(Trajectory(estimates), Trajectory(truth), Trajectory(odometry), params_);
  }
  hmcl::eval::EvaluationParams params_;
  Eigen::Isometry3d odom_from_map_;
  hmcl::eval::EvaluationResult result_;
};

TEST_F(StraightWalk, EstimateErrorsHaveTheConstructedStatistics) {
  const auto& r = result_;
  EXPECT_EQ(r.estimates_total, 102u);
  EXPECT_EQ(r.estimates_unmatched, 2u);
  ASSERT_EQ(r.rows.size(), 100u);
  EXPECT_NEAR(r.duration_s, 9.9, 1e-12);
  EXPECT_NEAR(r.distance_m, 4.95, 1e-9);
  // xy: 20 × 0.3 and 80 × 0.05 -> mean 0.1, RMSE sqrt(0.02), std sqrt(0.02 - 0.01) = 0.1.
  EXPECT_NEAR(r.estimate.xy.mean, 0.1, 1e-12);
  EXPECT_NEAR(r.estimate.xy.rmse, std::sqrt(0.02), 1e-12);
  EXPECT_NEAR(r.estimate.xy.stddev, 0.1, 1e-12);
  EXPECT_NEAR(r.estimate.xy.max, 0.3, 1e-12);
  EXPECT_NEAR(r.estimate.z.mean, 0.01, 1e-12);
  EXPECT_NEAR(r.estimate.z.stddev, 0.0, 1e-9);
  EXPECT_NEAR(r.estimate.yaw.max, 0.0, 1e-12);
  EXPECT_NEAR(r.rows[5].error.xy, 0.3, 1e-12);
  EXPECT_NEAR(r.rows[5].time_s, 0.5, 1e-12);
  EXPECT_NEAR(r.rows[5].distance_m, 0.25, 1e-12);
}

TEST_F(StraightWalk, ConvergesWhenTheErrorStaysBelowTheThreshold) {
  const auto& c = result_.convergence;
  ASSERT_TRUE(c.converged);
  EXPECT_EQ(c.row, 20u);
  EXPECT_EQ(c.utime, kStart + 2000000);
  EXPECT_NEAR(c.time_s, 2.0, 1e-12);
  EXPECT_NEAR(c.distance_m, 1.0, 1e-9);
  EXPECT_EQ(result_.after_convergence.xy.count, 80u);
  EXPECT_NEAR(result_.after_convergence.xy.mean, 0.05, 1e-12);
  EXPECT_NEAR(result_.after_convergence.xy.max, 0.05, 1e-12);
}

TEST_F(StraightWalk, NeverConvergesWhenTheLastErrorIsAboveTheThreshold) {
  params_.convergence_xy = 0.04;
  SetUp();
  EXPECT_FALSE(result_.convergence.converged);
  EXPECT_EQ(result_.after_convergence.xy.count, 0u);
}

TEST_F(StraightWalk, OdometryIsAlignedAtTheStartAndItsDriftMeasured) {
  const auto& r = result_;
  ASSERT_TRUE(r.has_odometry);
  EXPECT_EQ(r.alignment_utime, kStart);
  EXPECT_TRUE(r.map_from_odom.isApprox(odom_from_map_.inverse(), 1e-12));
  // Odometry xy error = 0.1 · 0.5 m/s · t at t = 0, 0.1, ..., 9.9 s.
  EXPECT_EQ(r.odometry.xy.count, 100u);
  EXPECT_NEAR(r.odometry.xy.mean, 0.05 * 4.95, 1e-9);
  EXPECT_NEAR(r.odometry.xy.max, 0.495, 1e-9);
  EXPECT_NEAR(r.odometry.z.max, 0.0, 1e-9);
  EXPECT_NEAR(r.odometry.yaw.max, 0.0, 1e-9);
  ASSERT_TRUE(r.rows[40].odometry_error.has_value());
  EXPECT_NEAR(r.rows[40].odometry_error->xy, 0.2, 1e-9);
  EXPECT_NEAR(r.rows[40].odometry->position.x(), 2.2, 1e-9);
  EXPECT_NEAR(r.rows[40].odometry->position.y(), 0.0, 1e-9);
}

TEST(Evaluate, FailsWhenNoEstimateOverlapsTheGroundTruth) {
  const Trajectory truth({pose(kStart, 0, 0, 0), pose(kStart + 1000000, 1, 0, 0)});
  const Trajectory late({pose(kStart + 2000000, 0, 0, 0)});
  try {
    hmcl::eval::evaluate(late, truth, Trajectory());
    FAIL() << "expected EvalError";
  } catch (const hmcl::eval::EvalError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("none of the 1 estimates"));
  }
}

TEST(AlignOdometry, UsesTheGroundTruthStartWhenOdometryStartsEarlier) {
  const Trajectory truth({pose(kStart + 500000, 10, 0, 0), pose(kStart + 1500000, 11, 0, 0)});
  const Trajectory odo({pose(kStart, 0, 0, 0), pose(kStart + 2000000, 2, 0, 0)});
  const auto a = hmcl::eval::alignOdometry(odo, truth, 10000000);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->first, kStart + 500000);
  // GT(t0) at x = 10, odometry(t0) at x = 0.5 -> shift 9.5.
  EXPECT_NEAR(a->second.translation().x(), 9.5, 1e-12);
  EXPECT_FALSE(hmcl::eval::alignOdometry(odo, truth, 100).has_value());  // odometry never interpolates
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("hmcl_eval_test_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

using Tum = TempDir;

TEST_F(Tum, WritesTheStandardLayout) {
  StampedPose p = pose(1700000000123456, 1, 2, 3);
  p.orientation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);  // w x y z
  hmcl::eval::writeTum((dir_ / "t.tum").string(), Trajectory({p}), {"hello"});
  std::ifstream in(dir_ / "t.tum");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_EQ(header, "# hello");
  EXPECT_EQ(line,
            "1700000000.123456 1.000000000 2.000000000 3.000000000 0.500000000 -0.500000000 0.500000000 0.500000000");
}

TEST_F(Tum, RoundTripsTimesExactlyAndPosesToNanometres) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-50, 50);
  std::vector<StampedPose> poses;
  int64_t t = 1700000000000000;
  for (int i = 0; i < 200; ++i) {
    t += 1 + static_cast<int64_t>(rng() % 20000);
    StampedPose p = pose(t, u(rng), u(rng), u(rng));
    p.orientation = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng))).normalized();
    poses.push_back(p);
  }
  poses.push_back(pose(-1500000, 1, 1, 1));  // negative times survive too
  const Trajectory original(poses);
  const std::string path = (dir_ / "round.tum").string();
  hmcl::eval::writeTum(path, original, {"a comment"});
  const Trajectory back = hmcl::eval::readTum(path);
  ASSERT_EQ(back.size(), original.size());
  for (size_t i = 0; i < original.size(); ++i) {
    EXPECT_EQ(back[i].utime, original[i].utime);
    EXPECT_LT((back[i].position - original[i].position).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((back[i].orientation.coeffs() - original[i].orientation.coeffs()).cwiseAbs().maxCoeff(), 2e-9);
  }
}

TEST_F(Tum, MalformedLinesNameFileAndLine) {
  const std::string path = (dir_ / "bad.tum").string();
  std::ofstream(path) << "# comment\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n";
  try {
    hmcl::eval::readTum(path);
    FAIL() << "expected EvalError";
  } catch (const hmcl::eval::EvalError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path + ":3:"));
  }
  EXPECT_THROW(hmcl::eval::readTum((dir_ / "missing.tum").string()), hmcl::eval::EvalError);
}

TEST(FloorPlan, ProjectsOccupiedCellsWithinTheHeightBandOnce) {
  const std::vector<Eigen::Vector3f> occupied = {{0.05f, 0.05f, 0.05f},  // below the band
                                                 {0.05f, 0.05f, 0.5f},
                                                 {0.05f, 0.05f, 1.5f},  // same column
                                                 {-0.15f, 0.25f, 1.0f},
                                                 {1.0f, 1.0f, 2.5f}};  // above
  const hmcl::eval::FloorPlan plan = hmcl::eval::floorPlan(occupied, 0.1, 0.1, 2.0);
  ASSERT_EQ(plan.cells.size(), 2u);
  EXPECT_NEAR(plan.cells[0].x(), -0.15, 1e-9);
  EXPECT_NEAR(plan.cells[0].y(), 0.25, 1e-9);
  EXPECT_NEAR(plan.cells[1].x(), 0.05, 1e-9);
  EXPECT_NEAR(plan.cells[1].y(), 0.05, 1e-9);
  ASSERT_EQ(plan.tops.size(), 2u);
  EXPECT_NEAR(plan.tops[0], 1.0, 1e-6);
  EXPECT_NEAR(plan.tops[1], 1.5, 1e-6);  // the column's highest cell within the band
}

TEST(PickSnapshots, SpreadsEvenlyIncludingFirstAndLast) {
  EXPECT_EQ(hmcl::eval::pickSnapshots(10, 4), (std::vector<size_t>{0, 3, 6, 9}));
  EXPECT_EQ(hmcl::eval::pickSnapshots(2, 4), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(hmcl::eval::pickSnapshots(5, 1), (std::vector<size_t>{0}));
  EXPECT_TRUE(hmcl::eval::pickSnapshots(0, 4).empty());
}

using Report = TempDir;

TEST_F(Report, CsvHasOneRowPerMatchedEstimateWithTheErrors) {
  const Trajectory truth({pose(kStart, 0, 0, 0), pose(kStart + 1000000, 1, 0, 0)});
  const Trajectory est({pose(kStart, 0.3, 0.4, 0.1, 0, 0, 0.2), pose(kStart + 500000, 0.5, 0, 0)});
  hmcl::eval::EvaluationParams params;
  params.max_gap_us = 1000000;
  const auto result = hmcl::eval::evaluate(est, truth, Trajectory(), params);
  const std::string path = (dir_ / "errors.csv").string();
  hmcl::eval::writeErrorsCsv(path, result);
  std::ifstream in(path);
  std::string header, row0, row1, extra;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_THAT(header, ::testing::StartsWith("utime,time_s,distance_m,est_x"));
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 36);
  EXPECT_THAT(header, ::testing::EndsWith(",odo_err_angle,mode,xy_mahalanobis2,yaw_sigmas,nees"));
  EXPECT_THAT(row0, ::testing::StartsWith("1700000000000000,0,0,0.3,0.4,0.1,0,0,0.2,0,0,0,0,0,0,0.5,0.1,0,0,0.2,0.2,"));
  EXPECT_THAT(row1, ::testing::StartsWith("1700000000500000,0.5,0.5,0.5,0,0,"));
  // No odometry, no filter mode, no covariance.
  EXPECT_THAT(row1, ::testing::EndsWith(",,,,,,,,,,,,,,,,"));
  EXPECT_EQ(std::count(row1.begin(), row1.end(), ','), 36);
}

}  // namespace

// Consistency and tracking figures on five estimates whose Mahalanobis distances are known in
// closed form (truth at the origin, yaw 0, throughout).
TEST(Consistency, FractionsInsideThe95PercentRegionsAndNeesMatchClosedForm) {
  std::vector<StampedPose> truth;
  for (int k = 0; k <= 4; ++k) truth.push_back(pose(kStart + k * 1000000, 0, 0, 0));
  const Trajectory estimate({pose(kStart, 1, 0, 0), pose(kStart + 1000000, 0, 6, 0, 0, 0, 0.1),
                             pose(kStart + 2000000, 0, 0, 0, 0, 0, 0.25), pose(kStart + 3000000, 0.1, 0, 0),
                             pose(kStart + 4000000, 1, 1, 0)});
  hmcl::eval::EvaluationParams params;
  params.tracking_xy = 0.3;
  hmcl::eval::EvaluationResult r = hmcl::eval::evaluate(estimate, Trajectory(truth), Trajectory(), params);

  hmcl::eval::Covariance6 diag = hmcl::eval::Covariance6::Identity() * 1e-4;
  diag(0, 0) = 1, diag(1, 1) = 4, diag(5, 5) = 0.01;  // sigma x 1 m, y 2 m, yaw 0.1 rad
  hmcl::eval::Covariance6 correlated = diag;
  correlated(0, 0) = 2, correlated(1, 1) = 2, correlated(0, 1) = correlated(1, 0) = 1;
  hmcl::eval::EstimateAnnotations a;
  a.covariance[kStart] = diag;                                     // e = (1, 0, 0): d2 1, NEES 1
  a.covariance[kStart + 1000000] = diag;                           // e = (0, 6, 0.1): d2 9, 1 sigma, NEES 10
  a.covariance[kStart + 2000000] = diag;                           // e = (0, 0, 0.25): 2.5 sigma, NEES 6.25
  a.covariance[kStart + 3000000] = hmcl::eval::Covariance6::Zero();  // a collapsed cloud: degenerate
  a.covariance[kStart + 4000000] = correlated;                     // e = (1, 1, 0): d2 = NEES = 2/3
  a.mode[kStart] = "TRACKING";
  a.mode[kStart + 1500000] = "LOST";  // holds for the estimates at 2, 3 and 4 s
  hmcl::eval::annotate(r, a);

  const hmcl::eval::Consistency& c = r.consistency;
  EXPECT_EQ(c.count, 5u);
  EXPECT_EQ(c.degenerate, 1u);
  EXPECT_DOUBLE_EQ(c.in_xy95, 3.0 / 5);   // estimates 1, 3, 5
  EXPECT_DOUBLE_EQ(c.in_yaw95, 3.0 / 5);  // estimates 1, 2, 5
  EXPECT_NEAR(c.mean_nees, (1 + 10 + 6.25 + 2.0 / 3) / 4, 1e-12);
  EXPECT_NEAR(c.median_nees, (1 + 6.25) / 2, 1e-12);
  ASSERT_TRUE(r.rows[1].consistency);
  EXPECT_NEAR(r.rows[1].consistency->xy_mahalanobis2, 9, 1e-12);
  EXPECT_NEAR(r.rows[1].consistency->yaw_sigmas, 1, 1e-12);
  EXPECT_NEAR(r.rows[4].consistency->xy_mahalanobis2, 2.0 / 3, 1e-12);
  EXPECT_TRUE(r.rows[3].consistency->degenerate);

  const hmcl::eval::TrackingFigures& t = r.tracking;
  EXPECT_DOUBLE_EQ(t.within_fraction, 2.0 / 5);  // xy errors 1, 6, 0, 0.1, 1.414
  EXPECT_NEAR(t.median_xy, 1, 1e-12);
  EXPECT_EQ(t.with_mode, 5u);
  EXPECT_EQ(t.lost_while_within, 2u);  // at 2 s (0 m) and 3 s (0.1 m)
  EXPECT_EQ(r.rows[1].mode, "TRACKING");
  EXPECT_EQ(r.rows[2].mode, "LOST");
}

TEST(Consistency, EstimatesBeforeTheFirstModeOrWithoutCovarianceAreNotCounted) {
  const Trajectory truth({pose(kStart, 0, 0, 0), pose(kStart + 500000, 0, 0, 0), pose(kStart + 1000000, 0, 0, 0)});
  const Trajectory estimate({pose(kStart, 0.5, 0, 0), pose(kStart + 1000000, 0.2, 0, 0)});
  hmcl::eval::EvaluationResult r = hmcl::eval::evaluate(estimate, truth, Trajectory());
  hmcl::eval::EstimateAnnotations a;
  a.mode[kStart + 500000] = "LOST";
  hmcl::eval::annotate(r, a);
  EXPECT_EQ(r.consistency.count, 0u);
  EXPECT_TRUE(std::isnan(r.consistency.in_xy95));
  EXPECT_EQ(r.tracking.with_mode, 1u);
  EXPECT_EQ(r.tracking.lost_while_within, 1u);
  EXPECT_DOUBLE_EQ(r.tracking.within_fraction, 0.5);
  EXPECT_NEAR(r.tracking.median_xy, 0.35, 1e-12);
}

TEST(Consistency, TheTruthsOwnErrorWidensTheCovariance) {
  // An estimate 0.1 m and 0.01 rad off with a reported sigma of 0.02 m and 0.002 rad is far outside
  // (d2 = 25, 5 sigma); a reference good to 0.1 m / 0.01 rad (sigma) puts it inside: S + 0.1^2.
  const Trajectory truth({pose(kStart, 0, 0, 0), pose(kStart + 1000000, 0, 0, 0)});
  const Trajectory estimate({pose(kStart, 0.1, 0, 0, 0, 0, 0.01)});
  hmcl::eval::EvaluationResult r = hmcl::eval::evaluate(estimate, truth, Trajectory());
  hmcl::eval::Covariance6 reported = hmcl::eval::Covariance6::Identity() * 4e-4;
  reported(5, 5) = 4e-6;
  hmcl::eval::EstimateAnnotations a;
  a.covariance[kStart] = reported;
  hmcl::eval::annotate(r, a);
  ASSERT_TRUE(r.rows[0].consistency);
  EXPECT_NEAR(r.rows[0].consistency->xy_mahalanobis2, 25, 1e-9);
  EXPECT_NEAR(r.rows[0].consistency->yaw_sigmas, 5, 1e-9);
  EXPECT_DOUBLE_EQ(r.consistency.in_xy95, 0);

  a.truth_sigma_xy = 0.1, a.truth_sigma_yaw = 0.01;
  hmcl::eval::annotate(r, a);
  EXPECT_NEAR(r.rows[0].consistency->xy_mahalanobis2, 0.01 / (4e-4 + 0.01), 1e-9);
  EXPECT_NEAR(r.rows[0].consistency->yaw_sigmas, 0.01 / std::sqrt(4e-6 + 1e-4), 1e-9);
  EXPECT_DOUBLE_EQ(r.consistency.in_xy95, 1);
  EXPECT_DOUBLE_EQ(r.consistency.in_yaw95, 1);
  EXPECT_DOUBLE_EQ(r.consistency.truth_sigma_xy, 0.1);
}
