// Association of odometry and ground truth by time, cutting into increments; the settings file.
#include "hmcl/calibration/drift_calibration.hpp"
#include "hmcl/calibration/increments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace hmcl::calibration {
namespace {

constexpr int64_t kDt = 10000;  // 100 Hz

// Cuts just below 5 cm, so that rounding of 0.01 * k does not move the cut points.
SegmentationParams fiveCentimetres() {
  SegmentationParams p;
  p.min_distance = 0.0499;
  return p;
}

// Walking along x at 1 cm per sample, one support change every 10 samples; truth 10 % shorter.
void straightWalk(Trajectory& odometry, Trajectory& truth, int n = 101) {
  for (int k = 0; k < n; ++k) {
    odometry.push_back({k * kDt, mrpt::poses::CPose3D(0.01 * k, 0, 0.3, 0, 0, 0), k / 10});
    truth.push_back({k * kDt + kDt / 2, mrpt::poses::CPose3D(1.0 + 0.009 * (k + 0.5), 2.0, 0.3, 0, 0, 0), 0});
  }
}

TEST(Interpolate, LinearPositionAndSlerpWithinGapsOnly) {
  const Trajectory t = {{0, mrpt::poses::CPose3D(0, 0, 0, 0, 0, 0)},
                        {100, mrpt::poses::CPose3D(1, 2, 0, 0.4, 0, 0)},
                        {1000, mrpt::poses::CPose3D(2, 2, 0, 0.4, 0, 0)}};
  const auto mid = interpolate(t, 25, 200);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x(), 0.25, 1e-12);
  EXPECT_NEAR(mid->y(), 0.5, 1e-12);
  EXPECT_NEAR(mid->yaw(), 0.1, 1e-12);
  EXPECT_NEAR(interpolate(t, 100, 200)->x(), 1.0, 1e-12);
  EXPECT_FALSE(interpolate(t, 500, 200));  // the samples around it are 900 us apart
  EXPECT_FALSE(interpolate(t, -1, 200));
  EXPECT_FALSE(interpolate(t, 1001, 200));
}

TEST(CutIncrements, DistanceModeCutsEveryFiveCentimetresInTheLocalFrame) {
  Trajectory odometry, truth;
  straightWalk(odometry, truth);
  const RunIncrements run = cutIncrements(odometry, truth, fiveCentimetres(), "straight");
  ASSERT_EQ(run.increments.size(), 19u);  // samples 0, 5, ..., 95 cut; 96..100 too short
  EXPECT_EQ(run.without_truth, 1);        // sample 0 is before the first truth sample
  for (const auto& inc : run.increments) {
    EXPECT_NEAR(inc.odometry.x(), 0.05, 1e-9);
    EXPECT_NEAR(inc.truth.x(), 0.045, 1e-9);
    EXPECT_NEAR(inc.truth.y(), 0.0, 1e-9);
  }
  EXPECT_NEAR(run.truth_start.x(), 1.0 + 0.009 * 5, 1e-9);
  EXPECT_NEAR(run.truth_start.y(), 2.0, 1e-9);
}

TEST(CutIncrements, IncrementsAreInTheRobotFrameAtTheirStart) {
  Trajectory odometry, truth;
  for (int k = 0; k <= 20; ++k) {  // walking along +y in the odom frame, facing +y
    odometry.push_back({k * kDt, mrpt::poses::CPose3D(0, 0.01 * k, 0, M_PI / 2, 0, 0)});
    truth.push_back({k * kDt, mrpt::poses::CPose3D(-0.01 * k, 0, 0, M_PI, 0, 0)});  // map: facing -x
  }
  const RunIncrements run = cutIncrements(odometry, truth, fiveCentimetres());
  ASSERT_EQ(run.increments.size(), 4u);
  EXPECT_NEAR(run.increments[0].odometry.x(), 0.05, 1e-9);
  EXPECT_NEAR(run.increments[0].odometry.y(), 0.0, 1e-9);
  EXPECT_NEAR(run.increments[0].truth.x(), 0.05, 1e-9);
  EXPECT_NEAR(run.increments[0].truth.y(), 0.0, 1e-9);
}

TEST(CutIncrements, StepAndTimeModes) {
  Trajectory odometry, truth;
  straightWalk(odometry, truth);
  SegmentationParams params;
  params.mode = SegmentationParams::Mode::Step;
  const RunIncrements steps = cutIncrements(odometry, truth, params);
  EXPECT_EQ(steps.increments.size() + steps.without_truth, 10u);  // step_count 0 -> 10
  EXPECT_NEAR(steps.increments.front().odometry.x(), 0.10, 1e-9);
  params.mode = SegmentationParams::Mode::Time;
  params.window_s = 0.25;
  const RunIncrements windows = cutIncrements(odometry, truth, params);
  EXPECT_EQ(windows.increments.size() + windows.without_truth, 4u);
  EXPECT_NEAR(windows.increments.front().odometry.x(), 0.25, 1e-9);
}

TEST(CutIncrements, GroundTruthJumpsAreLeftOutAndNamed) {
  Trajectory odometry, truth;
  straightWalk(odometry, truth);
  for (int k = 50; k < 53; ++k) {  // the motion capture loses track and reports 0.5 m off
    const auto& p = truth[static_cast<size_t>(k)].pose;
    truth[static_cast<size_t>(k)].pose = mrpt::poses::CPose3D(p.x() + 0.5, p.y(), p.z(), 0, 0, 0);
  }
  const RunIncrements run = cutIncrements(odometry, truth, fiveCentimetres());
  EXPECT_EQ(run.jumps, 2);  // into and out of the jump
  EXPECT_EQ(run.increments.size(), 17u);
  ASSERT_EQ(run.jump_examples.size(), 2u);
  EXPECT_NE(run.jump_examples[0].find("truth differs from odometry by"), std::string::npos);
  for (const auto& inc : run.increments) EXPECT_NEAR(inc.truth.x(), 0.045, 1e-9);
}

TEST(CutIncrements, NoOverlapGivesNoIncrements) {
  Trajectory odometry, truth;
  straightWalk(odometry, truth);
  for (auto& s : truth) s.utime += 100 * kDt;  // truth recorded after the odometry
  const RunIncrements run = cutIncrements(odometry, truth, fiveCentimetres());
  EXPECT_TRUE(run.increments.empty());
  EXPECT_EQ(run.without_truth, 20);
}

}  // namespace
}  // namespace hmcl::calibration

namespace hmcl::calibration {
namespace {

// config/calibration/calibration.yaml documents the defaults: it must hold exactly them, and
// nothing the reader does not know.
TEST(CalibrationConfig, ShippedFileHoldsTheDefaults) {
  const Config config = Config::load(HMCL_SOURCE_DIR "/config/calibration/calibration.yaml");
  const Config section = config.section("calibration");
  const SegmentationParams seg = SegmentationParams::fromConfig(section.section("segmentation"));
  const FitParams fit = FitParams::fromConfig(section.section("fit"));
  EXPECT_TRUE(std::filesystem::exists(section.getPath("odometry_config")));
  EXPECT_NO_THROW(config.requireAllKeysUsed());
  const SegmentationParams s0;
  const FitParams f0;
  EXPECT_EQ(seg.mode, s0.mode);
  EXPECT_EQ(seg.min_distance, s0.min_distance);
  EXPECT_EQ(seg.min_rotation, s0.min_rotation);
  EXPECT_EQ(seg.window_s, s0.window_s);
  EXPECT_EQ(seg.max_truth_gap_s, s0.max_truth_gap_s);
  EXPECT_EQ(seg.max_error_translation, s0.max_error_translation);
  EXPECT_EQ(seg.max_error_rotation, s0.max_error_rotation);
  EXPECT_EQ(fit.form, f0.form);
  EXPECT_EQ(fit.loss, f0.loss);
  EXPECT_EQ(fit.loss_scale, f0.loss_scale);
  EXPECT_EQ(fit.excitation_window, f0.excitation_window);
  EXPECT_EQ(fit.excitation_dead_band, f0.excitation_dead_band);
  EXPECT_EQ(fit.min_translation, f0.min_translation);
  EXPECT_EQ(fit.min_rotation, f0.min_rotation);
  EXPECT_EQ(fit.min_singular_value, f0.min_singular_value);
  EXPECT_EQ(fit.outlier_sigma, f0.outlier_sigma);
  EXPECT_EQ(fit.min_distance_for_noise, f0.min_distance_for_noise);
  EXPECT_EQ(fit.sigma_floor, f0.sigma_floor);
  EXPECT_EQ(fit.prior_noise_matrix, f0.prior_noise_matrix);
  EXPECT_EQ(fit.max_iterations, f0.max_iterations);
}

TEST(CalibrationConfig, BadValuesNameTheKey) {
  const Config bad = Config::fromString("fit:\n  form: triangular\n", "calib.yaml");
  try {
    FitParams::fromConfig(bad.section("fit"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.form"), std::string::npos) << e.what();
  }
  const Config negative = Config::fromString("segmentation:\n  min_distance: -1\n", "calib.yaml");
  EXPECT_THROW(SegmentationParams::fromConfig(negative.section("segmentation")), ConfigError);
}

}  // namespace
}  // namespace hmcl::calibration
