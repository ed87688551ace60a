// hmcl-odometry end to end: a log of a synthetic walk in, ODOMETRY out, in batch mode and in live
// mode (LCM's file:// provider, and the real lcm-logplayer / lcm-logger over LCM's TCP provider,
// never multicast).
#include "synthetic_walk.hpp"

#include "hmcl/core/lcm_log.hpp"

#include <hmcl/foot_contact_t.hpp>
#include <hmcl/ins_t.hpp>
#include <hmcl/joint_state_t.hpp>
#include <hmcl/odometry_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using hmcl::kinematics::RobotConfig;
using hmcl::odometry::Support;

const std::string kApp = std::string(HMCL_BINARY_DIR) + "/apps/hmcl-odometry/hmcl-odometry";
const std::string kConfig = std::string(HMCL_SOURCE_DIR) + "/config/robots/nao/odometry.yaml";

// Starts a program with stdout and stderr into `output`.
pid_t spawn(const std::vector<std::string>& args, const std::string& output) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int waitExit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool waitFor(const std::function<bool()>& condition, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return condition();
}

bool portOpen(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  close(fd);
  return ok;
}

// Stops the helper processes a test started, also when an assertion ends the test early.
struct Children {
  std::vector<pid_t> pids;
  pid_t add(pid_t pid) {
    pids.push_back(pid);
    return pid;
  }
  void reaped(pid_t pid) { pids.erase(std::remove(pids.begin(), pids.end(), pid), pids.end()); }
  ~Children() {
    for (const pid_t pid : pids) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

bool onPath(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

class OdometryApp : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new RobotConfig(RobotConfig::fromConfig(hmcl::Config::load(kConfig)));
    const auto model = robot_->loadModel();
    walk_ = new std::vector<hmcl::test::WalkSample>(
        hmcl::test::simulateWalk(model, *robot_, hmcl::test::arc(1.0, M_PI / 4, 0.05), {}));
  }
  static void TearDownTestSuite() {
    delete walk_;
    delete robot_;
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hmcl_odometry_app_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    in_ = (dir_ / "in.lcmlog").string();
    writeLog(in_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Per sample: IMU, FOOT_CONTACT, JOINT_STATE, all stamped with the sample time.
  static void writeLog(const std::string& path, const std::function<void(hmcl::joint_state_t&, size_t)>& edit = {}) {
    hmcl::LogWriter log(path);
    for (size_t i = 0; i < walk_->size(); ++i) {
      const auto& s = (*walk_)[i];
      hmcl::ins_t imu{};
      imu.utime = s.utime;
      const Eigen::Quaterniond attitude(s.torso_in_world.linear());  // IMU frame parallel to the torso
      imu.quat[0] = attitude.w();
      imu.quat[1] = attitude.x();
      imu.quat[2] = attitude.y();
      imu.quat[3] = attitude.z();
      imu.accel[2] = 9.81;
      log.write("IMU", s.utime, imu);
      hmcl::foot_contact_t contact{};
      contact.utime = s.utime;
      contact.left_force = static_cast<float>(s.left_force_n);
      contact.right_force = static_cast<float>(s.right_force_n);
      contact.left_contact = s.left_force_n > 0;
      contact.right_contact = s.right_force_n > 0;
      log.write("FOOT_CONTACT", s.utime, contact);
      hmcl::joint_state_t js{};
      js.utime = s.utime;
      for (const auto& [name, value] : s.q) {
        js.joint_name.push_back(name);
        js.joint_position.push_back(static_cast<float>(value));
      }
      std::sort(js.joint_name.begin(), js.joint_name.end());
      js.joint_position.clear();
      for (const auto& name : js.joint_name) js.joint_position.push_back(static_cast<float>(s.q.at(name)));
      if (edit) edit(js, i);
      js.num_joints = static_cast<int16_t>(js.joint_name.size());
      js.joint_velocity.assign(js.joint_name.size(), 0.0f);
      js.joint_effort.assign(js.joint_name.size(), 0.0f);
      log.write("JOINT_STATE", s.utime, js);
    }
  }

  std::string runBatch(const std::string& in, const std::string& out, int expected_rc = 0) {
    const std::string output = (dir_ / "batch.txt").string();
    const pid_t pid = spawn({kApp, "--config", kConfig, "--log", in, "--out", out}, output);
    EXPECT_GT(pid, 0);
    EXPECT_EQ(waitExit(pid), expected_rc) << readFile(output);
    return readFile(output);
  }

  static void expectMatchesTruth(const std::vector<hmcl::odometry_t>& odo) {
    ASSERT_EQ(odo.size(), walk_->size());
    const Eigen::Isometry3d world_to_odom = walk_->front().left_sole_in_world.inverse();
    double worst_per_m = 0;
    for (size_t i = 0; i < odo.size(); ++i) {
      const auto& s = (*walk_)[i];
      ASSERT_EQ(odo[i].utime, s.utime);
      const Eigen::Vector3d truth = (world_to_odom * s.torso_in_world).translation();
      const Eigen::Vector3d pos(odo[i].pos[0], odo[i].pos[1], odo[i].pos[2]);
      worst_per_m = std::max(worst_per_m, (pos - truth).norm() / std::max(1.0, s.walked_m));
      ASSERT_EQ(odo[i].support, static_cast<int8_t>(s.support)) << "sample " << i;
      EXPECT_NEAR(odo[i].torso_height, 0.30, 1e-5);
    }
    std::cout << "float joint states through the app: worst torso error " << worst_per_m * 1e3 << " mm/m over "
              << walk_->back().walked_m << " m\n";
    EXPECT_LT(worst_per_m, 1e-3);
    EXPECT_GT(odo.back().step_count, 4);
  }

  static RobotConfig* robot_;
  static std::vector<hmcl::test::WalkSample>* walk_;
  fs::path dir_;
  std::string in_;
};
RobotConfig* OdometryApp::robot_ = nullptr;
std::vector<hmcl::test::WalkSample>* OdometryApp::walk_ = nullptr;

TEST_F(OdometryApp, BatchModeTurnsJointStatesIntoOdometry) {
  const std::string out = (dir_ / "out.lcmlog").string();
  const std::string err = runBatch(in_, out);
  const std::string n = std::to_string(walk_->size());
  EXPECT_THAT(err, HasSubstr("in: FOOT_CONTACT " + n + ", IMU " + n + ", JOINT_STATE " + n + "; out: ODOMETRY " + n));
  EXPECT_THAT(err, HasSubstr(n + " odometry, "));
  EXPECT_THAT(err, HasSubstr("joint states skipped: 0 unknown joints, 0 missing joints, 0 NaN/inf, 0 time backwards"));
  expectMatchesTruth(hmcl::readChannel<hmcl::odometry_t>(out, "ODOMETRY"));
}

TEST_F(OdometryApp, BadJointStatesAreSkippedNotFatal) {
  writeLog(in_, [](hmcl::joint_state_t& js, size_t i) {
    if (i == 100) js.joint_name[0] = "NoSuchJoint";
    if (i == 200) js.joint_position[3] = NAN;
    if (i == 300) js.utime -= 500000;  // backwards
    if (i == 400) {                     // a leg joint missing
      const auto it = std::find(js.joint_name.begin(), js.joint_name.end(), "RKneePitch");
      js.joint_position.erase(js.joint_position.begin() + (it - js.joint_name.begin()));
      js.joint_name.erase(it);
    }
  });
  const std::string out = (dir_ / "out.lcmlog").string();
  const std::string err = runBatch(in_, out);
  EXPECT_THAT(err, HasSubstr("joint states skipped: 1 unknown joints, 1 missing joints, 1 NaN/inf, 1 time backwards"));
  EXPECT_THAT(err, HasSubstr("unknown joints: NoSuchJoint at utime"));
  EXPECT_THAT(err, HasSubstr("missing joints: RKneePitch at utime"));
  const auto odo = hmcl::readChannel<hmcl::odometry_t>(out, "ODOMETRY");
  EXPECT_EQ(odo.size(), walk_->size() - 4);
  for (const auto& o : odo) {
    ASSERT_TRUE(std::isfinite(o.pos[0]) && std::isfinite(o.pos[1]) && std::isfinite(o.pos[2]));
  }
}

TEST_F(OdometryApp, StartupErrorsNameTheFileAndLink) {
  const std::string config = (dir_ / "bad.yaml").string();
  std::ofstream(config) << "include: " << std::string(HMCL_SOURCE_DIR) << "/config/robots/nao/robot.yaml\n"
                        << "robot:\n  left_sole_link: l_foot\n";
  const std::string output = (dir_ / "err.txt").string();
  pid_t pid = spawn({kApp, "--config", config, "--log", in_, "--out", (dir_ / "o.lcmlog").string()}, output);
  EXPECT_EQ(waitExit(pid), 1);
  EXPECT_THAT(readFile(output), HasSubstr("nao/nao.urdf' has no link 'l_foot' (robot.left_sole_link)"));

  std::ofstream(config) << "include: " << std::string(HMCL_SOURCE_DIR) << "/config/robots/nao/robot.yaml\n"
                        << "robot:\n  urdf: missing.urdf\n";
  pid = spawn({kApp, "--config", config, "--log", in_, "--out", (dir_ / "o.lcmlog").string()}, output);
  EXPECT_EQ(waitExit(pid), 1);
  EXPECT_THAT(readFile(output), HasSubstr("cannot read URDF file '" + (dir_ / "missing.urdf").string() + "'"));
}

bool sameOdometry(const std::vector<hmcl::odometry_t>& a, const std::vector<hmcl::odometry_t>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].utime != b[i].utime || a[i].support != b[i].support || a[i].step_count != b[i].step_count ||
        a[i].torso_height != b[i].torso_height)
      return false;
    for (int k = 0; k < 3; ++k) {
      if (a[i].pos[k] != b[i].pos[k]) return false;
    }
    for (int k = 0; k < 4; ++k) {
      if (a[i].orientation[k] != b[i].orientation[k]) return false;
    }
  }
  return true;
}

TEST_F(OdometryApp, LiveModeOnLcmFileProviderPublishesEveryEstimate) {
  const std::string batch_out = (dir_ / "batch.lcmlog").string();
  runBatch(in_, batch_out);
  // The process publishes into a file:// URL written by LCM; the input is played by the same provider.
  const std::string output = (dir_ / "live.txt").string();
  const pid_t pid = spawn({kApp, "--config", kConfig, "--lcm-url", "file://" + in_ + "?speed=0"}, output);
  ASSERT_EQ(waitExit(pid), 0) << readFile(output);
  EXPECT_THAT(readFile(output), HasSubstr("out: ODOMETRY " + std::to_string(walk_->size())));
}

TEST_F(OdometryApp, LiveModeDrivenByLcmLogplayerGivesTheBatchResult) {
  // lcm-logplayer and lcm-logger only speak LCM URLs; multicast is not allowed in tests, so they
  // meet hmcl-odometry on LCM's TCP provider (tcpq://), whose hub is lcm.jar's TCPService.
  const std::string jar = "/usr/share/java/lcm.jar";
  if (!onPath("lcm-logplayer") || !onPath("lcm-logger") || !onPath("java") || !fs::exists(jar)) {
    GTEST_SKIP() << "needs lcm-logplayer, lcm-logger, java and " << jar;
  }
  const std::string batch_out = (dir_ / "batch.lcmlog").string();
  runBatch(in_, batch_out);
  const auto batch = hmcl::readChannel<hmcl::odometry_t>(batch_out, "ODOMETRY");

  const int port = 20000 + getpid() % 20000;
  const std::string url = "tcpq://127.0.0.1:" + std::to_string(port);
  Children children;
  const pid_t hub =
      children.add(spawn({"java", "-cp", jar, "lcm.lcm.TCPService", std::to_string(port)}, (dir_ / "hub.txt").string()));
  ASSERT_GT(hub, 0);
  ASSERT_TRUE(waitFor([&] { return portOpen(port); }, 20)) << readFile((dir_ / "hub.txt").string());
  const std::string recorded = (dir_ / "recorded.lcmlog").string();
  const pid_t logger = children.add(spawn({"lcm-logger", "--lcm-url=" + url, "-c", "ODOMETRY", "-f", recorded},
                                          (dir_ / "logger.txt").string()));
  const std::string app_output = (dir_ / "app.txt").string();
  const pid_t app = children.add(spawn({kApp, "--config", kConfig, "--lcm-url", url}, app_output));
  ASSERT_TRUE(waitFor([&] { return readFile(app_output).find("live on") != std::string::npos; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // lcm-logger has no ready signal
  const pid_t player = spawn({"lcm-logplayer", "--speed=5", "--lcm-url=" + url, in_}, (dir_ / "player.txt").string());
  EXPECT_EQ(waitExit(player), 0) << readFile((dir_ / "player.txt").string());
  // lcm-logger flushes its file only as new messages come in (and at exit), so wait until what it has
  // written stops growing, then stop everyone: the logger writes the rest as it exits.
  size_t seen = 0;
  int quiet = 0;
  for (int i = 0; i < 200 && quiet < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const size_t n = fs::exists(recorded) ? hmcl::readChannel<hmcl::odometry_t>(recorded, "ODOMETRY").size() : 0;
    quiet = n == seen ? quiet + 1 : 0;
    seen = n;
  }
  kill(app, SIGINT);
  EXPECT_EQ(waitExit(app), 0) << readFile(app_output);
  children.reaped(app);
  kill(logger, SIGINT);
  waitExit(logger);
  children.reaped(logger);
  kill(hub, SIGTERM);
  waitExit(hub);
  children.reaped(hub);

  EXPECT_THAT(readFile(app_output), HasSubstr("out: ODOMETRY " + std::to_string(batch.size())));
  const auto live = hmcl::readChannel<hmcl::odometry_t>(recorded, "ODOMETRY");
  EXPECT_EQ(live.size(), batch.size());
  EXPECT_TRUE(sameOdometry(live, batch)) << "live ODOMETRY differs from batch ODOMETRY";
}

}  // namespace
