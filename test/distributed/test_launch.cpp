// The launcher: launch files (hosts, URLs, variables, errors) and the supervisor (restart with
// back-off, giving up, stopping, output prefixes). Processes are small /bin/sh scripts.
#include "hmcl/core/config.hpp"
#include "hmcl/launch/launch_plan.hpp"
#include "hmcl/launch/supervisor.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

namespace {

namespace fs = std::filesystem;
using hmcl::launch::LaunchPlan;
using hmcl::launch::LoadOptions;
using hmcl::launch::Supervisor;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class LaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hmcl_launch_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cfg");
    std::ofstream(dir_ / "cfg" / "odo.yaml") << "a: 1\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) {
    const std::string path = (dir_ / "launch.yaml").string();
    std::ofstream(path) << text;
    return path;
  }
  // Runs a supervisor over `plan`, capturing what it prints.
  int supervise(const LaunchPlan& plan, std::string& out, std::string& err, double stop_after_s = -1) {
    char *out_buf = nullptr, *err_buf = nullptr;
    size_t out_size = 0, err_size = 0;
    FILE* out_file = open_memstream(&out_buf, &out_size);
    FILE* err_file = open_memstream(&err_buf, &err_size);
    int code = 0;
    {
      Supervisor supervisor(plan, out_file, err_file);
      std::thread stopper;
      if (stop_after_s >= 0) {
        stopper = std::thread([stop_after_s] {
          std::this_thread::sleep_for(std::chrono::duration<double>(stop_after_s));
          Supervisor::requestStop();
        });
      }
      code = supervisor.run();
      if (stopper.joinable()) stopper.join();
      exits_ = supervisor.exits();
    }
    std::fclose(out_file);
    std::fclose(err_file);
    out.assign(out_buf, out_size);
    err.assign(err_buf, err_size);
    std::free(out_buf);
    std::free(err_buf);
    return code;
  }
  static hmcl::launch::ModuleSpec shell(const std::string& name, const std::string& script) {
    hmcl::launch::ModuleSpec spec;
    spec.name = name;
    spec.argv = {"/bin/sh", "-c", script};
    return spec;
  }

  fs::path dir_;
  std::vector<hmcl::launch::ExitRecord> exits_;
};

TEST_F(LaunchTest, BuildsCommandLinesPerHost) {
  const std::string path = write(R"(
lcm_url: udpm://239.255.76.67:7667?ttl=1
hosts:
  robot:
  base: {lcm_url: "udpm://239.255.76.68:7667?ttl=1"}
modules:
  - {name: odometry, host: robot, program: hmcl-odometry, config: cfg/odo.yaml}
  - name: localize
    host: base
    program: /opt/hmcl/bin/hmcl-localize
    args: [--map, "${MAP}", --global]
    restart: always
  - {name: logger, host: robot, program: lcm-logger, args: [-f, "${LAUNCH_DIR}/out.lcmlog"], restart: never}
)");
  LoadOptions options;
  options.variables["MAP"] = "/data/office.bt";
  options.host = "robot";
  const LaunchPlan robot = hmcl::launch::loadLaunchPlan(path, options);
  ASSERT_EQ(robot.modules.size(), 2u);
  const std::string dir = fs::absolute(dir_).lexically_normal().string();
  EXPECT_THAT(robot.modules[0].argv, ElementsAre("hmcl-odometry", "--config", dir + "/cfg/odo.yaml",
                                                 "--lcm-url=udpm://239.255.76.67:7667?ttl=1"));
  EXPECT_EQ(robot.modules[0].env.at("LCM_DEFAULT_URL"), "udpm://239.255.76.67:7667?ttl=1");
  EXPECT_EQ(robot.modules[0].restart, hmcl::launch::RestartPolicy::kOnFailure);
  EXPECT_THAT(robot.modules[1].argv,
              ElementsAre("lcm-logger", "--lcm-url=udpm://239.255.76.67:7667?ttl=1", "-f", dir + "/out.lcmlog"));
  EXPECT_EQ(robot.modules[1].restart, hmcl::launch::RestartPolicy::kNever);

  options.host = "base";
  const LaunchPlan base = hmcl::launch::loadLaunchPlan(path, options);
  ASSERT_EQ(base.modules.size(), 1u);
  EXPECT_THAT(base.modules[0].argv,
              ElementsAre("/opt/hmcl/bin/hmcl-localize", "--lcm-url=udpm://239.255.76.68:7667?ttl=1", "--map",
                          "/data/office.bt", "--global"));
  EXPECT_EQ(base.modules[0].restart, hmcl::launch::RestartPolicy::kAlways);

  options.host = "";
  EXPECT_EQ(hmcl::launch::loadLaunchPlan(path, options).modules.size(), 3u);

  // ${MAP} belongs to the base's module: the robot need not define it.
  LoadOptions robot_only;
  robot_only.host = "robot";
  EXPECT_EQ(hmcl::launch::loadLaunchPlan(path, robot_only).modules.size(), 2u);
  robot_only.host = "";
  EXPECT_THROW(hmcl::launch::loadLaunchPlan(path, robot_only), hmcl::ConfigError);
}

TEST_F(LaunchTest, VariablesHaveDefaultsInTheFileThatSetOverrides) {
  const std::string path = write(R"(
variables: {SPEED: "1", LOG: run.lcmlog}
modules:
  - {name: player, program: lcm-logplayer, args: ["--speed=${SPEED}", "${LOG}"], pass_lcm_url: false}
)");
  LoadOptions options;
  EXPECT_THAT(hmcl::launch::loadLaunchPlan(path, options).modules[0].argv,
              ElementsAre("lcm-logplayer", "--speed=1", "run.lcmlog"));
  options.variables["SPEED"] = "4";
  EXPECT_THAT(hmcl::launch::loadLaunchPlan(path, options).modules[0].argv,
              ElementsAre("lcm-logplayer", "--speed=4", "run.lcmlog"));
}

TEST_F(LaunchTest, TheShippedLaunchFilesLoad) {
  LoadOptions options;
  options.variables = {{"MAP", "office.bt"}, {"INIT", "--global"}, {"RECORD", "out.lcmlog"}, {"LOG", "run.lcmlog"}};
  options.program_dirs = {std::string(HMCL_BINARY_DIR) + "/apps/hmcl-launch"};
  const std::string dir = std::string(HMCL_SOURCE_DIR) + "/config/launch/";
  options.host = "robot";
  const LaunchPlan robot = hmcl::launch::loadLaunchPlan(dir + "two_hosts.yaml", options);
  ASSERT_EQ(robot.modules.size(), 2u);
  EXPECT_EQ(fs::path(robot.modules[0].argv[0]).filename(), "hmcl-record");
  EXPECT_EQ(fs::path(robot.modules[1].argv[0]).filename(), "hmcl-odometry");
  EXPECT_EQ(robot.modules[1].argv[1], "--config");
  EXPECT_TRUE(fs::exists(robot.modules[1].argv[2]));
  options.host = "base";
  const LaunchPlan base = hmcl::launch::loadLaunchPlan(dir + "two_hosts.yaml", options);
  ASSERT_EQ(base.modules.size(), 1u);
  EXPECT_THAT(base.modules[0].argv, ::testing::Contains("--global"));
  options.host = "";
  const LaunchPlan replay = hmcl::launch::loadLaunchPlan(dir + "replay.yaml", options);
  ASSERT_EQ(replay.modules.size(), 4u);
  EXPECT_TRUE(replay.modules[3].stops_all);
  EXPECT_EQ(replay.modules[3].restart, hmcl::launch::RestartPolicy::kNever);
  EXPECT_THAT(replay.modules[3].argv, ::testing::Contains("--speed=1"));
  EXPECT_EQ(replay.modules[3].env.at("LCM_DEFAULT_URL"), "udpm://239.255.76.67:7667?ttl=0");
}

TEST_F(LaunchTest, FindsProgramsInTheBuildTreeLayout) {
  fs::create_directories(dir_ / "apps" / "hmcl-launch");
  fs::create_directories(dir_ / "apps" / "hmcl-odometry");
  const fs::path program = dir_ / "apps" / "hmcl-odometry" / "hmcl-odometry";
  std::ofstream(program) << "#!/bin/sh\n";
  fs::permissions(program, fs::perms::owner_all);
  EXPECT_EQ(hmcl::launch::findProgram("hmcl-odometry", {(dir_ / "apps" / "hmcl-launch").string()}),
            program.lexically_normal().string());
  EXPECT_EQ(hmcl::launch::findProgram("hmcl-nothing", {(dir_ / "apps" / "hmcl-launch").string()}), "");
}

TEST_F(LaunchTest, ErrorsNameFileLineAndKey) {
  auto errorOf = [&](const std::string& text, const std::string& host = "") {
    try {
      LoadOptions options;
      options.host = host;
      hmcl::launch::loadLaunchPlan(write(text), options);
    } catch (const hmcl::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(errorOf("modules:\n  - {name: a, program: x, restrat: never}\n"),
              HasSubstr("launch.yaml:2: key 'modules[0].restrat': unknown key"));
  EXPECT_THAT(errorOf("modules:\n  - {name: a, program: x, restart: sometimes}\n"),
              HasSubstr("launch.yaml:2: key 'modules[0].restart': expected one of never, on_failure, always"));
  EXPECT_THAT(errorOf("modules:\n  - name: a\n    program: x\n    args: [\"${NOPE_NOT_SET_ANYWHERE}\"]\n"),
              HasSubstr("undefined variable ${NOPE_NOT_SET_ANYWHERE} (define it with --set"));
  EXPECT_THAT(errorOf("modules:\n  - {name: a, program: x, config: missing.yaml}\n"), HasSubstr("no such file"));
  EXPECT_THAT(errorOf("hosts: {robot: }\nmodules:\n  - {name: a, host: robt, program: x}\n"),
              HasSubstr("key 'modules[0].host': host 'robt' is not listed under 'hosts'"));
  EXPECT_THAT(errorOf("hosts: {robot: }\nmodules:\n  - {name: a, host: robot, program: x}\n", "base"),
              HasSubstr("host 'base' is not listed"));
  EXPECT_THAT(errorOf("modules:\n  - {name: a, program: x}\n  - {name: a, program: y}\n"),
              HasSubstr("module name 'a' used twice"));
  EXPECT_THAT(errorOf("modules:\n  - {name: a, program: x}\nrestart: {max_backoff_s: -3}\n"),
              HasSubstr("launch.yaml:3: key 'restart.max_backoff_s': must lie in"));
  EXPECT_THAT(errorOf("modules: [\n"), HasSubstr("YAML syntax error"));
}

TEST_F(LaunchTest, RestartsACrashingModuleWithGrowingBackoffAndPrefixesItsOutput) {
  LaunchPlan plan;
  plan.file = "test";
  plan.restart.initial_backoff_s = 0.1;
  plan.restart.max_backoff_s = 0.25;
  // Crashes on its first three runs (counted in a file), then ends normally.
  const std::string counter = (dir_ / "runs").string();
  plan.modules.push_back(shell("flaky", "echo run >> " + counter + "; n=$(wc -l < " + counter +
                                            "); echo \"attempt $n\"; echo \"oops $n\" >&2; [ $n -ge 4 ]"));
  std::string out, err;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(supervise(plan, out, err), 0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_THAT(out, HasSubstr("[flaky] attempt 1\n"));
  EXPECT_THAT(out, HasSubstr("[flaky] attempt 4\n"));
  EXPECT_THAT(err, HasSubstr("[flaky] oops 3\n"));
  EXPECT_THAT(err, HasSubstr("flaky failed (exit code 1) after"));
  EXPECT_THAT(err, HasSubstr("restart 1 in 0.1 s"));
  EXPECT_THAT(err, HasSubstr("restart 2 in 0.2 s"));
  EXPECT_THAT(err, HasSubstr("restart 3 in 0.2 s"));  // 0.4 s capped at 0.25 s, printed %.1f
  EXPECT_THAT(err, HasSubstr("flaky ended (exit code 0)"));
  ASSERT_EQ(exits_.size(), 4u);
  EXPECT_EQ(exits_[0].exit_code, 1);
  EXPECT_EQ(exits_[3].exit_code, 0);
  EXPECT_GE(took, 0.1 + 0.2 + 0.25);
  EXPECT_LT(took, 5.0);
}

TEST_F(LaunchTest, GivesUpAfterMaxRestartsAndReportsFailure) {
  LaunchPlan plan;
  plan.file = "test";
  plan.restart.initial_backoff_s = 0.01;
  plan.restart.max_restarts = 2;
  plan.modules.push_back(shell("usr1", "kill -USR1 $$"));
  std::string out, err;
  EXPECT_EQ(supervise(plan, out, err), 1);
  ASSERT_EQ(exits_.size(), 3u);
  EXPECT_EQ(exits_[2].signal, SIGUSR1);
  EXPECT_THAT(err, HasSubstr("usr1 crashed (killed by signal 10"));
  EXPECT_THAT(err, HasSubstr("not restarted: 2 restarts used"));
  EXPECT_THAT(err, HasSubstr("at least one failed"));
}

TEST_F(LaunchTest, StopsEveryModuleOnRequestInReverseOrderKillingStubbornOnes) {
  LaunchPlan plan;
  plan.file = "test";
  plan.stop_timeout_s = 0.5;
  plan.modules.push_back(shell("first", "exec sleep 30"));
  plan.modules.push_back(shell("stubborn", "trap '' TERM; while :; do sleep 0.05; done"));
  plan.modules.push_back(shell("last", "trap 'echo bye; exit 0' TERM; while :; do sleep 0.05; done"));
  std::string out, err;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(supervise(plan, out, err, 0.5), 0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(took, 5.0);
  ASSERT_EQ(exits_.size(), 3u);
  EXPECT_EQ(exits_[0].module, "last");
  EXPECT_EQ(exits_[0].exit_code, 0);
  EXPECT_EQ(exits_[1].module, "stubborn");
  EXPECT_EQ(exits_[1].signal, SIGKILL);
  EXPECT_EQ(exits_[2].module, "first");
  EXPECT_EQ(exits_[2].signal, SIGTERM);
  for (const auto& e : exits_) EXPECT_TRUE(e.requested);
  EXPECT_THAT(out, HasSubstr("[last] bye"));
  EXPECT_THAT(err, HasSubstr("stubborn did not stop within 0.5 s; killing it"));
}

TEST_F(LaunchTest, AModuleThatStopsAllEndsTheRunAfterTheDelay) {
  LaunchPlan plan;
  plan.file = "test";
  plan.stop_all_delay_s = 0.3;
  auto player = shell("player", "sleep 0.2");
  player.stops_all = true;
  player.restart = hmcl::launch::RestartPolicy::kNever;
  plan.modules.push_back(shell("filter", "exec sleep 30"));
  plan.modules.push_back(player);
  std::string out, err;
  EXPECT_EQ(supervise(plan, out, err), 0);
  ASSERT_EQ(exits_.size(), 2u);
  EXPECT_EQ(exits_[0].module, "player");
  EXPECT_FALSE(exits_[0].requested);
  EXPECT_EQ(exits_[1].module, "filter");
  EXPECT_TRUE(exits_[1].requested);
  EXPECT_GE(exits_[1].run_s, 0.45);
  EXPECT_THAT(err, HasSubstr("player ended, stopping the others in 0.3 s"));
}

TEST_F(LaunchTest, ReportsAProgramThatCannotStart) {
  LaunchPlan plan;
  plan.file = "test";
  plan.restart.max_restarts = 0;
  hmcl::launch::ModuleSpec spec;
  spec.name = "ghost";
  spec.argv = {"hmcl-no-such-program"};
  plan.modules.push_back(spec);
  std::string out, err;
  EXPECT_EQ(supervise(plan, out, err), 1);
  EXPECT_THAT(err, HasSubstr("[ghost] cannot execute hmcl-no-such-program"));
  EXPECT_THAT(err, HasSubstr("exit code 127 (program not found or not executable?)"));
}

TEST_F(LaunchTest, PassesEnvironmentAndUrl) {
  LaunchPlan plan;
  plan.file = "test";
  auto spec = shell("env", "echo \"url=$LCM_DEFAULT_URL extra=$EXTRA\"");
  spec.env["LCM_DEFAULT_URL"] = "memq://";
  spec.env["EXTRA"] = "x y";
  plan.modules.push_back(spec);
  std::string out, err;
  EXPECT_EQ(supervise(plan, out, err), 0);
  EXPECT_THAT(out, HasSubstr("[env] url=memq:// extra=x y\n"));
}

}  // namespace
