// hmcl-localize's odometry restart detection: a new odometry frame (step_count from 0 again, time
// going on) is re-anchored onto the followed one with the gap bridged by the walking velocity; a
// stray packet, out-of-order messages and a log played again are not restarts.
#include "hmcl/localization/odometry_restart.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using hmcl::localization::OdometryInput;
using hmcl::localization::OdometryRestarts;
using mrpt::poses::CPose3D;

constexpr double kSpeed = 0.2;   // [m/s] along x
constexpr int64_t kDt = 10'000;  // 100 Hz [µs]

// The true torso pose at time t of a straight walk from the origin (in the map, the followed frame).
CPose3D walkAt(int64_t utime) { return CPose3D(kSpeed * static_cast<double>(utime) * 1e-6, 0, 0.3, 0, 0, 0); }

OdometryInput message(int64_t utime, const CPose3D& pose, int64_t steps) { return {utime, pose, 0.3, steps}; }

double distance(const CPose3D& a, const CPose3D& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

// Feeds the walk from `from` to `to` (exclusive) as an odometry whose frame is `frame`⁻¹ applied to
// the walk (a frame that started where the walk was at `frame`), step_count from `steps0`.
std::vector<OdometryInput> feed(OdometryRestarts& r, int64_t from, int64_t to, const CPose3D& frame, int64_t steps0) {
  std::vector<OdometryInput> out;
  for (int64_t t = from; t < to; t += kDt) {
    const auto passed = r.add(message(t, walkAt(t) - frame, steps0 + (t - from) / 500'000));
    out.insert(out.end(), passed.begin(), passed.end());
  }
  return out;
}

// Every message passed on is where the walk is at its time, in the followed frame.
void expectOnTheWalk(const std::vector<OdometryInput>& out, double tolerance) {
  for (const auto& m : out) EXPECT_LT(distance(m.pose, walkAt(m.utime)), tolerance) << m.utime;
}

TEST(OdometryRestarts, OneFramePassesUnchanged) {
  OdometryRestarts r;
  const auto out = feed(r, 0, 3'000'000, CPose3D(), 0);
  ASSERT_EQ(out.size(), 300u);
  expectOnTheWalk(out, 1e-12);
  EXPECT_EQ(r.restarts(), 0);
  EXPECT_EQ(r.dropped(), 0);
}

TEST(OdometryRestarts, ANewFrameIsFollowedOnFromTheOldOneWithTheGapBridged) {
  OdometryRestarts r;
  const auto before = feed(r, 0, 3'000'000, CPose3D(), 0);
  ASSERT_EQ(before.size(), 300u);
  // hmcl-odometry restarts after 1 s without odometry; its frame starts at the torso, turned.
  const int64_t restart_at = 3'000'000 + 1'000'000;
  const CPose3D new_frame = walkAt(restart_at) + CPose3D(0, 0, -0.3, 0.7, 0, 0);
  EXPECT_TRUE(r.add(message(restart_at, walkAt(restart_at) - new_frame, 0)).empty());  // held until confirmed
  EXPECT_TRUE(r.add(message(restart_at + kDt, walkAt(restart_at + kDt) - new_frame, 0)).empty());
  EXPECT_FALSE(r.justRestarted());
  const auto confirmed = r.add(message(restart_at + 2 * kDt, walkAt(restart_at + 2 * kDt) - new_frame, 0));
  ASSERT_EQ(confirmed.size(), 3u);
  ASSERT_TRUE(r.justRestarted());
  EXPECT_EQ(r.restarts(), 1);
  EXPECT_EQ(r.justRestarted()->step_count_before, 5);
  EXPECT_EQ(r.justRestarted()->step_count_after, 0);
  EXPECT_NEAR(r.justRestarted()->gap_s, 1.01, 1e-9);
  EXPECT_NEAR(r.justRestarted()->bridged.x(), kSpeed * 1.01, 1e-9);  // the 1.01 s walked at the speed before
  // Every pose of the new frame continues the walk in the followed frame.
  expectOnTheWalk(confirmed, 1e-9);
  const auto after = feed(r, restart_at + 3 * kDt, 6'000'000, new_frame, 0);
  expectOnTheWalk(after, 1e-9);
  EXPECT_FALSE(r.justRestarted());
  // The state file gets the pose in the frame hmcl-odometry now publishes.
  EXPECT_LT(distance(r.toCurrentFrame(after.back().pose), walkAt(after.back().utime) - new_frame), 1e-9);
}

TEST(OdometryRestarts, StrayPacketsWithASmallStepCountAreNotARestart) {
  OdometryRestarts r;
  feed(r, 0, 2'000'000, CPose3D(), 10);
  // Two packets claiming step 0, then the frame goes on: dropped, no restart.
  EXPECT_TRUE(r.add(message(2'000'000, CPose3D(5, 5, 0, 0, 0, 0), 0)).empty());
  EXPECT_TRUE(r.add(message(2'005'000, CPose3D(5, 5, 0, 0, 0, 0), 0)).empty());
  const auto out = feed(r, 2'010'000, 3'000'000, CPose3D(), 14);
  EXPECT_EQ(r.restarts(), 0);
  EXPECT_EQ(r.dropped(), 2);
  expectOnTheWalk(out, 1e-12);
  // Packets that claim a new frame but jump about are noise too, however many.
  for (int k = 0; k < 6; ++k)
    EXPECT_TRUE(r.add(message(3'000'000 + k * kDt, CPose3D(k % 2 ? 9 : -9, 0, 0, 0, 0, 0), 0)).empty());
  EXPECT_EQ(r.restarts(), 0);
}

TEST(OdometryRestarts, OlderMessagesAndALogPlayedAgainAreNotReanchored) {
  OdometryRestarts r;
  feed(r, 0, 10'000'000, CPose3D(), 0);
  // Out of order: passed on as it is (MeasurementSync drops it as time going backwards).
  const auto late = r.add(message(9'000'000, walkAt(9'000'000), 18));
  ASSERT_EQ(late.size(), 1u);
  EXPECT_LT(distance(late[0].pose, walkAt(9'000'000)), 1e-12);
  // The log from its start again (10 s back, step_count from 0): its poses go on in the recorded frame.
  const auto again = feed(r, 0, 10'000'000, CPose3D(), 0);
  ASSERT_EQ(again.size(), 1000u);
  expectOnTheWalk(again, 1e-12);
  EXPECT_EQ(r.restarts(), 0);
  EXPECT_EQ(r.dropped(), 0);
}

TEST(OdometryRestarts, AStampFromTheFarFutureNeitherRestartsNorUndoesARestart) {
  OdometryRestarts r;
  feed(r, 0, 3'000'000, CPose3D(), 0);
  const CPose3D new_frame(0.3, 0.4, 0, 1.0, 0, 0);
  const auto restarted = feed(r, 3'500'000, 5'000'000, new_frame, 0);
  ASSERT_EQ(r.restarts(), 1);
  // One packet a day ahead, step_count 0: passed on for MeasurementSync to drop, nothing changes.
  const auto future = r.add(message(5'000'000 + 86'400'000'000, CPose3D(), 0));
  ASSERT_EQ(future.size(), 1u);
  const auto after = feed(r, 5'000'000, 7'000'000, new_frame, 3);
  ASSERT_EQ(after.size(), 200u);
  expectOnTheWalk(after, 1e-9);  // still re-anchored
  EXPECT_EQ(r.restarts(), 1);
}

}  // namespace
