// Every config error case names the file, the key and what was expected.
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using hmcl::Config;
using hmcl::ConfigError;
using ::testing::HasSubstr;

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hmcl_config_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  template <class F>
  std::string errorOf(F&& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no ConfigError thrown";
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(ConfigTest, ReadsTypedValuesAndSections) {
  const auto path = write("a.yaml",
                          "filter:\n"
                          "  num_particles: 500\n"
                          "  resample_threshold: 0.5\n"
                          "  model: endpoint\n"
                          "  enabled: true\n"
                          "  sigma: [0.1, 0.2, 0.3]\n"
                          "  M: [[1, 0, 0], [0, 1, 0], [0.1, 0, 1]]\n");
  const Config c = Config::load(path);
  EXPECT_EQ(c.get<int>("filter.num_particles"), 500);
  const Config f = c.section("filter");
  EXPECT_DOUBLE_EQ(f.get<double>("resample_threshold"), 0.5);
  EXPECT_EQ(f.get<std::string>("model"), "endpoint");
  EXPECT_TRUE(f.get<bool>("enabled"));
  EXPECT_EQ(f.get<int>("missing_but_defaulted", 7), 7);
  EXPECT_EQ(f.getVector("sigma", 3), (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_DOUBLE_EQ(f.getMatrix("M", 3, 3)(2, 0), 0.1);
  EXPECT_TRUE(c.unknownKeys().empty());
}

TEST_F(ConfigTest, MissingFile) {
  const auto path = (dir_ / "nope.yaml").string();
  EXPECT_EQ(errorOf([&] { Config::load(path); }), path + ": cannot open config file (no such file)");
}

// Found by fuzzing: a directory (given, or named by an include) made yaml-cpp's read throw
// std::ios_base::failure, which escaped as a crash.
TEST_F(ConfigTest, DirectoryIsAClearError) {
  std::filesystem::create_directories(dir_ / "sub");
  const std::string sub = (dir_ / "sub").string();
  EXPECT_EQ(errorOf([&] { Config::load(sub); }), sub + ": is a directory, not a config file");
  const auto path = write("a.yaml", "include: [sub]\n");
  EXPECT_EQ(errorOf([&] { Config::load(path); }),
            path + ":1: include 'sub': " + sub + " is a directory, not a file");
}

TEST_F(ConfigTest, SyntaxErrorNamesLine) {
  const auto path = write("bad.yaml", "a: 1\nb: [1, 2\n");
  EXPECT_THAT(errorOf([&] { Config::load(path); }), HasSubstr(path + ":3:1: YAML syntax error"));
}

TEST_F(ConfigTest, MissingKey) {
  const auto path = write("a.yaml", "filter:\n  num_particles: 10\n");
  const Config c = Config::load(path);
  EXPECT_EQ(errorOf([&] { c.section("filter").get<double>("sigma"); }),
            path + ": missing required key 'filter.sigma'");
}

TEST_F(ConfigTest, WrongType) {
  const auto path = write("a.yaml", "filter:\n  num_particles: lots\n  sigma: [1, 2]\n");
  const Config c = Config::load(path);
  EXPECT_EQ(errorOf([&] { c.get<int>("filter.num_particles"); }),
            path + ":2: key 'filter.num_particles': expected an integer, got 'lots'");
  EXPECT_EQ(errorOf([&] { c.get<double>("filter.sigma"); }),
            path + ":3: key 'filter.sigma': expected a number, got a list");
  EXPECT_EQ(errorOf([&] { c.getVector("filter.sigma", 3); }),
            path + ":3: key 'filter.sigma': expected 3 numbers, got 2");
}

TEST_F(ConfigTest, OutOfRange) {
  const auto path = write("a.yaml", "filter:\n  num_particles: 0\n  resample_threshold: 1.5\n");
  const Config c = Config::load(path);
  EXPECT_EQ(errorOf([&] { c.getInRange<int>("filter.num_particles", 1, 1000000); }),
            path + ":2: key 'filter.num_particles': value 0 is out of range [1, 1000000]");
  EXPECT_EQ(errorOf([&] { c.getInRange<double>("filter.resample_threshold", 0.0, 1.0); }),
            path + ":3: key 'filter.resample_threshold': value 1.5 is out of range [0, 1]");
}

TEST_F(ConfigTest, UnknownKeysAreReportedWithLine) {
  const auto path = write("a.yaml", "filter:\n  num_particles: 10\n  num_partciles: 20\nfitler:\n  x: 1\n");
  const Config c = Config::load(path);
  c.get<int>("filter.num_particles");
  EXPECT_EQ(c.unknownKeys(), (std::vector<std::string>{path + ":3: filter.num_partciles", path + ":4: fitler"}));
  EXPECT_EQ(errorOf([&] { c.requireAllKeysUsed(); }),
            "unknown config keys (misspelt or unused):\n  " + path + ":3: filter.num_partciles\n  " + path +
                ":4: fitler");
}

TEST_F(ConfigTest, ChoiceNotAllowed) {
  const auto path = write("a.yaml", "model: raycast\n");
  const Config c = Config::load(path);
  EXPECT_EQ(errorOf([&] { c.getChoice("model", {"endpoint", "raycasting"}, "endpoint"); }),
            path + ":1: key 'model': 'raycast' is not one of: endpoint, raycasting");
}

TEST_F(ConfigTest, IncludeLayersBelowAndResolvesPaths) {
  write("calib.yaml", "motion:\n  M: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  noise: 0.1\nmap: maps/office.bt\n");
  const auto path = write("main.yaml", "include: calib.yaml\nmotion:\n  noise: 0.2\n");
  const Config c = Config::load(path);
  EXPECT_DOUBLE_EQ(c.get<double>("motion.noise"), 0.2);  // the including file wins
  EXPECT_DOUBLE_EQ(c.getMatrix("motion.M", 3, 3)(1, 1), 1.0);
  EXPECT_EQ(c.getPath("map"), (dir_ / "maps/office.bt").string());
  EXPECT_TRUE(c.unknownKeys().empty());
}

TEST_F(ConfigTest, ChannelDefaultsAndOverrides) {
  const Config c = Config::fromString("channels:\n  scan: HEAD_SCAN\n");
  const hmcl::Channels ch = hmcl::Channels::fromConfig(c);
  EXPECT_EQ(ch.scan, "HEAD_SCAN");
  EXPECT_EQ(ch.joint_state, "JOINT_STATE");
  EXPECT_EQ(ch.ground_truth, "GROUND_TRUTH");
  EXPECT_EQ(ch.localization_status, "LOCALIZATION_STATUS");
  const Config typo = Config::fromString("channels:\n  skan: X\n");
  hmcl::Channels::fromConfig(typo);
  EXPECT_EQ(typo.unknownKeys(), (std::vector<std::string>{"<string>:2: channels.skan"}));
}

}  // namespace
