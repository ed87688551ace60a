// Bytes as YAML configuration with includes: up to three files a.yaml, b.yaml, c.yaml (the input
// split at NUL bytes) in one directory, a.yaml loaded, then read by every parameter parser the apps
// use. hmcl::ConfigError is the only accepted failure.
#include "../harness.hpp"

#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/localization/filter_setup.hpp"
#include "hmcl/map/occupancy_map.hpp"
#include "hmcl/odometry/walking_odometry.hpp"

#include <algorithm>

namespace hmcl::fuzz {

int config(const uint8_t* data, size_t size) {
  const char* names[] = {"a.yaml", "b.yaml", "c.yaml"};
  const uint8_t* begin = data;
  const uint8_t* end = data + size;
  for (int k = 0; k < 3; ++k) {
    const uint8_t* cut = k < 2 ? std::find(begin, end, uint8_t(0)) : end;
    scratchFile(names[k], begin, static_cast<size_t>(cut - begin));
    begin = cut == end ? end : cut + 1;
  }
  try {
    const Config c = Config::load(scratchDir() + "/a.yaml");
    Channels::fromConfig(c);
    odometry::OdometryConfig::fromConfig(c);
    // filter:, motion:, sensors:, observation: as hmcl-localize reads them (terms on a one-cell map).
    static const map::OccupancyMap map = map::OccupancyMap::fromPoints({Eigen::Vector3f(0.05f, 0.05f, 0.05f)}, 0.1);
    localization::buildFilter(c, &map);
    if (c.has("localization.initial_pose")) c.getVector("localization.initial_pose", 6);
    if (c.has("robot.urdf")) c.getPath("robot.urdf");
    c.unknownKeys();
    c.requireAllKeysUsed();
  } catch (const ConfigError&) {
  }
  return 0;
}

}  // namespace hmcl::fuzz
