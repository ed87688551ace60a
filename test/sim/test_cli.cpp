// hmcl-sim as a command: logs, manifests, several runs, errors naming the file and key.
#include "sim_fixture.hpp"

#include "hmcl/core/lcm_log.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hmcl::sim {
namespace {

using testing::sourcePath;
using testing::tempPath;
using testing::writeTemp;

// Runs hmcl-sim with a config without the depth camera (faster); returns the exit status, stderr in *err.
int runSim(const std::string& args, std::string* err = nullptr) {
  const std::string config =
      writeTemp("cli_sim.yaml", "include: " + sourcePath("config/sim/default.yaml") + "\nsim:\n  robot_config: " +
                                    sourcePath("config/robots/nao/robot.yaml") + "\n  depth: {enabled: false}\n");
  const std::string err_file = tempPath("cli_stderr.txt");
  const std::string cmd = std::string(HMCL_BINARY_DIR) + "/apps/hmcl-sim/hmcl-sim --quiet --config " + config + " " +
                          args + " 2> " + err_file;
  const int status = std::system(cmd.c_str());
  if (err) {
    std::ifstream in(err_file);
    std::stringstream s;
    s << in.rdbuf();
    *err = s.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SimCli, WritesLogsManifestsAndMapsForSeveralRuns) {
  const std::string path =
      writeTemp("cli_path.yaml", "path:\n  start: {x: 0.9, y: 2.1}\n  segments:\n    - straight: 0.4\n");
  const std::string out = tempPath("cli_run.lcmlog"), bt = tempPath("cli_office.bt");
  for (const std::string& f : {tempPath("cli_run_00.lcmlog"), tempPath("cli_run_01.lcmlog"), bt})
    std::filesystem::remove(f);
  std::string err;
  ASSERT_EQ(runSim("--world " + sourcePath("config/worlds/office.yaml") + " --path " + path +
                       " --seed 7 --runs 2 --out " + out + " --map-out " + bt,
                   &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::file_size(bt) > 10000);
  for (int run = 0; run < 2; ++run) {
    const std::string log = tempPath("cli_run_0" + std::to_string(run) + ".lcmlog");
    ASSERT_TRUE(std::filesystem::exists(log)) << err;
    const YAML::Node manifest = YAML::LoadFile(tempPath("cli_run_0" + std::to_string(run) + ".yaml"));
    EXPECT_EQ(manifest["seed"].as<int>(), 7 + run);
    EXPECT_EQ(manifest["world"]["name"].as<std::string>(), "office");
    EXPECT_EQ(manifest["channels"]["SCAN"]["frame"].as<std::string>(), "laser_frame");
    EXPECT_FALSE(manifest["parameters"]["depth"]["enabled"].as<bool>());
    EXPECT_DOUBLE_EQ(manifest["parameters"]["slip"]["systematic"][0][0].as<double>(), -0.08);
    int64_t joint_states = 0;
    LogReader reader(log);
    while (const lcm::LogEvent* e = reader.next()) joint_states += e->channel == "JOINT_STATE";
    EXPECT_EQ(joint_states, manifest["channels"]["JOINT_STATE"]["messages"].as<int64_t>());
  }
  EXPECT_NE(std::filesystem::file_size(tempPath("cli_run_00.lcmlog")), 0u);
}

TEST(SimCli, ErrorsNameTheFileAndKeyAndExitNonZero) {
  const std::string bad =
      writeTemp("cli_bad_path.yaml", "path:\n  start: {x: 0.9, y: 2.1}\n  segments:\n    - strait: 1.0\n");
  std::string err;
  EXPECT_EQ(
      runSim("--world " + sourcePath("config/worlds/office.yaml") + " --path " + bad + " --out " + tempPath("x.lcmlog"),
             &err),
      1);
  EXPECT_NE(err.find("cli_bad_path.yaml:4"), std::string::npos) << err;
  EXPECT_NE(err.find("path.segments[0].strait"), std::string::npos) << err;
  // A path into the pillar.
  const std::string blocked =
      writeTemp("cli_blocked.yaml", "path:\n  start: {x: 5.0, y: 4.55}\n  segments:\n    - straight: 1.0\n");
  EXPECT_EQ(runSim("--world " + sourcePath("config/worlds/office.yaml") + " --path " + blocked + " --out " +
                       tempPath("x.lcmlog"),
                   &err),
            1);
  EXPECT_NE(err.find("cli_blocked.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("obstacle"), std::string::npos) << err;
}

}  // namespace
}  // namespace hmcl::sim
