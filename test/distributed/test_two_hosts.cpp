// Modules across machines: two network namespaces joined by a veth pair stand for the robot (A:
// lcm-logplayer, hmcl-odometry, hmcl-record) and a base station (B: hmcl-localize), all started with
// hmcl-launch and config/launch/two_hosts.yaml over UDP multicast (ttl=1). Compared with the batch
// result on the same log and seed; then again with 10 % packet loss on the link. Needs root (CI
// runs as root); skipped with a message where namespaces cannot be made. Only the namespaces carry
// multicast; nothing is sent outside this machine.
#include "hmcl/core/gaps.hpp"
#include "hmcl/core/lcm_log.hpp"

#include <hmcl/localization_status_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kUrl = "udpm://239.255.76.67:7667?ttl=1";
// Recorded outputs stay out of the replay: LCM anchors the expression (^...$), GLib regexes are PCRE.
const std::string kSensorsOnly = "(?!(ODOMETRY|POSE_ESTIMATE|PARTICLES|LOCALIZATION_STATUS)$).*";
const double kSpeed = 2.0;  // lcm-logplayer speed factor; the filter runs ~16x real time in batch

std::string app(const std::string& name) { return std::string(HMCL_BINARY_DIR) + "/apps/" + name + "/" + name; }
std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
bool onPath(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

// A child process with its stdout and stderr in a file; killed if still running at destruction.
class Proc {
 public:
  Proc(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Proc() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0 && status_ < 0; }
  // Waits up to `timeout_s` for the exit; returns the exit code, -1 if still running.
  int wait(double timeout_s) {
    const auto start = std::chrono::steady_clock::now();
    while (running()) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (since(start) > timeout_s) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }
  // SIGTERM, then SIGKILL after `timeout_s`; returns the exit code.
  int stop(double timeout_s) {
    if (!running()) return status_;
    ::kill(pid_, SIGTERM);
    if (wait(timeout_s) >= 0) return status_;
    ::kill(pid_, SIGKILL);
    return wait(5.0);
  }
  bool waitForOutput(const std::string& text, double timeout_s) {
    const auto start = std::chrono::steady_clock::now();
    while (since(start) < timeout_s) {
      if (readText(log_).find(text) != std::string::npos) return true;
      if (!running() && wait(0) >= 0 && readText(log_).find(text) == std::string::npos) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  std::string output() const { return readText(log_); }

 private:
  std::string log_;
  pid_t pid_ = -1;
  int status_ = -1;
};

// The namespaces of one test; removed again however the test ends.
class TwoHosts {
 public:
  TwoHosts(const std::string& tag, int loss_percent) : tag_(tag) {
    const std::string script = std::string(HMCL_SOURCE_DIR) + "/scripts/netns_two_hosts.sh";
    const std::string log = (fs::temp_directory_path() / ("hmcl_netns_" + tag + ".txt")).string();
    ok_ =
        std::system((script + " up " + tag + " " + std::to_string(loss_percent) + " > " + log + " 2>&1").c_str()) == 0;
    message_ = readText(log);
  }
  ~TwoHosts() { std::system((std::string(HMCL_SOURCE_DIR) + "/scripts/netns_two_hosts.sh down " + tag_).c_str()); }
  bool ok() const { return ok_; }
  const std::string& message() const { return message_; }
  std::string a() const { return "hmcl-" + tag_ + "-a"; }
  std::string b() const { return "hmcl-" + tag_ + "-b"; }

 private:
  std::string tag_;
  bool ok_ = false;
  std::string message_;
};

// Every process runs inside a namespace, under `timeout` (killed at the latest after `limit_s`).
std::vector<std::string> inNamespace(const std::string& ns, double limit_s, std::vector<std::string> argv) {
  std::vector<std::string> full = {"timeout", "-k",    "5",    std::to_string(static_cast<int>(limit_s)),
                                   "ip",      "netns", "exec", ns};
  full.insert(full.end(), argv.begin(), argv.end());
  return full;
}

struct LiveRun {
  std::vector<hmcl::pose_cov_t> estimates;  // as recorded by hmcl-record on A
  std::vector<hmcl::localization_status_t> statuses;
  std::string robot_output, base_output, player_output;
  int player_exit = -1;
};

// The shared input: a short simulated walk, its map, and the batch results (odometry, then filter).
class TwoHostTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const auto& name : {"hmcl-sim", "hmcl-odometry", "hmcl-localize", "hmcl-launch", "hmcl-record"}) {
      if (!fs::exists(app(name))) {
        skip_reason_ = std::string("not built: ") + app(name);
        return;
      }
    }
    for (const auto& tool : {"lcm-logplayer", "ip", "timeout"}) {
      if (!onPath(tool)) {
        skip_reason_ = std::string(tool) + " is not installed";
        return;
      }
    }
    dir_ = fs::temp_directory_path() / ("hmcl_two_hosts_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const std::string d = dir_.string();
    std::ofstream(d + "/path.yaml") << "path:\n  name: two_hosts\n  start: {x: 0.9, y: 2.1, yaw_deg: 0}\n"
                                       "  segments:\n    - straight: 1.2\n    - arc: {radius: 0.7, angle_deg: 45}\n";
    std::ofstream(d + "/sim.yaml") << "include: [" << HMCL_SOURCE_DIR << "/config/sim/default.yaml]\n"
                                   << "sim:\n  depth: {enabled: false}\n";
    const std::string src = HMCL_SOURCE_DIR;
    const std::string sim = app("hmcl-sim") + " --world " + src + "/config/worlds/office.yaml --path " + d +
                            "/path.yaml --config " + d + "/sim.yaml --seed 3 --quiet --out " + d +
                            "/run.lcmlog --map-out " + d + "/office.bt";
    const std::string odo = app("hmcl-odometry") + " --config " + src + "/config/robots/nao/odometry.yaml --log " + d +
                            "/run.lcmlog --out " + d + "/odo.lcmlog";
    ASSERT_EQ(std::system((sim + " > " + d + "/sim.txt 2>&1").c_str()), 0) << readText(d + "/sim.txt");
    ASSERT_EQ(std::system((odo + " > " + d + "/odo.txt 2>&1").c_str()), 0) << readText(d + "/odo.txt");
    truth_ = hmcl::readChannel<hmcl::pose_t>(d + "/run.lcmlog", "GROUND_TRUTH");
    ASSERT_GT(truth_.size(), 1000u);
    const hmcl::pose_t& first = truth_.front();
    const double w = first.orientation[0], x = first.orientation[1], y = first.orientation[2], z = first.orientation[3];
    const double roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
    const double pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
    const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
    char pose[200];
    std::snprintf(pose, sizeof pose, "--initial-pose=%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", first.pos[0], first.pos[1],
                  first.pos[2], roll, pitch, yaw);
    init_ = pose;
    const std::string loc = app("hmcl-localize") + " --config " + src + "/config/localization/nao_laser.yaml --map " +
                            d + "/office.bt " + init_ + " --log " + d + "/odo.lcmlog --out " + d + "/batch.lcmlog";
    ASSERT_EQ(std::system((loc + " > " + d + "/batch.txt 2>&1").c_str()), 0) << readText(d + "/batch.txt");
    batch_ = hmcl::readChannel<hmcl::pose_cov_t>(d + "/batch.lcmlog", "POSE_ESTIMATE");
    ASSERT_GT(batch_.size(), 20u);
  }
  static void TearDownTestSuite() {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
  }

  // One live run: B's launcher (filter), A's launcher (odometry, recorder), then the replay on A of
  // the batch result log minus its outputs; stopped base first once the player is done.
  static LiveRun runLive(const TwoHosts& hosts, const std::string& name) {
    const std::string d = dir_.string();
    const std::string launch_file = std::string(HMCL_SOURCE_DIR) + "/config/launch/two_hosts.yaml";
    const std::string record = d + "/" + name + "_live.lcmlog";
    Proc base(inNamespace(hosts.b(), 120,
                          {app("hmcl-launch"), launch_file, "--host", "base", "--set", "MAP=" + d + "/office.bt",
                           "--set", "INIT=" + init_}),
              d + "/" + name + "_base.txt");
    Proc robot(
        inNamespace(hosts.a(), 120, {app("hmcl-launch"), launch_file, "--host", "robot", "--set", "RECORD=" + record}),
        d + "/" + name + "_robot.txt");
    LiveRun run;
    const bool ready = base.waitForOutput("hmcl-localize: live on", 60) &&
                       robot.waitForOutput("hmcl-odometry: live on", 60) && robot.waitForOutput("started recorder", 10);
    if (ready) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the recorder subscribes right after it starts
      Proc player(inNamespace(hosts.a(), 90,
                              {"lcm-logplayer", "--lcm-url=" + kUrl, "--speed=" + std::to_string(kSpeed),
                               "--regexp=" + kSensorsOnly, d + "/batch.lcmlog"}),
                  d + "/" + name + "_player.txt");
      run.player_exit = player.wait(90);
      run.player_output = player.output();
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the last scans are still in flight
    }
    base.stop(15);
    robot.stop(15);
    run.base_output = base.output();
    run.robot_output = robot.output();
    if (ready && fs::exists(record)) {
      run.estimates = hmcl::readChannel<hmcl::pose_cov_t>(record, "POSE_ESTIMATE");
      run.statuses = hmcl::readChannel<hmcl::localization_status_t>(record, "LOCALIZATION_STATUS");
    }
    return run;
  }

  // Planar position error of an estimate against the ground truth at its utime (100 Hz, interpolated).
  static double xyError(const hmcl::pose_cov_t& estimate) {
    auto it = std::lower_bound(truth_.begin(), truth_.end(), estimate.utime,
                               [](const hmcl::pose_t& p, int64_t t) { return p.utime < t; });
    if (it == truth_.end()) it = std::prev(it);
    const hmcl::pose_t& b = *it;
    const hmcl::pose_t& a = it == truth_.begin() ? b : *std::prev(it);
    const double f = b.utime == a.utime ? 1.0 : static_cast<double>(estimate.utime - a.utime) / (b.utime - a.utime);
    const double x = a.pos[0] + f * (b.pos[0] - a.pos[0]), y = a.pos[1] + f * (b.pos[1] - a.pos[1]);
    return std::hypot(estimate.pos[0] - x, estimate.pos[1] - y);
  }

  // The "gaps: ..." part of a module's summary line, e.g. "SCAN 3 (~4 lost), ODOMETRY 20 (~21 lost)".
  static std::string gapsOf(const std::string& output, const std::string& module) {
    const std::regex line("\\[" + module + "\\] in: .*; gaps: ([^;]*)");
    std::smatch m;
    return std::regex_search(output, m, line) ? m[1].str() : "<no summary line>";
  }
  static int64_t lostOn(const std::string& gaps, const std::string& channel) {
    const std::regex item(channel + " [0-9]+ \\(~([0-9]+) lost");
    std::smatch m;
    return std::regex_search(gaps, m, item) ? std::stoll(m[1].str()) : 0;
  }

  static inline std::string skip_reason_;
  static inline fs::path dir_;
  static inline std::string init_;
  static inline std::vector<hmcl::pose_t> truth_;
  static inline std::vector<hmcl::pose_cov_t> batch_;
};

TEST_F(TwoHostTest, LiveEstimatesAcrossHostsEqualTheBatchResult) {
  TwoHosts hosts("exact", 0);
  if (!hosts.ok()) GTEST_SKIP() << "cannot create network namespaces (needs root and 'ip netns'): " << hosts.message();
  const LiveRun run = runLive(hosts, "exact");
  ASSERT_EQ(run.player_exit, 0) << run.player_output << run.robot_output << run.base_output;
  // No loss on the way: every module says so.
  EXPECT_EQ(gapsOf(run.base_output, "localize"), "none") << run.base_output;
  EXPECT_THAT(run.base_output, ::testing::Not(HasSubstr("message loss")));
  EXPECT_EQ(gapsOf(run.robot_output, "odometry"), "none") << run.robot_output;
  EXPECT_THAT(run.base_output, HasSubstr("IMU 1866, JOINT_STATE 1866, ODOMETRY 1866, SCAN 187"));
  // The same estimates at the same utimes, to the bit: live mode computes from message utimes only.
  ASSERT_EQ(run.estimates.size(), batch_.size()) << run.base_output;
  double max_diff = 0.0;
  for (size_t i = 0; i < batch_.size(); ++i) {
    EXPECT_EQ(run.estimates[i].utime, batch_[i].utime) << "estimate " << i;
    for (int k = 0; k < 3; ++k) max_diff = std::max(max_diff, std::abs(run.estimates[i].pos[k] - batch_[i].pos[k]));
    for (int k = 0; k < 4; ++k)
      max_diff = std::max(max_diff, std::abs(run.estimates[i].orientation[k] - batch_[i].orientation[k]));
  }
  EXPECT_EQ(max_diff, 0.0);
  EXPECT_EQ(run.statuses.size(), batch_.size());
  std::printf("two hosts: %zu live estimates, max |live - batch| = %g\n", run.estimates.size(), max_diff);
}

TEST_F(TwoHostTest, TracksWithTenPercentPacketLossAndReportsTheLoss) {
  TwoHosts hosts("loss", 10);
  if (!hosts.ok()) GTEST_SKIP() << "cannot create network namespaces (needs root and 'ip netns'): " << hosts.message();
  const LiveRun run = runLive(hosts, "loss");
  ASSERT_EQ(run.player_exit, 0) << run.player_output << run.robot_output << run.base_output;
  // The filter (B) saw holes in every stream from A; the odometry on A gets the player's
  // multicast through loopback and saw none.
  const std::string base_gaps = gapsOf(run.base_output, "localize");
  EXPECT_EQ(gapsOf(run.robot_output, "odometry"), "none") << run.robot_output;
  // ... as it happened (rate-limited warnings in the module's output) and in its summary line.
  EXPECT_THAT(run.base_output, HasSubstr("[localize] warning: message loss: ~"));
  const int64_t lost_imu = lostOn(base_gaps, "IMU"), lost_odo = lostOn(base_gaps, "ODOMETRY");
  const int64_t lost_scan = lostOn(base_gaps, "SCAN");
  // 10 % of 1866 is 187 (binomial, σ ≈ 13); of 187 scans, 19 (σ ≈ 4).
  EXPECT_GT(lost_imu, 100) << base_gaps;
  EXPECT_LT(lost_imu, 300) << base_gaps;
  EXPECT_GT(lost_odo, 100) << base_gaps;
  EXPECT_LT(lost_odo, 300) << base_gaps;
  EXPECT_GT(lost_scan, 3) << base_gaps;
  EXPECT_LT(lost_scan, 60) << base_gaps;

  // Still tracking: estimates all along the walk, close to the ground truth.
  ASSERT_GT(run.estimates.size(), batch_.size() / 2) << run.base_output;
  double batch_max = 0.0, live_max = 0.0, live_sum = 0.0;
  for (const auto& e : batch_) batch_max = std::max(batch_max, xyError(e));
  for (const auto& e : run.estimates) {
    live_max = std::max(live_max, xyError(e));
    live_sum += xyError(e);
  }
  EXPECT_GT(run.estimates.back().utime, batch_.back().utime - 3'000'000);
  EXPECT_LT(live_max, 0.10);
  for (const auto& s : run.statuses) EXPECT_NE(s.mode, hmcl::localization_status_t::LOST);
  std::smatch summary;
  if (std::regex_search(run.base_output, summary, std::regex("\\[localize\\] in: [^\n]*")))
    std::printf("%s\n", summary.str().c_str());
  std::printf(
      "10%% loss: filter saw %s; %zu of %zu estimates recorded; xy error max %.3f m, mean %.3f m "
      "(batch without loss: max %.3f m)\n",
      base_gaps.c_str(), run.estimates.size(), batch_.size(), live_max, live_sum / run.estimates.size(), batch_max);
}

TEST_F(TwoHostTest, OneMachineReplayUnderTheLauncherEqualsTheBatchResult) {
  // config/launch/replay.yaml: recorder, odometry, filter and the player in one launcher on one
  // host (a namespace here, for the multicast); the player's end stops the others.
  TwoHosts hosts("replay", 0);
  if (!hosts.ok()) GTEST_SKIP() << "cannot create network namespaces (needs root and 'ip netns'): " << hosts.message();
  const std::string d = dir_.string();
  const std::string record = d + "/replay_result.lcmlog";
  Proc launcher(inNamespace(hosts.a(), 120,
                            {app("hmcl-launch"), std::string(HMCL_SOURCE_DIR) + "/config/launch/replay.yaml", "--set",
                             "LOG=" + d + "/batch.lcmlog", "--set", "MAP=" + d + "/office.bt", "--set", "INIT=" + init_,
                             "--set", "RECORD=" + record, "--set", "SPEED=" + std::to_string(kSpeed)}),
                d + "/replay_launch.txt");
  ASSERT_EQ(launcher.wait(100), 0) << launcher.output();
  const std::string output = launcher.output();
  EXPECT_THAT(output, HasSubstr("player ended (exit code 0)"));
  EXPECT_THAT(output, HasSubstr("player ended, stopping the others in 2.0 s"));
  EXPECT_THAT(output, HasSubstr("[localize] in: IMU 1866, JOINT_STATE 1866, ODOMETRY 1866, SCAN 187"));
  EXPECT_EQ(gapsOf(output, "localize"), "none") << output;
  const auto estimates = hmcl::readChannel<hmcl::pose_cov_t>(record, "POSE_ESTIMATE");
  ASSERT_EQ(estimates.size(), batch_.size()) << output;
  for (size_t i = 0; i < batch_.size(); ++i) {
    EXPECT_EQ(estimates[i].utime, batch_[i].utime);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(estimates[i].pos[k], batch_[i].pos[k]) << "estimate " << i;
  }
  // The recording has the inputs too, like batch mode's --out.
  EXPECT_EQ(hmcl::readChannel<hmcl::pose_t>(record, "GROUND_TRUTH").size(), truth_.size());
}

}  // namespace
