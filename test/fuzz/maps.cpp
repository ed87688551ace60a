#include "harness.hpp"

#include "hmcl/map/occupancy_map.hpp"

namespace hmcl::fuzz {

int loadMap(const std::string& extension, const uint8_t* data, size_t size) {
  const std::string path = scratchFile("map." + extension, data, size);
  try {
    const map::OccupancyMap map = map::OccupancyMap::load(path);
    if (map.occupiedPoints().empty()) __builtin_trap();  // load() promises a non-empty map
  } catch (const map::MapError&) {
  }
  return 0;
}

}  // namespace hmcl::fuzz
