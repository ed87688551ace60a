// hmcl-calibrate end to end on simulator logs (default slip): fitted on a calibration session
// (config/calibration/session_office.yaml) and a 5 m walk, tested on four other 5 m walks
// (the drift of one 5 m run is mostly chance once calibrated, so the criterion is on all four);
// unidentifiable turning; bad input. Logs come from hmcl-sim (without laser and depth camera, for speed) and
// hmcl-odometry, made once per test run.
#include "hmcl/core/config.hpp"
#include "hmcl/core/lcm_log.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

const std::string kBin = HMCL_BINARY_DIR "/apps/";
const std::string kSrc = HMCL_SOURCE_DIR "/";

struct RunResult {
  int exit_code;
  std::string output;  // stdout + stderr
};

RunResult run(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " > '" + log.string() + "' 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

// One simulated log; `odometry`: run through hmcl-odometry (else the log has JOINT_STATE only and
// hmcl-calibrate computes the odometry itself).
struct LogSpec {
  const char* path;
  int seed;
  bool odometry;
};
const std::map<std::string, LogSpec> kLogs = {
    {"fit_a", {"config/paths/office_5m.yaml", 1, true}},
    {"fit_b", {"config/calibration/session_office.yaml", 1, false}},
    {"held_a", {"config/paths/office_5m.yaml", 2, true}},
    {"held_b", {"config/paths/office_random_5m.yaml", 3, false}},
    {"held_c", {"config/paths/office_5m.yaml", 3, false}},
    {"held_d", {"config/paths/office_random_5m.yaml", 4, true}},
    {"turning", {"test/calibration/turn_in_place.yaml", 1, false}},
};

// ctest runs every test in its own process: each makes the logs it needs in its own folder.
class CalibrateApp : public ::testing::Test {
 protected:
  fs::path dir;

  void SetUp() override {
    for (const char* app : {"hmcl-sim/hmcl-sim", "hmcl-odometry/hmcl-odometry", "hmcl-calibrate/hmcl-calibrate"})
      if (!fs::exists(kBin + app)) GTEST_SKIP() << "not built: " << kBin << app;
    dir = fs::temp_directory_path() / ("hmcl_calibrate_app_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!dir.empty() && !::testing::Test::HasFailure()) fs::remove_all(dir);
  }

  // The log's path, simulating it first if needed.
  std::string log(const std::string& name) {
    const fs::path out = dir / (name + ".lcmlog");
    const auto spec = kLogs.find(name);
    if (fs::exists(out) || spec == kLogs.end()) return out.string();
    const LogSpec& l = spec->second;
    const fs::path raw = l.odometry ? dir / (name + "_raw.lcmlog") : out;
    const auto sim = run(kBin + "hmcl-sim/hmcl-sim --world " + kSrc + "config/worlds/office.yaml --path " + kSrc +
                             l.path + " --config " + kSrc + "test/calibration/sim_no_range_sensors.yaml --seed " +
                             std::to_string(l.seed) + " --quiet --out " + raw.string(),
                         dir / "sim.txt");
    EXPECT_EQ(sim.exit_code, 0) << sim.output;
    if (l.odometry) {
      const auto odo = run(kBin + "hmcl-odometry/hmcl-odometry --config " + kSrc +
                               "config/robots/nao/odometry.yaml --log " + raw.string() + " --out " + out.string(),
                           dir / "odometry.txt");
      EXPECT_EQ(odo.exit_code, 0) << odo.output;
    }
    return out.string();
  }
  RunResult calibrate(const std::string& args, const std::string& name) {
    return run(kBin + "hmcl-calibrate/hmcl-calibrate " + args, dir / (name + ".txt"));
  }
};

Eigen::Vector3d vec3(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }

TEST_F(CalibrateApp, HeldOutDriftPerMetreIsAtMostOneFifthOfTheUncalibrated) {
  const fs::path report = dir / "report";
  const auto r =
      calibrate("--log " + log("fit_a") + " --log " + log("fit_b") + " --holdout " + log("held_a") + " --holdout " +
                    log("held_b") + " --holdout " + log("held_c") + " --holdout " + log("held_d") + " --out " +
                    (dir / "calib.yaml").string() + " --report " + report.string(),
                "held_out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node y = YAML::LoadFile((report / "report.yaml").string());
  const YAML::Node before = y["held_out"]["before"], after = y["held_out"]["after"];
  const double xy_before = before["translation_drift_per_m"].as<double>();
  const double xy_after = after["translation_drift_per_m"].as<double>();
  const double yaw_before = vec3(before["drift_per_m"]).z(), yaw_after = vec3(after["drift_per_m"]).z();
  std::cout << "held out: drift per metre xy " << xy_before << " -> " << xy_after << ", yaw " << yaw_before << " -> "
            << yaw_after << " rad/m\n";
  EXPECT_GT(xy_before, 0.05);  // the default slip: 8 % short, 2 cm/m lateral, 3 deg/m
  EXPECT_LE(xy_after, 0.2 * xy_before);
  EXPECT_LE(yaw_after, 0.2 * yaw_before);
  // The sim's slip shortens forward steps by 8 %; the kinematic odometry adds little of its own.
  const Eigen::Vector3d m0(y["drift_matrix"][0][0].as<double>(), y["drift_matrix"][1][0].as<double>(),
                           y["drift_matrix"][2][0].as<double>());
  EXPECT_NEAR(m0.x(), 0.92, 0.02);
  EXPECT_NEAR(m0.y(), 0.02, 0.01);
  EXPECT_NEAR(m0.z(), 0.05236, 0.015);
  // The calibration session side-steps too: every column is identifiable; side steps slip 5 %.
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(y["identifiable_columns"][c].as<bool>()) << c;
  EXPECT_NEAR(y["drift_matrix"][1][1].as<double>(), 0.95, 0.03);
  // Report pieces: a plot per run, the Ceres summary, cross-validation over the two fitted logs.
  const char* names[] = {"fit_a", "fit_b", "held_a", "held_b", "held_c", "held_d"};
  ASSERT_EQ(y["runs"].size(), 6u);
  for (int i = 0; i < 6; ++i)
    EXPECT_GT(fs::file_size(report / ("trajectory_" + std::to_string(i) + "_" + names[i] + ".png")), 10000u)
        << names[i];
  EXPECT_NE(y["ceres"].as<std::string>().find("CONVERGENCE"), std::string::npos);
  EXPECT_TRUE(y["cross_validation"]);
  EXPECT_NE(r.output.find("no ODOMETRY; odometry computed from JOINT_STATE"), std::string::npos) << r.output;

  // The output has only the localization's motion: keys, with the report's values.
  const hmcl::Config calib = hmcl::Config::load((dir / "calib.yaml").string());
  const hmcl::Config motion = calib.section("motion");
  const Eigen::MatrixXd m = motion.getMatrix("drift_matrix", 3, 3);
  EXPECT_NEAR(m(0, 0), y["drift_matrix"][0][0].as<double>(), 1e-5);
  const Eigen::MatrixXd a = motion.getMatrix("noise_matrix", 3, 3);
  EXPECT_TRUE(a.allFinite());
  EXPECT_TRUE((a.array() >= 0).all());
  EXPECT_GT(a.maxCoeff(), 0.0);
  for (const char* key : {"z_noise_per_m", "roll_noise_per_m", "pitch_noise_per_m"}) {
    const double v = motion.get<double>(key);
    EXPECT_GT(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_NO_THROW(calib.requireAllKeysUsed());
}

TEST_F(CalibrateApp, TurningOnlyLogReportsTheTranslationEntriesUnidentifiable) {
  const fs::path report = dir / "turning_report";
  const auto r = calibrate(
      "--log " + log("turning") + " --out " + (dir / "turning.yaml").string() + " --report " + report.string(),
      "turning");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* entry : {"M[0][0] (x from dx)", "M[1][0] (y from dx)", "M[2][0] (yaw from dx)",
                            "M[0][1] (x from dy)", "M[1][1] (y from dy)", "M[2][1] (yaw from dy)"})
    EXPECT_NE(r.output.find(entry), std::string::npos) << entry << "\n" << r.output;
  const YAML::Node y = YAML::LoadFile((report / "report.yaml").string());
  EXPECT_FALSE(y["identifiable_columns"][0].as<bool>());
  EXPECT_FALSE(y["identifiable_columns"][1].as<bool>());
  EXPECT_TRUE(y["identifiable_columns"][2].as<bool>());
  EXPECT_EQ(y["unidentifiable_entries"].size(), 6u);
  // Held at identity; the yaw scale is still fitted (the sim turns 5 % short).
  const Eigen::MatrixXd m = hmcl::Config::load((dir / "turning.yaml").string()).getMatrix("motion.drift_matrix", 3, 3);
  EXPECT_TRUE(m.allFinite());
  EXPECT_EQ(m(0, 0), 1.0);
  EXPECT_EQ(m(1, 0), 0.0);
  EXPECT_EQ(m(1, 1), 1.0);
  EXPECT_NEAR(m(2, 2), 0.95, 0.02);
}

TEST_F(CalibrateApp, LogsWithoutGroundTruthOrOdometryAreClearErrors) {
  // Split one log into its ODOMETRY and its GROUND_TRUTH.
  const auto odometry = hmcl::readChannel<hmcl::odometry_t>(log("fit_a"), "ODOMETRY");
  const auto truth = hmcl::readChannel<hmcl::pose_t>(log("fit_a"), "GROUND_TRUTH");
  ASSERT_GT(odometry.size(), 1000u);
  ASSERT_GT(truth.size(), 1000u);
  {
    hmcl::LogWriter only_odometry(log("only_odometry")), only_truth(log("only_truth"));
    for (const auto& m : odometry) only_odometry.write("ODOMETRY", m.utime, m);
    for (const auto& m : truth) only_truth.write("GROUND_TRUTH", m.utime, m);
  }
  const auto no_truth = calibrate("--log " + log("only_odometry") + " --out " + (dir / "x.yaml").string(), "no_truth");
  EXPECT_EQ(no_truth.exit_code, 3);  // hmcl::kExitUnusableInput
  EXPECT_NE(no_truth.output.find("only_odometry.lcmlog: no GROUND_TRUTH (pose_t) messages"), std::string::npos)
      << no_truth.output;
  const auto no_odometry =
      calibrate("--log " + log("only_truth") + " --out " + (dir / "x.yaml").string(), "no_odometry");
  EXPECT_EQ(no_odometry.exit_code, 3);
  EXPECT_NE(no_odometry.output.find("only_truth.lcmlog: no ODOMETRY (odometry_t) and no JOINT_STATE"),
            std::string::npos)
      << no_odometry.output;
  EXPECT_FALSE(fs::exists(dir / "x.yaml"));
}

TEST_F(CalibrateApp, GroundTruthJumpsAreLeftOutAndTheResultStaysClose) {
  auto truth = hmcl::readChannel<hmcl::pose_t>(log("fit_a"), "GROUND_TRUTH");
  const auto odometry = hmcl::readChannel<hmcl::odometry_t>(log("fit_a"), "ODOMETRY");
  // The motion capture swaps markers twice for half a second: the torso appears 0.4 m away.
  for (size_t start : {truth.size() / 3, 2 * truth.size() / 3})
    for (size_t k = start; k < start + 50; ++k) truth[k].pos[0] += 0.4;
  {
    hmcl::LogWriter w(log("jumps"));
    size_t t = 0;
    for (const auto& m : odometry) {
      while (t < truth.size() && truth[t].utime <= m.utime) w.write("GROUND_TRUTH", truth[t].utime, truth[t]), ++t;
      w.write("ODOMETRY", m.utime, m);
    }
  }
  const auto clean = calibrate("--log " + log("fit_a") + " --out " + (dir / "clean.yaml").string(), "clean");
  const auto jumps = calibrate("--log " + log("jumps") + " --out " + (dir / "jumps.yaml").string(), "jumps");
  ASSERT_EQ(clean.exit_code, 0) << clean.output;
  ASSERT_EQ(jumps.exit_code, 0) << jumps.output;
  EXPECT_NE(jumps.output.find("4 increments left out as ground-truth jumps"), std::string::npos) << jumps.output;
  const Eigen::MatrixXd m_clean =
      hmcl::Config::load((dir / "clean.yaml").string()).getMatrix("motion.drift_matrix", 3, 3);
  const Eigen::MatrixXd m_jumps =
      hmcl::Config::load((dir / "jumps.yaml").string()).getMatrix("motion.drift_matrix", 3, 3);
  EXPECT_TRUE(m_jumps.allFinite());
  EXPECT_LT((m_clean - m_jumps).cwiseAbs().maxCoeff(), 0.01) << m_clean << "\n\n" << m_jumps;
}

TEST_F(CalibrateApp, TooLittleMotionIsAClearError) {
  const auto odometry = hmcl::readChannel<hmcl::odometry_t>(log("fit_a"), "ODOMETRY");
  const auto truth = hmcl::readChannel<hmcl::pose_t>(log("fit_a"), "GROUND_TRUTH");
  {
    hmcl::LogWriter w(log("short"));  // the first 2 s: standing, then one step
    for (const auto& m : truth)
      if (m.utime < truth.front().utime + 2000000) w.write("GROUND_TRUTH", m.utime, m);
    for (const auto& m : odometry)
      if (m.utime < truth.front().utime + 2000000) w.write("ODOMETRY", m.utime, m);
  }
  const auto r = calibrate("--log " + log("short") + " --out " + (dir / "short.yaml").string(), "short");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("increments with ground truth; need at least 10 to calibrate"), std::string::npos)
      << r.output;
}

}  // namespace

namespace {

// hmcl-localize runs with the calibrated motion model as written (config/localization/
// nao_laser_calibrated.yaml includes config/calibration/nao_sim.yaml) and tracks a 5 m walk.
TEST_F(CalibrateApp, LocalizationRunsWithTheCalibratedConfigUnchanged) {
  const std::string localize = kBin + "hmcl-localize/hmcl-localize";
  if (!fs::exists(localize)) GTEST_SKIP() << "not built: " << localize;
  const std::string raw = (dir / "laser.lcmlog").string(), odo = (dir / "laser_odo.lcmlog").string();
  const std::string map = (dir / "office.bt").string();
  const auto sim = run(kBin + "hmcl-sim/hmcl-sim --quiet --world " + kSrc + "config/worlds/office.yaml --path " + kSrc +
                           "config/paths/office_5m.yaml --seed 5 --out " + raw + " --map-out " + map,
                       dir / "sim.txt");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto o = run(kBin + "hmcl-odometry/hmcl-odometry --config " + kSrc + "config/robots/nao/odometry.yaml --log " +
                         raw + " --out " + odo,
                     dir / "odometry.txt");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto truth = hmcl::readChannel<hmcl::pose_t>(odo, "GROUND_TRUTH");
  ASSERT_FALSE(truth.empty());
  const auto& p = truth.front();
  const double yaw = std::atan2(2 * (p.orientation[0] * p.orientation[3] + p.orientation[1] * p.orientation[2]),
                                1 - 2 * (p.orientation[2] * p.orientation[2] + p.orientation[3] * p.orientation[3]));
  std::ostringstream init;
  init << p.pos[0] << "," << p.pos[1] << "," << p.pos[2] << ",0,0," << yaw;
  const std::string out = (dir / "localized.lcmlog").string();
  const auto r = run(localize + " --config " + kSrc + "config/localization/nao_laser_calibrated.yaml --map " + map +
                         " --log " + odo + " --out " + out + " --initial-pose " + init.str(),
                     dir / "localize.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The estimate at the end is close to the truth at that time.
  const auto estimates = hmcl::readChannel<hmcl::pose_cov_t>(out, "POSE_ESTIMATE");
  ASSERT_GT(estimates.size(), 20u) << r.output;
  const auto& e = estimates.back();
  const auto t = std::lower_bound(truth.begin(), truth.end(), e.utime,
                                  [](const hmcl::pose_t& a, int64_t u) { return a.utime < u; });
  ASSERT_NE(t, truth.end());
  EXPECT_LT(std::hypot(e.pos[0] - t->pos[0], e.pos[1] - t->pos[1]), 0.1) << r.output;
}

}  // namespace
