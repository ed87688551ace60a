// The process skeleton in batch mode (log in, log out) and live mode (LCM file:// provider).
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/core/process.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

namespace {

using ::testing::HasSubstr;

// A module that turns every GROUND_TRUTH pose into an ODOMETRY message with the same utime.
class EchoModule : public hmcl::Module {
 public:
  explicit EchoModule(const hmcl::ModuleContext& ctx) : bus_(ctx.bus), out_(ctx.channels.odometry) {
    scale_ = ctx.config.get<double>("echo.scale", 1.0);
    ctx.bus.subscribe<hmcl::pose_t>(ctx.channels.ground_truth, [this](const hmcl::pose_t& p) { onPose(p); });
  }
  std::string summary() const override { return std::to_string(echoed_) + " echoed"; }

 private:
  void onPose(const hmcl::pose_t& pose) {
    hmcl::odometry_t odo{};
    odo.utime = pose.utime;
    for (int i = 0; i < 3; ++i) odo.pos[i] = scale_ * pose.pos[i];
    odo.orientation[0] = 1.0;
    odo.step_count = echoed_++;
    bus_.publish(out_, odo);
  }
  hmcl::Bus& bus_;
  std::string out_;
  double scale_ = 1.0;
  int echoed_ = 0;
};

class ProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hmcl_process_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    config_ = (dir_ / "echo.yaml").string();
    std::ofstream(config_) << "echo:\n  scale: 2.0\nchannels:\n  ground_truth: MOCAP\n";
    in_ = (dir_ / "in.lcmlog").string();
    out_ = (dir_ / "out.lcmlog").string();
    // The input log, written with lcm::LogFile directly: 5 poses on MOCAP, 1 garbage event on
    // MOCAP, 2 events on an unrelated channel.
    lcm::LogFile log(in_, "w");
    ASSERT_TRUE(log.good());
    auto writeEvent = [&](const std::string& channel, int64_t t, std::vector<uint8_t> bytes) {
      lcm::LogEvent e;
      e.timestamp = t;
      e.channel = channel;
      e.datalen = static_cast<int32_t>(bytes.size());
      e.data = bytes.data();
      ASSERT_EQ(log.writeEvent(&e), 0);
    };
    for (int i = 0; i < 5; ++i) {
      hmcl::pose_t p{};
      p.utime = 1000000 + 10000 * i;
      p.pos[0] = i;
      p.orientation[0] = 1;
      std::vector<uint8_t> bytes(static_cast<size_t>(p.getEncodedSize()));
      p.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      writeEvent("MOCAP", p.utime, bytes);
      if (i == 2) writeEvent("MOCAP", p.utime + 1, {1, 2, 3, 4});
      if (i % 2 == 0) writeEvent("OTHER", p.utime + 2, {9, 9});
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  int runProcess(std::vector<std::string> args) {
    args.insert(args.begin(), "hmcl-echo");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    hmcl::ModuleProcess process("hmcl-echo", "test echo module");
    return process.run(static_cast<int>(argv.size()), argv.data(),
                       [](const hmcl::ModuleContext& ctx) { return std::make_unique<EchoModule>(ctx); });
  }

  std::filesystem::path dir_;
  std::string config_, in_, out_;
};

TEST_F(ProcessTest, BatchModeWritesInputsAndOutputsInOrderAndSummarizes) {
  ::testing::internal::CaptureStderr();
  const int rc = runProcess({"--config", config_, "--log", in_, "--out", out_});
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(rc, 0) << err;
  EXPECT_THAT(err, HasSubstr("hmcl-echo: 9 events read; in: MOCAP 6; out: ODOMETRY 5; 1 undecodable;"));
  EXPECT_THAT(err, HasSubstr("5 echoed"));
  EXPECT_THAT(err, HasSubstr("warning: undecodable messages: channel MOCAP is not a valid pose_t (1 so far)"));

  hmcl::LogReader reader(out_);
  std::vector<std::string> channels;
  std::vector<int64_t> stamps;
  while (const auto* e = reader.next()) {
    channels.push_back(e->channel);
    stamps.push_back(e->timestamp);
  }
  const std::vector<std::string> expected = {"MOCAP", "ODOMETRY", "OTHER", "MOCAP", "ODOMETRY", "MOCAP", "ODOMETRY",
                                             "MOCAP", "OTHER",    "MOCAP", "ODOMETRY", "MOCAP", "ODOMETRY", "OTHER"};
  EXPECT_EQ(channels, expected);
  EXPECT_EQ(stamps[1], 1000000);  // an output is stamped with the event that caused it
  EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end()));
  const auto odo = hmcl::readChannel<hmcl::odometry_t>(out_, "ODOMETRY");
  ASSERT_EQ(odo.size(), 5u);
  EXPECT_EQ(odo[3].utime, 1030000);
  EXPECT_DOUBLE_EQ(odo[3].pos[0], 6.0);  // scale 2 from the config
  EXPECT_EQ(odo[4].step_count, 4);
}

TEST_F(ProcessTest, UnknownConfigKeyFailsWithItsName) {
  std::ofstream(config_) << "echo:\n  scale: 2.0\n  scael: 3.0\n";
  ::testing::internal::CaptureStderr();
  const int rc = runProcess({"--config", config_, "--log", in_, "--out", out_});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 1);
  EXPECT_THAT(err, HasSubstr("hmcl-echo: error: unknown config key (misspelt or unused):\n  " + config_ + ":3: echo.scael"));
}

TEST_F(ProcessTest, MissingInputLogIsAnError) {
  ::testing::internal::CaptureStderr();
  const int rc = runProcess({"--config", config_, "--log", (dir_ / "none.lcmlog").string(), "--out", out_});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(rc, 0);
  EXPECT_THAT(err, HasSubstr("none.lcmlog"));
}

TEST_F(ProcessTest, LiveModeOnFileProviderGivesTheBatchResult) {
  // LCM's file:// provider plays a log as live traffic; the process ends at the end of the log.
  const std::string url = "file://" + in_ + "?speed=0";
  ::testing::internal::CaptureStderr();
  const int rc = runProcess({"--config", config_, "--lcm-url", url});
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(rc, 0) << err;
  EXPECT_THAT(err, HasSubstr("in: MOCAP 6; out: ODOMETRY 5; 1 undecodable"));
}

}  // namespace
