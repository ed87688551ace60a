// The core units behind issue 14: --set overrides, outputs that never destroy inputs, LCM log
// sniffing, LCM URLs with a receive buffer, data paths, and loss detection on a real recording.
#include "hmcl/core/bus.hpp"
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/data_paths.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/core/lcm_url.hpp"
#include "hmcl/core/log_sniff.hpp"
#include "hmcl/core/output_file.hpp"

#include <hmcl/odometry_t.hpp>
#include <hmcl/planar_lidar_t.hpp>
#include <hmcl/pose_t.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hmcl_first_hour_core_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

using ConfigOverrides = TempDir;

TEST_F(ConfigOverrides, SetValuesWinOverTheFileAndAreTypedAndCheckedLikeIt) {
  const std::string file = write("a.yaml", "filter:\n  num_particles: 500\n  name: x\nsensor: laser\n");
  const hmcl::Config c = hmcl::loadConfig(file, hmcl::parseOverrides({"filter.num_particles=1000", "pose=[1, 2, 3]"}));
  EXPECT_EQ(c.getInRange<int>("filter.num_particles", 1, 100000), 1000);
  EXPECT_EQ(c.get<std::string>("filter.name"), "x");  // the rest of the section still from the file
  EXPECT_EQ(c.getVector("pose", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(c.file(), file);  // messages about the config still name the file
  c.markUsed("sensor");
  EXPECT_NO_THROW(c.requireAllKeysUsed());

  const hmcl::Config bad = hmcl::loadConfig(file, hmcl::parseOverrides({"filter.num_particles=0"}));
  EXPECT_EQ(errorOf([&] { bad.getInRange<int>("filter.num_particles", 1, 100000); }),
            "--set: key 'filter.num_particles': value 0 is out of range [1, 100000]");
  const hmcl::Config word = hmcl::loadConfig(file, hmcl::parseOverrides({"filter.num_particles=many"}));
  EXPECT_EQ(errorOf([&] { word.getInRange<int>("filter.num_particles", 1, 100000); }),
            "--set: key 'filter.num_particles': expected an integer, got 'many'");
}

TEST_F(ConfigOverrides, AnUnknownKeyIsReportedAsFromTheCommandLine) {
  const std::string file = write("a.yaml", "filter: {num_particles: 500}\n");
  const hmcl::Config c = hmcl::loadConfig(file, hmcl::parseOverrides({"filter.num_partcles=10"}));
  c.get<int>("filter.num_particles");
  EXPECT_THAT(errorOf([&] { c.requireAllKeysUsed(); }), HasSubstr("\n  --set: filter.num_partcles"));
}

TEST_F(ConfigOverrides, MalformedOrConflictingAssignmentsAreErrors) {
  EXPECT_THAT(errorOf([] { hmcl::parseOverrides({"filter.num_particles"}); }), HasSubstr("expected KEY=VALUE"));
  EXPECT_THAT(errorOf([] { hmcl::parseOverrides({"filter..x=1"}); }), HasSubstr("is not a dotted config key"));
  EXPECT_THAT(errorOf([] { hmcl::parseOverrides({"a.b=1", "a.b=2"}); }),
              HasSubstr("--set a.b given twice with different values ('1' and '2')"));
  EXPECT_THAT(errorOf([] { hmcl::parseOverrides({"a=1", "a.b=2"}); }), HasSubstr("conflict"));
  EXPECT_EQ(hmcl::parseOverrides({"a.b=1", "a.b=1"}).size(), 1u);
  EXPECT_THAT(errorOf([] { hmcl::parseOverrides({"include=x.yaml"}); }), HasSubstr("include cannot be set"));
}

TEST_F(ConfigOverrides, WithoutAFileTheOverridesAreTheConfig) {
  const hmcl::Config c = hmcl::loadConfig("", hmcl::parseOverrides({"eval.convergence_xy=0.5"}));
  EXPECT_EQ(c.get<double>("eval.convergence_xy"), 0.5);
}

TEST_F(ConfigOverrides, AMissingIncludeNamesTheIncludingFile) {
  const std::string file = write("main.yaml", "include: [nowhere.yaml]\nx: 1\n");
  EXPECT_EQ(errorOf([&] { hmcl::Config::load(file); }),
            file + ":1: include 'nowhere.yaml': no such file " + (dir_ / "nowhere.yaml").string());
}

using OutputFiles = TempDir;

TEST_F(OutputFiles, AnOutputThatIsAnInputIsRefusedAlsoThroughSymlinksAndHardLinks) {
  const std::string in = write("in.lcmlog", "data");
  fs::create_symlink(in, dir_ / "link.lcmlog");
  fs::create_hard_link(in, dir_ / "hard.lcmlog");
  for (const std::string& out : {in, (dir_ / "link.lcmlog").string(), (dir_ / "hard.lcmlog").string(),
                                (dir_ / "." / "in.lcmlog").string()}) {
    try {
      hmcl::refuseOutputOverInputs(out, {"", in});
      ADD_FAILURE() << out << " was not refused";
    } catch (const hmcl::RefusedOutputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("is the same file as the input " + in)) << out;
    }
  }
  EXPECT_NO_THROW(hmcl::refuseOutputOverInputs((dir_ / "new.lcmlog").string(), {in}));
  EXPECT_NO_THROW(hmcl::refuseOutputOverInputs(write("other.lcmlog", "x"), {in}));
}

TEST_F(OutputFiles, TheTargetChangesOnlyOnCommit) {
  const std::string target = write("out.bt", "old");
  std::string temp;
  {
    hmcl::OutputFile file(target);
    temp = file.tempPath();
    EXPECT_EQ(fs::path(temp).parent_path(), dir_);
    EXPECT_EQ(fs::path(temp).extension(), ".bt");  // writers that go by the extension still work
    std::ofstream(temp) << "half";
  }  // no commit: a crash or an error
  EXPECT_FALSE(fs::exists(temp));
  std::ifstream in(target);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "old");
  {
    hmcl::OutputFile file(target);
    std::ofstream(file.tempPath()) << "new";
    file.commit();
  }
  std::ifstream again(target);
  again >> text;
  EXPECT_EQ(text, "new");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1);
  EXPECT_THAT(errorOf([&] { hmcl::OutputFile((dir_ / "no" / "x.lcmlog").string()); }),
              HasSubstr("the folder " + (dir_ / "no").string() + " does not exist"));
}

using LogSniffing = TempDir;

TEST_F(LogSniffing, TextEmptyAndTruncatedFilesAreNamedAsSuch) {
  EXPECT_THAT(errorOf([&] { hmcl::requireLcmLog(write("t.lcmlog", "hello world\nsecond line\n")); }),
              HasSubstr("t.lcmlog: not an LCM log: it is a text file (starts with \"hello world\")"));
  EXPECT_THAT(errorOf([&] { hmcl::requireLcmLog(write("e.lcmlog", "")); }),
              HasSubstr("e.lcmlog: the file is empty (0 bytes), not an LCM log"));
  EXPECT_THAT(errorOf([&] { hmcl::requireLcmLog(write("b.lcmlog", std::string("\x01\x02\x03\x04\x05", 5))); }),
              HasSubstr("does not start with LCM's sync word"));
  // A real log, and its first 10 bytes (made here: the test needs no data from ../shared).
  const std::string real = (dir_ / "one_event.lcmlog").string();
  {
    hmcl::LogWriter writer(real);
    const char payload[16] = {};
    writer.writeRaw("SCAN", 1000, payload, sizeof payload);
  }
  EXPECT_NO_THROW(hmcl::requireLcmLog(real));
  std::ifstream in(real, std::ios::binary);
  std::string ten(10, '\0');
  in.read(ten.data(), 10);
  EXPECT_THAT(errorOf([&] { hmcl::requireLcmLog(write("ten.lcmlog", ten)); }),
              HasSubstr("ten.lcmlog: 10 bytes: too short for one LCM log event"));
}

TEST(LcmUrl, MulticastGetsAReceiveBufferWithinTheKernelLimit) {
  const long max = hmcl::kernelReceiveBufferMax();
  const std::string expected = std::to_string(max > 0 ? std::min(8L << 20, max) : 8L << 20);
  EXPECT_EQ(hmcl::lcmUrlWithReceiveBuffer("udpm://239.255.76.67:7667?ttl=0"),
            "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=" + expected);
  EXPECT_EQ(hmcl::lcmUrlWithReceiveBuffer("udpm://239.255.76.67:7667"),
            "udpm://239.255.76.67:7667?recv_buf_size=" + expected);
  EXPECT_EQ(hmcl::lcmUrlWithReceiveBuffer("udpm://1.2.3.4:5?recv_buf_size=1000"), "udpm://1.2.3.4:5?recv_buf_size=1000");
  EXPECT_EQ(hmcl::lcmUrlWithReceiveBuffer("file:///tmp/x.lcmlog"), "file:///tmp/x.lcmlog");
  EXPECT_EQ(hmcl::lcmUrlWithReceiveBuffer("memq://"), "memq://");
}

TEST(DataPaths, TheBuildTreeFindsTheConfigsWithoutASourcePath) {
  // This test binary lives in BUILD/test/first_hour/: BUILD/share/hmcl is found above it.
  ::unsetenv("HMCL_DATA_DIR");
  EXPECT_EQ(fs::canonical(hmcl::dataDir()), fs::canonical(fs::path(HMCL_BINARY_DIR) / "share" / "hmcl"));
  EXPECT_TRUE(fs::exists(hmcl::dataFile("config/sim/default.yaml")));
  ::setenv("HMCL_DATA_DIR", "/nonexistent/hmcl", 1);
  EXPECT_THAT(errorOf([] { hmcl::dataDir(); }), HasSubstr("HMCL_DATA_DIR=/nonexistent/hmcl is not a folder"));
  ::unsetenv("HMCL_DATA_DIR");
}

TEST(LossDetection, TheRealFr079RecordingHasNoLoss) {
  // Scans logged only while the robot moved: intervals from 56 ms to 923 ms around a 235 ms
  // median. Nothing was lost; the detector must say so (it said "SCAN 115 (~189 lost)" before).
  const std::string log = std::string(HMCL_SHARED_DATA_DIR) + "/real/fr079_first500.lcmlog";
  if (!fs::exists(log)) GTEST_SKIP() << "real data " << log << " not present (../shared/data beside the project)";
  hmcl::Bus bus;
  int64_t scans = 0, odometry = 0, truth = 0;
  bus.subscribe<hmcl::planar_lidar_t>("SCAN", [&](const hmcl::planar_lidar_t&) { ++scans; });
  bus.subscribe<hmcl::odometry_t>("ODOMETRY", [&](const hmcl::odometry_t&) { ++odometry; });
  bus.subscribe<hmcl::pose_t>("GROUND_TRUTH", [&](const hmcl::pose_t&) { ++truth; });
  hmcl::LogReader reader(log);
  while (const lcm::LogEvent* e = reader.next()) bus.dispatch(e->channel, e->data, static_cast<int>(e->datalen));
  EXPECT_EQ(scans, 500);
  EXPECT_EQ(odometry, 510);
  EXPECT_EQ(truth, 500);
  EXPECT_EQ(hmcl::formatGaps(bus.gapCounters()), "none");
  for (const auto& [channel, counter] : bus.gapCounters()) EXPECT_EQ(counter.missing(), 0) << channel;
}

}  // namespace
