// Replays every committed input of every fuzz harness (test/fuzz/corpus/<harness>/ and
// test/fuzz/crashers/<harness>/) through the same entry functions libFuzzer drives, built with the
// project's compiler. A crasher that crashes again, or an exception escaping a harness, fails here.
#include "harness.hpp"
#include "pipeline.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

namespace fs = std::filesystem;
using Entry = int (*)(const uint8_t*, size_t);

struct Harness {
  const char* name;
  Entry entry;
};

const std::vector<Harness>& harnesses() {
#define HMCL_FUZZ_ENTRY(name) {#name, &hmcl::fuzz::name},
  static const std::vector<Harness> all = {HMCL_FUZZ_TARGETS(HMCL_FUZZ_ENTRY)};
#undef HMCL_FUZZ_ENTRY
  return all;
}

std::vector<fs::path> inputsOf(const std::string& name, const char* kind) {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(HMCL_SOURCE_DIR) / "test/fuzz" / kind / name;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<uint8_t> readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class FuzzReplay : public ::testing::TestWithParam<Harness> {};

TEST_P(FuzzReplay, CorpusAndCrashersRunClean) {
  const Harness& h = GetParam();
  const auto corpus = inputsOf(h.name, "corpus");
  EXPECT_FALSE(corpus.empty()) << "no seed corpus in test/fuzz/corpus/" << h.name;
  auto files = corpus;
  const auto crashers = inputsOf(h.name, "crashers");
  files.insert(files.end(), crashers.begin(), crashers.end());
  for (const fs::path& file : files) {
    const std::vector<uint8_t> bytes = readFile(file);
    SCOPED_TRACE(file.string());
    EXPECT_NO_THROW(h.entry(bytes.data(), bytes.size()));
  }
}

// The mixed-stream seed must drive the whole chain (joint states -> odometry module -> ODOMETRY ->
// localizer updates), or fuzzing it would only ever reach the decoders.
TEST(FuzzHarness, BusStreamSeedReachesFilterUpdates) {
  const auto bytes = readFile(fs::path(HMCL_SOURCE_DIR) / "test/fuzz/corpus/bus_stream/walk");
  hmcl::fuzz::Pipeline pipeline;
  for (const auto& [channel, record] : hmcl::fuzz::splitChannelRecords(bytes.data(), bytes.size()))
    pipeline.dispatch(pipeline.channelAt(channel), record);
  EXPECT_GT(pipeline.updates(), 0);
  EXPECT_EQ(pipeline.rejected(), 0);
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzReplay, ::testing::ValuesIn(harnesses()),
                         [](const ::testing::TestParamInfo<Harness>& info) { return std::string(info.param.name); });

}  // namespace
