// Replays with lcm-logplayer (lcm 1.3.1): the speed factor (-s/--speed) and keeping recorded
// outputs out of a replay with --regexp (there is no --regexp-exclude in 1.3.1; a negative
// lookahead does it). Played into LCM's file:// provider, so nothing touches the network.
#include "hmcl/core/lcm_log.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>

namespace {

namespace fs = std::filesystem;

const std::string kSensorsOnly = "(?!(ODOMETRY|POSE_ESTIMATE|PARTICLES|LOCALIZATION_STATUS)$).*";

class ReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v lcm-logplayer > /dev/null 2>&1") != 0) GTEST_SKIP() << "lcm-logplayer is not installed";
    dir_ = fs::temp_directory_path() / ("hmcl_replay_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    // 2 s of a recorded run: sensor-side GROUND_TRUTH at 100 Hz, a module's ODOMETRY at 100 Hz and
    // POSE_ESTIMATE at 10 Hz, plus a channel whose name merely starts like an output.
    hmcl::LogWriter log((dir_ / "recorded.lcmlog").string());
    for (int i = 0; i < 200; ++i) {
      const int64_t t = 1'000'000'000'000'000 + i * 10'000;
      hmcl::pose_t truth{};
      truth.utime = t;
      truth.orientation[0] = 1;
      log.write("GROUND_TRUTH", t, truth);
      hmcl::odometry_t odo{};
      odo.utime = t;
      odo.orientation[0] = 1;
      log.write("ODOMETRY", t, odo);
      log.write("ODOMETRY_RAW", t, odo);
      if (i % 10 == 0) {
        hmcl::pose_cov_t estimate{};
        estimate.utime = t;
        estimate.orientation[0] = 1;
        log.write("POSE_ESTIMATE", t, estimate);
      }
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Plays the recorded log into a new log through the file:// provider; per channel, how many
  // events arrived, and the span of their (wall clock) timestamps.
  std::map<std::string, int> play(const std::string& options, double* span_s) {
    const std::string out = (dir_ / "played.lcmlog").string();
    fs::remove(out);
    const std::string cmd = "timeout 60 lcm-logplayer '--lcm-url=file://" + out + "?mode=w' " + options + " " +
                            (dir_ / "recorded.lcmlog").string() + " > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::map<std::string, int> counts;
    hmcl::LogReader reader(out);
    int64_t first = -1, last = -1;
    while (const lcm::LogEvent* e = reader.next()) {
      ++counts[e->channel];
      if (first < 0) first = e->timestamp;
      last = e->timestamp;
    }
    *span_s = static_cast<double>(last - first) * 1e-6;
    return counts;
  }

  fs::path dir_;
};

TEST_F(ReplayTest, RegexpWithNegativeLookaheadKeepsRecordedOutputsOut) {
  double span = 0;
  const auto counts = play("--speed=20 '--regexp=" + kSensorsOnly + "'", &span);
  EXPECT_EQ(counts.count("ODOMETRY"), 0u);
  EXPECT_EQ(counts.count("POSE_ESTIMATE"), 0u);
  EXPECT_EQ(counts.at("GROUND_TRUTH"), 200);
  EXPECT_EQ(counts.at("ODOMETRY_RAW"), 200);  // the expression is anchored: only whole names match
  // Without --regexp everything is played.
  const auto all = play("--speed=20", &span);
  EXPECT_EQ(all.at("ODOMETRY"), 200);
  EXPECT_EQ(all.at("POSE_ESTIMATE"), 20);
}

TEST_F(ReplayTest, SpeedFactorScalesThePlaybackTime) {
  // 1.99 s of log at speed 4 takes ≈ 0.5 s; the player sleeps between events, so it is never faster.
  double span = 0;
  const auto counts = play("-s 4 -e GROUND_TRUTH", &span);
  EXPECT_EQ(counts.at("GROUND_TRUTH"), 200);
  EXPECT_EQ(counts.size(), 1u);
  EXPECT_GT(span, 0.45);
  EXPECT_LT(span, 1.5);
  double fast = 0;
  play("-s 40 -e GROUND_TRUTH", &fast);
  EXPECT_LT(fast, span);
}

}  // namespace
