// Association of odometry and ground truth by time, and cutting into increments.
#include "hmcl/calibration/increments.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
