// Drift and noise calibration on synthetic increments with a known M and noise.
#include "hmcl/calibration/drift_calibration.hpp"
#include "hmcl/calibration/evaluation.hpp"
#include "hmcl/calibration/increments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

namespace hmcl::calibration {
namespace {

const Eigen::Matrix3d kTrueM = (Eigen::Matrix3d() << 0.92, 0.01, 0.0, 0.02, 0.95, 0.004, 0.05236, 0.0, 0.95).finished();
const Eigen::Matrix3d kTrueA = (Eigen::Matrix3d() << 0.05, 0.02, 0.03, 0.03, 0.06, 0.02, 0.1, 0.05, 0.08).finished();
constexpr double kZNoise = 0.03, kRollNoise = 0.02, kPitchNoise = 0.04;

struct Generator {
  std::mt19937 rng{42};
  std::normal_distribution<double> gauss{0.0, 1.0};
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

  // Odometry u' and truth = M u' + N(0, diag((A |M u'|)²)), z/roll/pitch noise per metre.
  Increment make(const Eigen::Vector3d& u, const Eigen::Matrix3d& m = kTrueM, const Eigen::Matrix3d& a = kTrueA) {
    const Eigen::Vector3d c = m * u;
    const Eigen::Vector3d sigma = a * c.cwiseAbs();
    const Eigen::Vector3d t = c + sigma.cwiseProduct(Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
    const double d = std::hypot(c.x(), c.y());
    Increment inc;
    inc.odometry = mrpt::poses::CPose3D(u.x(), u.y(), 0.0, u.z(), 0.0, 0.0);
    inc.truth = mrpt::poses::CPose3D(t.x(), t.y(), kZNoise * d * gauss(rng), t.z(), kPitchNoise * d * gauss(rng),
                                     kRollNoise * d * gauss(rng));
    return inc;
  }
  // Walking: forward, sideways and turning mixed, increments of a few centimetres.
  std::vector<Increment> walking(int n) {
    std::vector<Increment> v;
    for (int k = 0; k < n; ++k) v.push_back(make({uniform(-0.02, 0.07), uniform(-0.04, 0.04), uniform(-0.12, 0.12)}));
    return v;
  }
};

TEST(DriftCalibration, RecoversKnownDriftMatrixWithinOnePercentAndNoiseWithinTenPercent) {
  Generator gen;
  const auto increments = gen.walking(10000);
  const CalibrationResult r = calibrate(increments, FitParams{});
  EXPECT_TRUE(r.identifiability.all());
  EXPECT_TRUE(r.converged) << r.ceres_summary;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.drift_matrix(i, j), kTrueM(i, j), 0.01 * std::max(std::abs(kTrueM(i, j)), 1.0))
          << "M(" << i << "," << j << ")";
      EXPECT_NEAR(r.noise_matrix(i, j), kTrueA(i, j), 0.1 * kTrueA(i, j)) << "A(" << i << "," << j << ")";
    }
  EXPECT_NEAR(r.z_noise_per_m, kZNoise, 0.1 * kZNoise);
  EXPECT_NEAR(r.roll_noise_per_m, kRollNoise, 0.1 * kRollNoise);
  EXPECT_NEAR(r.pitch_noise_per_m, kPitchNoise, 0.1 * kPitchNoise);
  // The parameter uncertainty is consistent with the actual error.
  ASSERT_TRUE(r.covariance_ok);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_GT(r.drift_stddev(i, j), 0.0);
      EXPECT_LT(std::abs(r.drift_matrix(i, j) - kTrueM(i, j)), 5.0 * r.drift_stddev(i, j)) << i << "," << j;
    }
}

TEST(DriftCalibration, RobustLossesResistGrossOutliers) {
  Generator gen;
  auto increments = gen.walking(4000);
  for (size_t k = 0; k < increments.size(); k += 25) {  // 4 %: the truth is 5 cm and 0.2 rad off
    const auto& t = increments[k].truth;
    increments[k].truth = mrpt::poses::CPose3D(t.x() + 0.05, t.y() - 0.05, t.z(), t.yaw() + 0.2, t.pitch(), t.roll());
  }
  const CalibrationResult robust = calibrate(increments, FitParams{});
  FitParams huber_params;
  huber_params.loss = RobustLoss::Huber;
  const CalibrationResult huber = calibrate(increments, huber_params);
  FitParams plain_params;
  plain_params.loss = RobustLoss::None;
  const CalibrationResult plain = calibrate(increments, plain_params);
  const double robust_error = (robust.drift_matrix - kTrueM).cwiseAbs().maxCoeff();
  const double plain_error = (plain.drift_matrix - kTrueM).cwiseAbs().maxCoeff();
  const double huber_error = (huber.drift_matrix - kTrueM).cwiseAbs().maxCoeff();
  std::cout << "max |M - M_true| with 4 % outliers: cauchy " << robust_error << ", huber " << huber_error << ", none "
            << plain_error << "\n";
  EXPECT_LT(robust_error, 0.01);  // Cauchy (the default) redescends: the outliers hardly count
  EXPECT_LT(huber_error, 0.03);   // Huber bounds their influence
  EXPECT_GT(plain_error, 3.0 * huber_error);
  EXPECT_GT(robust.noise_outliers, 100);  // most of the 160 are left out of the noise fit
  EXPECT_TRUE(robust.noise_matrix.allFinite());
}

TEST(DriftCalibration, TurningOnlyLeavesTheTranslationEntriesUnidentifiable) {
  Generator gen;
  std::vector<Increment> increments;
  for (int k = 0; k < 400; ++k)  // turning in place: the torso sways left and right, no travel
    increments.push_back(gen.make({gen.uniform(-0.003, 0.003), (k % 2 ? 0.015 : -0.015), 0.1}));
  const CalibrationResult r = calibrate(increments, FitParams{});
  EXPECT_FALSE(r.identifiability.column_identifiable[0]);
  EXPECT_FALSE(r.identifiability.column_identifiable[1]);
  EXPECT_TRUE(r.identifiability.column_identifiable[2]);
  std::string messages;
  for (const auto& m : r.identifiability.messages) messages += m + "\n";
  EXPECT_NE(messages.find("M[0][0] (x from dx)"), std::string::npos) << messages;
  EXPECT_NE(messages.find("M[2][1] (yaw from dy)"), std::string::npos) << messages;
  // Held at identity, the rest fitted, nothing NaN.
  EXPECT_TRUE(r.drift_matrix.allFinite() && r.noise_matrix.allFinite());
  const Eigen::Matrix<double, 3, 2> translation_columns = r.drift_matrix.leftCols<2>();
  EXPECT_EQ(translation_columns, (Eigen::Matrix3d::Identity().leftCols<2>()));
  EXPECT_NEAR(r.drift_matrix(2, 2), kTrueM(2, 2), 0.01);
  EXPECT_FALSE(r.estimated(0, 0));
  EXPECT_TRUE(r.estimated(2, 2));
}

TEST(DriftCalibration, StraightOnlyLeavesTheYawColumnUnidentifiable) {
  Generator gen;
  std::vector<Increment> increments;
  for (int k = 0; k < 400; ++k)
    increments.push_back(gen.make({0.05, (k % 2 ? 0.01 : -0.01), gen.uniform(-1e-4, 1e-4)}));
  const CalibrationResult r = calibrate(increments, FitParams{});
  EXPECT_TRUE(r.identifiability.column_identifiable[0]);
  EXPECT_FALSE(r.identifiability.column_identifiable[2]);
  EXPECT_EQ(r.drift_matrix.col(2), Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(r.drift_matrix(0, 0), kTrueM(0, 0), 0.01);
  EXPECT_NEAR(r.drift_matrix(2, 0), kTrueM(2, 0), 0.01);
}

TEST(DriftCalibration, ArcsOfOneCurvatureAreCollinear) {
  Generator gen;
  std::vector<Increment> increments;
  for (int k = 0; k < 400; ++k) {
    const double dx = gen.uniform(0.03, 0.06);
    increments.push_back(gen.make({dx, gen.uniform(-0.02, 0.02), 1.0 * dx}));  // dyaw = dx / 1 m
  }
  const CalibrationResult r = calibrate(increments, FitParams{});
  EXPECT_FALSE(r.identifiability.all());
  ASSERT_FALSE(r.identifiability.messages.empty());
  EXPECT_NE(r.identifiability.messages.back().find("move together"), std::string::npos);
  EXPECT_TRUE(r.drift_matrix.allFinite());
}

TEST(DriftCalibration, ConstrainedFormsFixTheOtherEntries) {
  Generator gen;
  std::vector<Increment> increments;
  const Eigen::Matrix3d diagonal = Eigen::Vector3d(0.9, 0.97, 1.05).asDiagonal();
  for (int k = 0; k < 3000; ++k)
    increments.push_back(
        gen.make({gen.uniform(-0.02, 0.07), gen.uniform(-0.04, 0.04), gen.uniform(-0.12, 0.12)}, diagonal));
  FitParams params;
  params.form = DriftForm::Diagonal;
  const CalibrationResult d = calibrate(increments, params);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(d.drift_matrix(i, i), diagonal(i, i), 0.01);
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        EXPECT_EQ(d.drift_matrix(i, j), 0.0);
      }
    }
  }
  params.form = DriftForm::Planar;
  const CalibrationResult p = calibrate(increments, params);
  EXPECT_EQ(p.drift_matrix(0, 2), 0.0);
  EXPECT_EQ(p.drift_matrix(2, 0), 0.0);
  EXPECT_TRUE(p.estimated(0, 1));
  EXPECT_NEAR(p.drift_matrix(0, 1), 0.0, 0.01);
}

TEST(DriftCalibration, NoiseFreeDataGiveTheExactMatrixAndNoNaN) {
  Generator gen;
  std::vector<Increment> increments;
  for (int k = 0; k < 500; ++k)
    increments.push_back(gen.make({gen.uniform(-0.02, 0.07), gen.uniform(-0.04, 0.04), gen.uniform(-0.12, 0.12)},
                                  kTrueM, Eigen::Matrix3d::Zero()));
  Increment broken = increments.front();
  broken.truth = mrpt::poses::CPose3D(std::nan(""), 0, 0, 0, 0, 0);
  increments.push_back(broken);
  const CalibrationResult r = calibrate(increments, FitParams{});
  EXPECT_LT((r.drift_matrix - kTrueM).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(r.noise_matrix.allFinite());
  // No noise in the data: the off-diagonal entries fit to ~0, the diagonal is raised to the
  // documented floor with a warning per axis (a filter with no noise on an axis collapses there).
  Eigen::Matrix3d off_diagonal = r.noise_matrix;
  off_diagonal.diagonal().setZero();
  EXPECT_LT(off_diagonal.maxCoeff(), 1e-3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.noise_matrix(k, k), kMinNoiseDiagonal) << k;
  int floor_warnings = 0;
  for (const auto& w : r.warnings) floor_warnings += w.find("raised to the floor 0.005") != std::string::npos;
  EXPECT_EQ(floor_warnings, 3);
  EXPECT_TRUE(std::isfinite(r.z_noise_per_m) && std::isfinite(r.roll_noise_per_m) &&
              std::isfinite(r.pitch_noise_per_m));
  EXPECT_EQ(r.increments, 500);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_EQ(r.warnings.front(), "1 increments with NaN/inf poses left out");
}

TEST(DriftCalibration, TooFewIncrementsIsAClearError) {
  Generator gen;
  try {
    calibrate(gen.walking(5), FitParams{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only 5 increments"), std::string::npos) << e.what();
  }
}

TEST(DriftEvaluation, CalibratedDeadReckoningMatchesNoiseFreeTruth) {
  Generator gen;
  std::vector<Increment> increments;
  for (int k = 0; k < 200; ++k)
    increments.push_back(gen.make({0.05, 0.0, k < 100 ? 0.0 : 0.03}, kTrueM, Eigen::Matrix3d::Zero()));
  const DriftMetrics before = evaluateDrift(increments, Eigen::Matrix3d::Identity());
  const DriftMetrics after = evaluateDrift(increments, kTrueM);
  EXPECT_NEAR(before.distance, 200 * std::hypot(0.92 * 0.05, 0.02 * 0.05), 1e-3);
  EXPECT_LT(after.translation_drift_per_m, 1e-9);
  EXPECT_LT(after.rms_error_per_m.maxCoeff(), 1e-9);
  // Uncalibrated: 8.7 % too long in x; on the straight half the yaw from forward motion
  // (0.05236 rad per 0.92 m) is missing entirely.
  EXPECT_GT(before.translation_drift_per_m, 0.05);
  EXPECT_GT(before.rms_error_per_m.z(), 0.02);
  EXPECT_GT(before.segments, 100);
}

}  // namespace
}  // namespace hmcl::calibration
