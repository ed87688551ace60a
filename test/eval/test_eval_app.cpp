// hmcl-eval end to end: a result log written here (known errors) -> the app's files and summary.
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/eval/report.hpp"
#include "hmcl/eval/trajectory.hpp"

#include <hmcl/localization_status_t.hpp>
#include <hmcl/odometry_t.hpp>
#include <hmcl/particle_cloud_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using ::testing::HasSubstr;

constexpr int64_t kStart = 1700000000000000;

// The torso walks 1 m along x in 5 s at z = 0.33, yaw 0.3 rad. The estimate (10 Hz) is off by
// (0.03, 0.04, 0.02) m and 0.01 rad of yaw; odometry (100 Hz) over-reads the distance by 20 %.
Eigen::Isometry3d truthAt(double t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(1.0 + 0.2 * t, 2.0, 0.33);
  return p;
}

template <class Msg>
void setPose(Msg& m, const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.rotation());
  for (int i = 0; i < 3; ++i) m.pos[i] = p.translation()[i];
  m.orientation[0] = q.w(), m.orientation[1] = q.x(), m.orientation[2] = q.y(), m.orientation[3] = q.z();
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class EvalApp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("hmcl_eval_app_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    log_ = (dir_ / "result.lcmlog").string();
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  void writeLog(const std::string& truth_channel = "GROUND_TRUTH", bool with_truth = true) {
    hmcl::LogWriter log(log_);
    Eigen::Isometry3d odom_from_map = Eigen::Isometry3d::Identity();
    odom_from_map.linear() = Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    odom_from_map.translation() = Eigen::Vector3d(-3, 0.5, 0);
    for (int i = 0; i <= 500; ++i) {
      const int64_t utime = kStart + i * 10000;
      const double t = i * 0.01;
      if (with_truth) {
        hmcl::pose_t gt{};
        gt.utime = utime;
        setPose(gt, truthAt(t));
        log.write(truth_channel, utime, gt);
      }
      hmcl::odometry_t odo{};
      odo.utime = utime;
      setPose(odo, odom_from_map * truthAt(1.2 * t));
      odo.torso_height = 0.33;
      log.write("ODOMETRY", utime, odo);
      if (i % 10 == 0) {
        Eigen::Isometry3d est = truthAt(t);
        est.translation() += Eigen::Vector3d(0.03, 0.04, 0.02);
        est.linear() = est.linear() * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        hmcl::pose_cov_t pc{};
        pc.utime = utime;
        setPose(pc, est);
        log.write("POSE_ESTIMATE", utime, pc);
        hmcl::localization_status_t status{};
        status.utime = utime;
        status.num_particles = 50;
        status.effective_sample_size = 40;
        status.update_ms = 2.0f;
        status.mode = hmcl::localization_status_t::TRACKING;
        status.num_updates = i / 10 + 1;
        log.write("LOCALIZATION_STATUS", utime, status);
      }
      if (i % 100 == 0) {
        hmcl::particle_cloud_t cloud{};
        cloud.utime = utime;
        cloud.num_particles = 50;
        for (int k = 0; k < 50; ++k) {
          const Eigen::Isometry3d p = truthAt(t);
          cloud.pos.push_back({float(p.translation().x() + 0.01 * (k % 7 - 3)),
                               float(p.translation().y() + 0.01 * (k % 5 - 2)), float(p.translation().z())});
          const Eigen::Quaternionf q(Eigen::AngleAxisf(0.3f + 0.02f * (k % 3 - 1), Eigen::Vector3f::UnitZ()));
          cloud.orientation.push_back({q.w(), q.x(), q.y(), q.z()});
          cloud.log_weight.push_back(std::log(1.0f / 50));
        }
        log.write("PARTICLES", utime, cloud);
      }
      if (i == 250) {
        hmcl::pose_t unrelated{};
        log.write("SOMETHING_ELSE", utime, unrelated);
      }
    }
  }

  // Runs hmcl-eval with `args`; returns the exit code, stdout and stderr in out_/err_.
  int runEval(const std::string& args) {
    const std::string cmd = std::string(HMCL_EVAL_EXE) + " " + args + " > " + (dir_ / "stdout.txt").string() + " 2> " +
                            (dir_ / "stderr.txt").string();
    const int status = std::system(cmd.c_str());
    out_ = slurp(dir_ / "stdout.txt");
    err_ = slurp(dir_ / "stderr.txt");
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::filesystem::path dir_;
  std::string log_, out_, err_;
};

TEST_F(EvalApp, WritesCsvSummaryAndTumWithTheKnownErrors) {
  writeLog();
  const std::filesystem::path report = dir_ / "report";
  ASSERT_EQ(runEval("--log " + log_ + " --report " + report.string() + " --no-plots --label test-run"), 0) << err_;

  // errors.csv: a header and one row per estimate (t = 0, 0.1, ..., 5 s).
  std::ifstream csv(report / "errors.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 51);

  const YAML::Node s = YAML::LoadFile((report / "summary.yaml").string());
  EXPECT_EQ(s["label"].as<std::string>(), "test-run");
  EXPECT_THAT(s["command"].as<std::string>(), ::testing::EndsWith("hmcl-eval --log " + log_ + " --report " +
                                                                  report.string() + " --no-plots --label test-run"));
  EXPECT_EQ(s["estimates"]["matched"].as<int>(), 51);
  EXPECT_EQ(s["estimates"]["unmatched"].as<int>(), 0);
  EXPECT_NEAR(s["duration_s"].as<double>(), 5.0, 1e-9);
  EXPECT_NEAR(s["distance_m"].as<double>(), 1.0, 1e-6);
  EXPECT_NEAR(s["estimate"]["xy"]["mean"].as<double>(), 0.05, 1e-6);
  EXPECT_NEAR(s["estimate"]["xy"]["max"].as<double>(), 0.05, 1e-6);
  EXPECT_NEAR(s["estimate"]["z"]["rmse"].as<double>(), 0.02, 1e-6);
  EXPECT_NEAR(s["estimate"]["yaw"]["mean"].as<double>(), 0.01, 1e-6);
  EXPECT_NEAR(s["estimate"]["roll"]["max"].as<double>(), 0.0, 1e-6);
  // Odometry over-reads 0.2 m/s by 20 %: xy error 0.04 m/s · t, 0.2 m at 5 s, mean 0.1 m.
  EXPECT_TRUE(s["odometry"]["available"].as<bool>());
  EXPECT_EQ(s["odometry"]["alignment_utime"].as<int64_t>(), kStart);
  EXPECT_NEAR(s["odometry"]["errors"]["xy"]["max"].as<double>(), 0.2, 1e-6);
  EXPECT_NEAR(s["odometry"]["errors"]["xy"]["mean"].as<double>(), 0.1, 1e-6);
  EXPECT_NEAR(s["odometry"]["map_from_odom_xyz_rpy"][5].as<double>(), 1.0, 1e-9);
  EXPECT_TRUE(s["convergence"]["converged"].as<bool>());
  EXPECT_NEAR(s["convergence"]["time_s"].as<double>(), 0.0, 1e-9);
  EXPECT_EQ(s["filter"]["updates"].as<int>(), 51);
  EXPECT_EQ(s["filter"]["num_particles"].as<int>(), 50);
  EXPECT_NEAR(s["filter"]["update_ms"]["mean"].as<double>(), 2.0, 1e-6);
  EXPECT_EQ(s["filter"]["modes"]["TRACKING"].as<int>(), 51);
  EXPECT_EQ(s["particle_messages"].as<int>(), 6);

  // The TUM trajectories read back as what was logged.
  const auto estimate = hmcl::eval::readTum((report / "estimate.tum").string());
  ASSERT_EQ(estimate.size(), 51u);
  EXPECT_EQ(estimate[10].utime, kStart + 1000000);
  EXPECT_NEAR(estimate[10].position.x(), 1.0 + 0.2 + 0.03, 1e-9);
  const auto truth = hmcl::eval::readTum((report / "ground_truth.tum").string());
  EXPECT_EQ(truth.size(), 501u);
  const auto odometry = hmcl::eval::readTum((report / "odometry.tum").string());
  ASSERT_EQ(odometry.size(), 501u);
  EXPECT_NEAR(odometry[0].position.x(), 1.0, 1e-9);  // aligned to the map at the start
  EXPECT_NEAR(odometry[500].position.x(), 1.0 + 0.2 * 6.0, 1e-9);
  EXPECT_NEAR(odometry[500].position.y(), 2.0, 1e-9);

  // The one-screen summary on stdout.
  EXPECT_THAT(out_, HasSubstr("51 estimates matched to ground truth"));
  EXPECT_THAT(out_, HasSubstr("xy [cm]     "));
  EXPECT_THAT(out_, HasSubstr("5.00 ±  0.00"));
  // Below the threshold from the first estimate on, not a global start: said as such (issue 14).
  EXPECT_THAT(out_, HasSubstr("started from a known pose: xy < 10 cm from the first estimate to the end"));
  EXPECT_EQ(slurp(report / "summary.txt") + "  in " + report.string() + "\n", out_);
}

TEST_F(EvalApp, DrawsPngPlotsWithGnuplot) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed (gnuplot-nox)";
  writeLog();
  const std::filesystem::path report = dir_ / "report";
  ASSERT_EQ(runEval("--log " + log_ + " --report " + report.string() + " --quiet --snapshots 3"), 0) << err_;
  EXPECT_EQ(out_, "");
  for (const char* png : {"trajectory.png", "errors.png", "particles.png"}) {
    const std::string bytes = slurp(report / png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  EXPECT_TRUE(std::filesystem::exists(report / "gnuplot" / "errors.gp"));
  EXPECT_TRUE(std::filesystem::exists(report / "gnuplot" / "particles_2.dat"));
  EXPECT_FALSE(std::filesystem::exists(report / "gnuplot" / "particles_3.dat"));
}

TEST_F(EvalApp, DrawsTheFloorPlanOfARealOctoMap) {
  const std::string map = std::string(HMCL_SHARED_DATA_DIR) + "/maps/geb079.bt";
  if (!std::filesystem::exists(map)) GTEST_SKIP() << "shared map " << map << " not present";
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot not installed (gnuplot-nox)";
  writeLog();
  const std::filesystem::path report = dir_ / "report";
  ASSERT_EQ(runEval("--log " + log_ + " --map " + map + " --report " + report.string() + " --quiet"), 0) << err_;
  // Occupied cells 0.1-2 m above the floor inside the view around the walk.
  std::ifstream floor(report / "gnuplot" / "floor.dat");
  std::string line;
  int cells = 0;
  while (std::getline(floor, line)) cells += line.rfind("NaN", 0) == 0 ? 0 : 1;
  EXPECT_GT(cells, 10);
  EXPECT_EQ(YAML::LoadFile((report / "summary.yaml").string())["map"].as<std::string>(), map);
}

TEST_F(EvalApp, ChannelsComeFromTheConfig) {
  writeLog("MOCAP");
  const std::string config = (dir_ / "eval.yaml").string();
  std::ofstream(config) << "channels:\n  ground_truth: MOCAP\neval:\n  convergence_xy: 0.04\n";
  ASSERT_EQ(runEval("--log " + log_ + " --report " + (dir_ / "r").string() + " --no-plots --config " + config), 0)
      << err_;
  const YAML::Node s = YAML::LoadFile((dir_ / "r" / "summary.yaml").string());
  EXPECT_EQ(s["estimates"]["matched"].as<int>(), 51);
  EXPECT_FALSE(s["convergence"]["converged"].as<bool>());  // 5 cm never below 4 cm
  EXPECT_NEAR(s["convergence"]["threshold_xy"].as<double>(), 0.04, 1e-12);
  // The command line wins over the config.
  ASSERT_EQ(runEval("--log " + log_ + " --report " + (dir_ / "r").string() + " --no-plots --config " + config +
                    " --convergence-xy 0.06"),
            0)
      << err_;
  EXPECT_TRUE(YAML::LoadFile((dir_ / "r" / "summary.yaml").string())["convergence"]["converged"].as<bool>());
}

TEST_F(EvalApp, AppendsOneCsvLinePerRunForExperimentTables) {
  writeLog();
  const std::string table = (dir_ / "runs.csv").string();
  for (const char* label : {"first", "second, with comma"})
    ASSERT_EQ(runEval("--log " + log_ + " --report " + (dir_ / "r").string() + " -q --no-plots --append-csv " + table +
                      " --label '" + label + "'"),
              0)
        << err_;
  std::ifstream in(table);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], hmcl::eval::runCsvHeader());
  EXPECT_THAT(lines[0], ::testing::StartsWith("label,log,matched,unmatched,duration_s,distance_m,est_xy_mean,"));
  EXPECT_THAT(lines[1], ::testing::StartsWith("first," + log_ + ",51,0,5,1,0.05,"));
  EXPECT_THAT(lines[2], ::testing::StartsWith("\"second, with comma\"," + log_ + ",51,"));
  // updates, update_ms mean and max, particles; within 0.3 m, median xy, LOST while within;
  // truth in the 95 % xy ellipse and yaw interval (the log's covariances are 0: degenerate, outside),
  // no NEES (no non-degenerate covariance).
  EXPECT_THAT(lines[2], ::testing::EndsWith(",51,2,2,50,1,0.05,0,0,0,,"));
  // As many fields as header columns (the label's comma is quoted).
  EXPECT_EQ(std::count(lines[1].begin(), lines[1].end(), ','), std::count(lines[0].begin(), lines[0].end(), ','));
}

TEST_F(EvalApp, NamesTheMissingChannelAndTheLog) {
  writeLog("GROUND_TRUTH", /*with_truth=*/false);
  EXPECT_EQ(runEval("--log " + log_ + " --report " + (dir_ / "r").string() + " --no-plots"), 3);  // kExitUnusableInput
  EXPECT_THAT(err_, HasSubstr("no GROUND_TRUTH messages in " + log_));
  EXPECT_THAT(err_, HasSubstr("ODOMETRY (501)"));
}

TEST_F(EvalApp, RejectsUnknownEvalKeys) {
  writeLog();
  const std::string config = (dir_ / "eval.yaml").string();
  std::ofstream(config) << "eval:\n  convergence_xyz: 0.04\n";
  EXPECT_EQ(runEval("--log " + log_ + " --report " + (dir_ / "r").string() + " --no-plots --config " + config), 1);
  EXPECT_THAT(err_, HasSubstr("convergence_xyz"));
}

}  // namespace
