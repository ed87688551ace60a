// A user's first hour (issue 14), through the real binaries: inputs are never destroyed, empty
// runs say what was missing, command-line flags win over files and conflict loudly, angles in
// degrees are caught, every app takes --set, hmcl-eval scores odometry alone, and the messages
// are honest (rounded figures, no liboctomap chatter, "started from a known pose").
#include "hmcl/core/lcm_log.hpp"

#include <hmcl/localization_status_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kSource = HMCL_SOURCE_DIR;
const std::string kApps = std::string(HMCL_BINARY_DIR) + "/apps";

std::string app(const std::string& name) { return kApps + "/" + name + "/" + name; }

struct Cmd {
  int rc;
  std::string output;  // stdout and stderr
};

Cmd run(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

std::string readFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Starts `command` through /bin/sh, stdout and stderr into `output`; the pid is the command's (exec).
pid_t spawnShell(const std::string& command, const fs::path& output) {
  std::vector<std::string> args = {"/bin/sh", "-c", "exec " + command + " > '" + output.string() + "' 2>&1"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  return posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ) == 0 ? pid : -1;
}

// Copies `in` to `out` keeping only the events `keep` accepts.
template <class Keep>
void filterLog(const std::string& in, const std::string& out, Keep keep) {
  hmcl::LogReader reader(in);
  hmcl::LogWriter writer(out);
  while (const lcm::LogEvent* e = reader.next())
    if (keep(e->channel)) writer.writeRaw(e->channel, e->timestamp, e->data, static_cast<int>(e->datalen));
}

class FirstHour : public ::testing::Test {
 protected:
  // One simulated 5 m walk with its odometry, shared by the tests of this process.
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("hmcl_first_hour_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const Cmd sim = run(app("hmcl-sim") + " --quiet --world " + kSource + "/config/worlds/office.yaml --path " +
                        kSource + "/config/paths/office_5m.yaml --seed 3 --out " + path("sensors.lcmlog") +
                        " --map-out " + path("office.bt"));
    ASSERT_EQ(sim.rc, 0) << sim.output;
    const Cmd odo = run(odometry("--log " + path("sensors.lcmlog") + " --out " + path("odo.lcmlog")));
    ASSERT_EQ(odo.rc, 0) << odo.output;
    const auto truth = hmcl::readChannel<hmcl::pose_t>(path("odo.lcmlog"), "GROUND_TRUTH");
    ASSERT_FALSE(truth.empty());
    const auto& t = truth.front();
    const double yaw = std::atan2(2 * (t.orientation[0] * t.orientation[3] + t.orientation[1] * t.orientation[2]),
                                  1 - 2 * (t.orientation[2] * t.orientation[2] + t.orientation[3] * t.orientation[3]));
    start_ = {t.pos[0], t.pos[1], t.pos[2], yaw};
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string path(const std::string& name) { return (dir_ / name).string(); }
  static std::string odometry(const std::string& args) {
    return app("hmcl-odometry") + " --config " + kSource + "/config/robots/nao/odometry.yaml " + args;
  }
  static std::string localize(const std::string& args, const std::string& config = "") {
    return app("hmcl-localize") + " --config " +
           (config.empty() ? kSource + "/config/localization/nao_laser.yaml" : config) + " --map " +
           path("office.bt") + " " + args;
  }
  // The true start pose as --initial-pose text, yaw in radians or in degrees.
  static std::string startPose(bool degrees = false) {
    std::ostringstream s;
    s.precision(10);
    s << start_[0] << "," << start_[1] << "," << start_[2] << ",0,0,";
    if (degrees) s << start_[3] * 180 / M_PI << "deg";
    else s << start_[3];
    return s.str();
  }
  // A short localization run: the first 400 events of the odometry log.
  static std::string shortLog() {
    const std::string out = path("odo_short.lcmlog");
    if (!fs::exists(out)) {
      hmcl::LogReader reader(path("odo.lcmlog"));
      hmcl::LogWriter writer(out);
      for (int k = 0; k < 1500; ++k)
        if (const lcm::LogEvent* e = reader.next())
          writer.writeRaw(e->channel, e->timestamp, e->data, static_cast<int>(e->datalen));
    }
    return out;
  }

  static inline fs::path dir_;
  static inline std::vector<double> start_;  // x, y, z, yaw
};

// ---- 1. Inputs are never destroyed ----------------------------------------------------------

TEST_F(FirstHour, EveryAppRefusesAnOutputThatIsItsInputAlsoThroughASymlink) {
  const std::string in = path("odo.lcmlog"), before = readFile(in);
  fs::create_symlink(in, path("odo_link.lcmlog"));
  const std::string link = path("odo_link.lcmlog");
  const std::vector<std::string> commands = {
      odometry("--log " + in + " --out " + link),
      localize("--global --log " + in + " --out " + in),
      localize("--global --log " + in + " --out " + path("office.bt")),
      app("hmcl-calibrate") + " --log " + in + " --out " + link,
      app("hmcl-eval") + " --log " + in + " --report " + path("rep") + " --append-csv " + link,
      app("hmcl-sim") + " --world " + path("world.yaml") + " --map-out " + path("world_link.yaml"),
  };
  fs::copy_file(kSource + "/config/worlds/office.yaml", path("world.yaml"));
  fs::create_symlink(path("world.yaml"), path("world_link.yaml"));
  const std::string world_before = readFile(path("world.yaml"));
  for (const auto& c : commands) {
    const Cmd r = run(c);
    EXPECT_EQ(r.rc, 4) << c << "\n" << r.output;  // hmcl::kExitRefused
    EXPECT_THAT(r.output, HasSubstr("is the same file as the input")) << c;
    EXPECT_THAT(r.output, HasSubstr("refusing to overwrite an input")) << c;
  }
  EXPECT_TRUE(readFile(in) == before) << "the input log changed";
  EXPECT_EQ(readFile(path("world.yaml")), world_before);
  EXPECT_GT(fs::file_size(path("office.bt")), 1000u);
}

TEST_F(FirstHour, AnInterruptedBatchRunLeavesTheOldOutputAndNoTemporaryFile) {
  const fs::path out_dir = dir_ / "interrupted";
  fs::create_directories(out_dir);
  const std::string out = (out_dir / "result.lcmlog").string();
  std::ofstream(out) << "the previous result";
  const std::string command = localize("--initial-pose " + startPose() + " --log " + path("odo.lcmlog") + " --out " + out);
  const pid_t pid = spawnShell(command, out_dir / "stderr.txt");
  ASSERT_GT(pid, 0);
  // Interrupt once the temporary output is being written.
  bool writing = false;
  for (int i = 0; i < 600 && !writing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& e : fs::directory_iterator(out_dir))
      writing = writing || e.path().filename().string().rfind(".result.tmp-", 0) == 0;
  }
  ASSERT_TRUE(writing) << readFile(out_dir / "stderr.txt");
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << readFile(out_dir / "stderr.txt");
  EXPECT_EQ(WEXITSTATUS(status), 130) << readFile(out_dir / "stderr.txt");
  EXPECT_THAT(readFile(out_dir / "stderr.txt"), HasSubstr("interrupted; " + out + " left as it was"));
  EXPECT_EQ(readFile(out), "the previous result");
  for (const auto& e : fs::directory_iterator(out_dir))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp-"))) << "temporary file left behind";
  // A finished run replaces the output.
  const Cmd r = run(localize("--initial-pose " + startPose() + " --log " + shortLog() + " --out " + out));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_FALSE(hmcl::readChannel<hmcl::pose_cov_t>(out, "POSE_ESTIMATE").empty());
}

// ---- 2. No silent empty runs ------------------------------------------------------------------

TEST_F(FirstHour, LocalizeSaysWhatIsMissingAndWhatToRun) {
  const Cmd no_odometry = run(localize("--global --log " + path("sensors.lcmlog") + " --out " + path("r1.lcmlog")));
  EXPECT_EQ(no_odometry.rc, 3) << no_odometry.output;  // hmcl::kExitUnusableInput
  EXPECT_THAT(no_odometry.output, HasSubstr("error: no ODOMETRY in " + path("sensors.lcmlog") +
                                            " — run hmcl-odometry first"));
  EXPECT_THAT(no_odometry.output, HasSubstr(path("r1.lcmlog") + " not written"));
  EXPECT_FALSE(fs::exists(path("r1.lcmlog")));

  filterLog(shortLog(), path("no_scan.lcmlog"), [](const std::string& c) { return c != "SCAN"; });
  const Cmd no_scan = run(localize("--global --log " + path("no_scan.lcmlog") + " --out " + path("r2.lcmlog")));
  EXPECT_EQ(no_scan.rc, 3) << no_scan.output;
  EXPECT_THAT(no_scan.output, HasSubstr("error: no SCAN in " + path("no_scan.lcmlog")));

  const Cmd no_pose = run(localize("--log " + shortLog() + " --out " + path("r3.lcmlog")));
  EXPECT_EQ(no_pose.rc, 3) << no_pose.output;
  EXPECT_THAT(no_pose.output, HasSubstr("error: no initial pose: give --initial-pose x,y,z,roll,pitch,yaw, --global"));
}

TEST_F(FirstHour, OdometryWithoutJointStatesIsAnError) {
  filterLog(shortLog(), path("scans_only.lcmlog"), [](const std::string& c) { return c == "SCAN"; });
  const Cmd r = run(odometry("--log " + path("scans_only.lcmlog") + " --out " + path("o.lcmlog")));
  EXPECT_EQ(r.rc, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: no JOINT_STATE in " + path("scans_only.lcmlog") +
                                  " — the odometry needs the joint encoders"));
}

TEST_F(FirstHour, AnInputThatIsNoLcmLogSaysSoInEveryApp) {
  std::ofstream(path("notes.lcmlog")) << "some notes, not a log\n";
  std::ofstream(path("empty.lcmlog"));
  std::ofstream(path("ten.lcmlog"), std::ios::binary) << readFile(path("odo.lcmlog")).substr(0, 10);
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"notes.lcmlog", "not an LCM log: it is a text file (starts with \"some notes, not a log\")"},
      {"empty.lcmlog", "the file is empty (0 bytes), not an LCM log"},
      {"ten.lcmlog", "10 bytes: too short for one LCM log event"}};
  for (const auto& [name, message] : inputs) {
    const std::string in = path(name);
    for (const std::string& c :
         {localize("--global --log " + in + " --out " + path("x.lcmlog")), odometry("--log " + in + " --out " + path("x.lcmlog")),
          app("hmcl-eval") + " --log " + in + " --report " + path("rep_x"),
          app("hmcl-calibrate") + " --log " + in + " --out " + path("x.yaml")}) {
      const Cmd r = run(c);
      EXPECT_EQ(r.rc, 3) << c << "\n" << r.output;
      EXPECT_THAT(r.output, HasSubstr(in + ": " + message)) << c;
    }
  }
}

// ---- 3. Command-line flags win over files; conflicting ones are errors ------------------------

TEST_F(FirstHour, GlobalWinsOverTheConfigsInitialPoseAndSaysSo) {
  // A config whose initial_pose is 3 m off: --global must not start there.
  std::ofstream(path("with_pose.yaml")) << "include: " << kSource << "/config/localization/nao_laser.yaml\n"
                                        << "localization:\n  initial_pose: [4.0, 1.0, 0.3, 0, 0, 0]\n";
  const Cmd r = run(localize("--global --log " + shortLog() + " --out " + path("g.lcmlog"), path("with_pose.yaml")));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--global: not starting from localization.initial_pose of " + path("with_pose.yaml")));
  const auto clouds = hmcl::readChannel<hmcl::particle_cloud_t>(path("g.lcmlog"), "PARTICLES");
  ASSERT_FALSE(clouds.empty());
  float lo = 1e9, hi = -1e9;  // the first cloud is the global spread over the office's floor
  for (const auto& p : clouds.front().pos) lo = std::min(lo, p[0]), hi = std::max(hi, p[0]);
  EXPECT_GT(hi - lo, 4.0f);

  // --initial-pose wins over the config's too.
  const Cmd pose = run(localize("--initial-pose " + startPose() + " --log " + shortLog() + " --out " + path("p.lcmlog"),
                                path("with_pose.yaml")));
  ASSERT_EQ(pose.rc, 0) << pose.output;
  const auto est = hmcl::readChannel<hmcl::pose_cov_t>(path("p.lcmlog"), "POSE_ESTIMATE");
  ASSERT_FALSE(est.empty());
  EXPECT_LT(std::hypot(est.front().pos[0] - start_[0], est.front().pos[1] - start_[1]), 0.1);

  // Two command-line sources for one setting: an error, exit code 2.
  for (const std::string& c :
       {localize("--global --set localization.initial_pose=[1,2,0,0,0,0] --log " + shortLog() + " --out " + path("c.lcmlog")),
        localize("--initial-pose " + startPose() + " --set 'localization.initial_pose=[1,2,0,0,0,0]' --log " + shortLog() +
                 " --out " + path("c.lcmlog")),
        localize("--global --initial-pose " + startPose() + " --log " + shortLog() + " --out " + path("c.lcmlog")),
        app("hmcl-eval") + " --log " + path("odo.lcmlog") + " --report " + path("rep_c") +
            " --convergence-xy 0.2 --set eval.convergence_xy=0.3",
        app("hmcl-calibrate") + " --log " + path("odo.lcmlog") + " --out " + path("c.yaml") +
            " --form planar --set calibration.fit.form=full",
        app("hmcl-sim") + " --world " + kSource + "/config/worlds/office.yaml --map-out " + path("c.bt") +
            " --map-resolution 0.1 --set sim.map.resolution=0.2"}) {
    const Cmd e = run(c);
    EXPECT_EQ(e.rc, 2) << c << "\n" << e.output;  // hmcl::kExitUsage
    EXPECT_THAT(e.output, ::testing::AnyOf(HasSubstr("conflict"), HasSubstr("set the same thing"),
                                           HasSubstr("excludes")))
        << c;
  }
}

// ---- 4. Degrees taken for radians ---------------------------------------------------------------

TEST_F(FirstHour, AnglesBeyondTwoPiAreRefusedWithAWordOnUnitsAndDegreesCanBeSaid) {
  const Cmd r = run(localize("--initial-pose 0.9,2.1,0.33,0,0,90 --log " + shortLog() + " --out " + path("d.lcmlog")));
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--initial-pose: yaw 90 is outside [-2π, 2π]: angles are in radians"));
  EXPECT_THAT(r.output, HasSubstr("90deg"));
  EXPECT_FALSE(fs::exists(path("d.lcmlog")));

  std::ofstream(path("deg_pose.yaml")) << "include: " << kSource << "/config/localization/nao_laser.yaml\n"
                                       << "localization:\n  initial_pose: [0.9, 2.1, 0.33, 0, 0, 90]\n";
  const Cmd c = run(localize("--log " + shortLog() + " --out " + path("d.lcmlog"), path("deg_pose.yaml")));
  EXPECT_NE(c.rc, 0) << c.output;
  EXPECT_THAT(c.output, HasSubstr(path("deg_pose.yaml") + ": key 'localization.initial_pose': yaw 90 is outside"));

  // The explicit degrees form gives the same start as radians.
  const Cmd rad = run(localize("--initial-pose " + startPose() + " --log " + shortLog() + " --out " + path("rad.lcmlog")));
  const Cmd deg = run(localize("--initial-pose " + startPose(true) + " --log " + shortLog() + " --out " + path("deg.lcmlog")));
  ASSERT_EQ(rad.rc, 0) << rad.output;
  ASSERT_EQ(deg.rc, 0) << deg.output;
  const auto a = hmcl::readChannel<hmcl::pose_cov_t>(path("rad.lcmlog"), "POSE_ESTIMATE");
  const auto b = hmcl::readChannel<hmcl::pose_cov_t>(path("deg.lcmlog"), "POSE_ESTIMATE");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  EXPECT_NEAR(a.back().pos[0], b.back().pos[0], 0.01);
  EXPECT_NEAR(a.back().pos[1], b.back().pos[1], 0.01);
}

// ---- 5. --set key=value in every app --------------------------------------------------------------

TEST_F(FirstHour, EveryAppTakesSetTypedAndCheckedLikeTheFile) {
  const Cmd loc = run(localize("--initial-pose " + startPose() + " --set filter.num_particles=123 --log " + shortLog() +
                               " --out " + path("s.lcmlog")));
  ASSERT_EQ(loc.rc, 0) << loc.output;
  const auto status = hmcl::readChannel<hmcl::localization_status_t>(path("s.lcmlog"), "LOCALIZATION_STATUS");
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.back().num_particles, 123);

  const Cmd bad = run(localize("--global --set filter.num_particles=0 --log " + shortLog() + " --out " + path("s.lcmlog")));
  EXPECT_EQ(bad.rc, 1);
  EXPECT_THAT(bad.output, HasSubstr("--set: key 'filter.num_particles': value 0 is out of range"));
  const Cmd typo = run(localize("--global --set filter.num_partcles=10 --log " + shortLog() + " --out " + path("s.lcmlog")));
  EXPECT_EQ(typo.rc, 1);
  EXPECT_THAT(typo.output, HasSubstr("--set: filter.num_partcles"));
  const Cmd malformed = run(localize("--global --set filter.num_particles --log " + shortLog() + " --out " + path("s.lcmlog")));
  EXPECT_EQ(malformed.rc, 2);
  EXPECT_THAT(malformed.output, HasSubstr("expected KEY=VALUE"));

  const Cmd odo = run(odometry("--set channels.odometry=ODO_TEST --log " + shortLog() + " --out " + path("so.lcmlog")));
  ASSERT_EQ(odo.rc, 0) << odo.output;
  EXPECT_THAT(odo.output, HasSubstr("out: ODO_TEST "));

  const Cmd sim = run(app("hmcl-sim") + " --world " + kSource + "/config/worlds/office.yaml --map-out " +
                      path("coarse.bt") + " --set sim.map.resolution=0.2");
  ASSERT_EQ(sim.rc, 0) << sim.output;
  EXPECT_THAT(sim.output, HasSubstr("leaves at 0.2 m"));

  const Cmd eval = run(app("hmcl-eval") + " --no-plots --log " + path("s.lcmlog") + " --report " + path("rep_s") +
                       " --set eval.convergence_xy=0.5");
  ASSERT_EQ(eval.rc, 0) << eval.output;
  EXPECT_THAT(eval.output, HasSubstr("xy < 50 cm"));

  const Cmd cal = run(app("hmcl-calibrate") + " --log " + path("odo.lcmlog") + " --out " + path("cal.yaml") +
                      " --set calibration.fit.form=diagonal");
  ASSERT_EQ(cal.rc, 0) << cal.output;
  EXPECT_THAT(readFile(path("cal.yaml")), HasSubstr("diagonal form"));
}

TEST_F(FirstHour, MapExportTakesSetAndNeverWritesOverItsMap) {
  const Cmd sim = run(app("hmcl-sim") + " --quiet --world " + kSource + "/config/worlds/office.yaml --cloud-out " +
                      path("office.pcd"));
  ASSERT_EQ(sim.rc, 0) << sim.output;
  const std::string exporter = app("hmcl-map-export") + " --map " + path("office.pcd") + " --out " + path("cells.ply");
  const Cmd coarse = run(exporter + " --set map.point_cloud_resolution=0.2");
  ASSERT_EQ(coarse.rc, 0) << coarse.output;
  EXPECT_THAT(coarse.output, HasSubstr(" occupied cells at 0.2 m from "));
  EXPECT_THAT(readFile(path("cells.ply")), HasSubstr("comment resolution 0.2\n"));
  const Cmd flag = run(exporter + " --point-cloud-resolution 0.1");
  ASSERT_EQ(flag.rc, 0) << flag.output;
  EXPECT_THAT(flag.output, HasSubstr(" occupied cells at 0.1 m from "));

  struct Refused {
    std::string args;
    int rc;
    std::string message;
  };
  for (const Refused& r : std::vector<Refused>{
           {"--set map.point_cloud_resolution=0", 1, "--set: key 'map.point_cloud_resolution': value 0 is out of range"},
           {"--set map.point_cloud_resolutoin=0.1", 1, "unknown config key"},
           {"--set map.point_cloud_resolution", 2, "expected KEY=VALUE"},
           {"--point-cloud-resolution 0.1 --set map.point_cloud_resolution=0.2", 2,
            "--point-cloud-resolution and --set map.point_cloud_resolution set the same thing"}}) {
    const Cmd bad = run(exporter + " " + r.args);
    EXPECT_EQ(bad.rc, r.rc) << r.args << "\n" << bad.output;
    EXPECT_THAT(bad.output, HasSubstr(r.message)) << r.args;
  }
  EXPECT_EQ(run(app("hmcl-map-export") + " --bogus").rc, 2);

  // An --out that is the map (also through a symlink) is refused and the map left as it was.
  const std::string map_bytes = readFile(path("office.pcd"));
  fs::remove(path("map_link.pcd"));
  fs::create_symlink(path("office.pcd"), path("map_link.pcd"));
  for (const std::string& out : {path("office.pcd"), path("map_link.pcd")}) {
    const Cmd over = run(app("hmcl-map-export") + " --map " + path("office.pcd") + " --out " + out);
    EXPECT_EQ(over.rc, 4) << over.output;
    EXPECT_THAT(over.output, HasSubstr("same file as the input"));
  }
  EXPECT_EQ(readFile(path("office.pcd")), map_bytes);
}

TEST_F(FirstHour, TheLauncherCallsABadCommandLineAUsageError) {
  std::ofstream(path("echo.yaml")) << "modules:\n  - {name: echo, program: /bin/echo, args: [\"${WORD}\"], restart: never}\n";
  const std::string launch = app("hmcl-launch") + " " + path("echo.yaml") + " --dry-run";
  const Cmd ok = run(launch + " --set WORD=hello");
  ASSERT_EQ(ok.rc, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("/bin/echo hello"));
  const Cmd malformed = run(launch + " --set WORD");
  EXPECT_EQ(malformed.rc, 2) << malformed.output;
  EXPECT_THAT(malformed.output, HasSubstr("--set 'WORD': expected NAME=VALUE"));
  const Cmd twice = run(launch + " --set WORD=a --set WORD=b");
  EXPECT_EQ(twice.rc, 2) << twice.output;
  EXPECT_THAT(twice.output, HasSubstr("--set WORD given twice with different values"));
  EXPECT_EQ(run(app("hmcl-launch")).rc, 2);  // the launch file missing
  EXPECT_EQ(run(app("hmcl-launch") + " " + path("echo.yaml") + " --bogus").rc, 2);
  EXPECT_EQ(run(app("hmcl-launch") + " --help").rc, 0);
}

// ---- 8. Ready, and what arrived too early -------------------------------------------------------

bool waitForText(const fs::path& file, const std::string& text, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (readFile(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST_F(FirstHour, ALiveModuleSaysWhenItIsReadyAndCountsWhatCameBefore) {
  // A replay started before the localizer: what arrives while it loads its map is counted in the
  // summary. LCM's TCP provider (its hub is lcm.jar's TCPService): tests never use multicast.
  const std::string jar = "/usr/share/java/lcm.jar";
  if (run("command -v lcm-logplayer && command -v java").rc != 0 || !fs::exists(jar))
    GTEST_SKIP() << "needs lcm-logplayer, java and " << jar;
  const int port = 20000 + (getpid() + 7) % 20000;
  const std::string url = "tcpq://127.0.0.1:" + std::to_string(port);
  const fs::path hub_out = dir_ / "hub.txt", player_out = dir_ / "player.txt", app_out = dir_ / "live.txt";
  const pid_t hub = spawnShell("java -cp " + jar + " lcm.lcm.TCPService " + std::to_string(port), hub_out);
  ASSERT_GT(hub, 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the hub has no ready line
  const pid_t player = spawnShell("lcm-logplayer --lcm-url=" + url + " " + path("odo.lcmlog"), player_out);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t localizer = spawnShell(localize("--initial-pose " + startPose() + " --lcm-url " + url), app_out);
  const bool ready = waitForText(app_out, "(ready: ", 60);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(localizer, SIGINT);
  waitpid(localizer, nullptr, 0);
  kill(player, SIGTERM);
  waitpid(player, nullptr, 0);
  kill(hub, SIGTERM);
  waitpid(hub, nullptr, 0);
  const std::string out = readFile(app_out);
  ASSERT_TRUE(ready) << out << readFile(hub_out) << readFile(player_out);
  EXPECT_THAT(out, HasSubstr("hmcl-localize: live on " + url + " (ready: 5 channels subscribed)"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("before ready \\(arrived while starting, not used\\): [^;]*IMU ([0-9]+)")))
      << out;
  EXPECT_GT(std::stoi(m[1].str()), 0) << out;
}

// ---- 11, 12, 13, 14: honest reports ------------------------------------------------------------------

TEST_F(FirstHour, EvalScoresOdometryAloneAsDriftPerMetre) {
  const Cmd r = run(app("hmcl-eval") + " --log " + path("odo.lcmlog") + " --report " + path("rep_odo"));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(odometry only: no POSE_ESTIMATE)"));
  EXPECT_THAT(r.output, HasSubstr("drift per metre walked: xy "));
  const YAML::Node s = YAML::LoadFile(path("rep_odo/summary.yaml"));
  const double distance = s["distance_m"].as<double>(), xy = s["final_error"]["xy"].as<double>();
  EXPECT_GT(distance, 4.0);
  EXPECT_GT(xy, 0.01);  // the sim's slip makes the kinematic odometry drift
  EXPECT_NEAR(s["xy_drift_per_m"].as<double>(), xy / distance, 1e-6);
  EXPECT_NEAR(s["yaw_drift_per_m"].as<double>(), std::abs(s["final_error"]["yaw"].as<double>()) / distance, 1e-6);
  EXPECT_LT(s["xy_drift_per_m"].as<double>(), 0.3);
}

TEST_F(FirstHour, SummariesAreRoundedQuietMeansQuietAndAKnownStartIsSaidSo) {
  const Cmd loc = run(localize("--initial-pose " + startPose() + " --log " + shortLog() + " --out " + path("k.lcmlog")));
  ASSERT_EQ(loc.rc, 0) << loc.output;
  EXPECT_TRUE(std::regex_search(loc.output, std::regex("filter updates \\(mean [0-9]+\\.[0-9] ms\\)"))) << loc.output;
  EXPECT_THAT(loc.output, Not(HasSubstr("Reading binary octree")));
  const Cmd quiet = run(app("hmcl-eval") + " -q --no-plots --map " + path("office.bt") + " --log " + path("k.lcmlog") +
                        " --report " + path("rep_k"));
  ASSERT_EQ(quiet.rc, 0) << quiet.output;
  EXPECT_EQ(quiet.output, "");
  const std::string summary = readFile(path("rep_k/summary.txt"));
  EXPECT_THAT(summary, HasSubstr("started from a known pose: xy < 10 cm from the first estimate to the end"));
  EXPECT_THAT(summary, Not(HasSubstr("converged (xy < 10 cm to the end) at 0.00 s")));
  // No binary-to-decimal noise like 48.350000000000001.
  EXPECT_FALSE(std::regex_search(readFile(path("rep_k/summary.yaml")), std::regex("\\.[0-9]*0000000[1-9]")));
}

TEST_F(FirstHour, TheSimManifestWritesShortestRoundTrippingDecimals) {
  const std::string text = readFile(path("sensors.yaml"));
  ASSERT_FALSE(text.empty());
  // No binary-to-decimal noise (0.050000000000000003, 48.350000000000001), no fixed 6 decimals (0.800000).
  EXPECT_FALSE(std::regex_search(text, std::regex("[0-9]\\.[0-9]*(0000000|9999999)[0-9]"))) << text;
  EXPECT_THAT(text, HasSubstr("\nduration_s: 48.35\n"));
  EXPECT_THAT(text, HasSubstr("    resolution: 0.05\n"));
  EXPECT_THAT(text, HasSubstr("LKneePitch=0.8 "));
  // ... and every number still reads back as the same double.
  const YAML::Node manifest = YAML::Load(text);
  EXPECT_EQ(manifest["duration_s"].as<double>(), 48.35);
  EXPECT_EQ(manifest["parameters"]["gait"]["step_length"].as<double>(), 0.1);
  const double ik_error = manifest["max_leg_ik_error_m"].as<double>();
  EXPECT_GT(ik_error, 0.0);
  EXPECT_LT(ik_error, 1e-6);
}

// The xrange widths of the particle panels in a report's gnuplot script.
std::vector<double> panelWidths(const std::string& script) {
  std::vector<double> widths;
  const std::regex range("set xrange \\[([-0-9.]+):([-0-9.]+)\\]");
  for (auto it = std::sregex_iterator(script.begin(), script.end(), range); it != std::sregex_iterator(); ++it)
    widths.push_back(std::stod((*it)[2].str()) - std::stod((*it)[1].str()));
  return widths;
}

TEST_F(FirstHour, TheParticlePlotZoomsOnTheCloudAndTellsAGlobalStartApart) {
  if (run("command -v gnuplot").rc != 0) GTEST_SKIP() << "needs gnuplot";
  // Tracking: the panels zoom on the cloud's 95 % ellipse (a few cm), with a scale bar.
  const Cmd loc = run(localize("--initial-pose " + startPose() + " --log " + shortLog() + " --out " + path("t.lcmlog")));
  ASSERT_EQ(loc.rc, 0) << loc.output;
  const Cmd track = run(app("hmcl-eval") + " -q --log " + path("t.lcmlog") + " --report " + path("rep_track"));
  ASSERT_EQ(track.rc, 0) << track.output;
  const std::string tracking = readFile(path("rep_track/gnuplot/particles.gp"));
  EXPECT_THAT(tracking, HasSubstr("title '95 % ellipse'"));
  EXPECT_THAT(tracking, HasSubstr(" cm' at "));  // the scale bar's label
  for (double w : panelWidths(tracking)) EXPECT_LT(w, 0.5) << tracking;

  // Global: the first panel is the initial spread, drawn without the (later) estimate.
  const Cmd global = run(localize("--global --log " + shortLog() + " --out " + path("global.lcmlog")));
  ASSERT_EQ(global.rc, 0) << global.output;
  const Cmd eval = run(app("hmcl-eval") + " -q --log " + path("global.lcmlog") + " --report " + path("rep_global"));
  ASSERT_EQ(eval.rc, 0) << eval.output;
  const std::string script = readFile(path("rep_global/gnuplot/particles.gp"));
  EXPECT_THAT(script, HasSubstr("set title 't = 0.0 s (before the first correction): 1000 particles"));
  EXPECT_EQ(readFile(path("rep_global/gnuplot/particles_0_estimate.dat")).find_first_of("0123456789"), std::string::npos);
  const std::vector<double> widths = panelWidths(script);
  ASSERT_GE(widths.size(), 2u);
  EXPECT_GT(widths.front(), 5.0);  // the spread over the office
  EXPECT_THAT(readFile(path("rep_global/summary.txt")), Not(HasSubstr("started from a known pose")));
}

TEST_F(FirstHour, CalibrateHelpAndReportSayWhatTheyMean) {
  const Cmd help = run(app("hmcl-calibrate") + " --help");
  EXPECT_EQ(help.rc, 0);
  EXPECT_THAT(help.output, HasSubstr("x'_t = x'_{t-1} + M u'_t"));
  const Cmd r = run(app("hmcl-calibrate") + " --log " + path("odo.lcmlog") + " --out " + path("cal2.yaml") +
                    " --report " + path("cal_report"));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(in-sample: fitted on it)"));
  const std::string md = readFile(path("cal_report/report.md"));
  EXPECT_THAT(md, HasSubstr("(in-sample) before"));
  EXPECT_THAT(md, Not(HasSubstr("x forward, y left")));
}

TEST_F(FirstHour, WhatTheTypicalSessionWritesInTheRepoRootIsIgnoredByGit) {
  if (run("git -C " + kSource + " rev-parse --git-dir").rc != 0) GTEST_SKIP() << "not a git checkout";
  const Cmd r = run("cd " + kSource + " && git check-ignore run.lcmlog odo.lcmlog result.lcmlog office.bt office.pcd " +
                    "run.yaml my_calibration.yaml report/summary.txt calib/report.md runs/session/run.lcmlog office_top.gp " +
                    "run.rrd cells.ply");  // hmcl-view --save, hmcl-map-export --out
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 13) << r.output;
}

TEST_F(FirstHour, TheLauncherCallsAFailedExitFailedNotCrashed) {
  std::ofstream(path("fails.yaml")) << "modules:\n  - {name: player, program: /bin/sh, args: [-c, \"exit 1\"], restart: never}\n";
  const Cmd r = run(app("hmcl-launch") + " " + path("fails.yaml"));
  EXPECT_THAT(r.output, HasSubstr("player failed (exit code 1)"));
  EXPECT_THAT(r.output, Not(HasSubstr("crashed")));
}

}  // namespace
