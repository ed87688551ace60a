// hmcl's fuzz harnesses: one entry function per input class, each `int(const uint8_t*, size_t)`.
// The same functions run under libFuzzer (scripts/fuzz.sh, HMCL_BUILD_FUZZERS=ON, clang) and in the
// gtest test_fuzz_replay (any compiler), which replays the committed corpus and crashers.
// A harness catches only the documented error of the API it drives (hmcl::ConfigError,
// hmcl::map::MapError, ...); anything else escaping, a crash or a sanitizer report is a finding.
#pragma once

#include "hmcl/core/channels.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

// X(name): every harness (as in harnesses.txt). Harness `name` lives in targets/name.cpp as hmcl::fuzz::name.
#define HMCL_FUZZ_TARGETS(X) \
  X(joint_state)             \
  X(ins)                     \
  X(foot_contact)            \
  X(planar_lidar)            \
  X(point_cloud)             \
  X(odometry)                \
  X(pose_cov)                \
  X(pose)                    \
  X(particle_cloud)          \
  X(localization_status)     \
  X(bus_stream)              \
  X(lcm_log)                 \
  X(config)                  \
  X(map_bt)                  \
  X(map_pcd)                 \
  X(map_ply)                 \
  X(tum)

namespace hmcl::fuzz {

#define HMCL_FUZZ_DECLARE(name) int name(const uint8_t* data, size_t size);
HMCL_FUZZ_TARGETS(HMCL_FUZZ_DECLARE)
#undef HMCL_FUZZ_DECLARE

struct Bytes {
  const uint8_t* data;
  size_t size;
};

// Splits an input into records: [u16 little-endian length][length bytes]...; a short tail is the last record.
std::vector<Bytes> splitRecords(const uint8_t* data, size_t size);
// The same with a leading channel byte per record: [u8 channel][u16 length][bytes]...
std::vector<std::pair<uint8_t, Bytes>> splitChannelRecords(const uint8_t* data, size_t size);

// Writes the bytes to a per-process scratch file with the given name (e.g. "map.bt"); returns its path.
std::string scratchFile(const std::string& name, const uint8_t* data, size_t size);
// A per-process scratch directory (created once, removed at exit).
const std::string& scratchDir();

// Bytes as a map file "map.<extension>" through hmcl::map::OccupancyMap::load, as hmcl-localize and
// hmcl-eval load --map; hmcl::map::MapError is the only accepted failure.
int loadMap(const std::string& extension, const uint8_t* data, size_t size);

// The default channel names (design.md).
const Channels& defaultChannels();

}  // namespace hmcl::fuzz
