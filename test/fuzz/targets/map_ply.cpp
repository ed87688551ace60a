// Bytes as a .ply map file through hmcl::map::OccupancyMap::load, as hmcl-localize and hmcl-eval load
// --map. hmcl::map::MapError is the only accepted failure.
#include "../harness.hpp"

#include "hmcl/map/occupancy_map.hpp"

namespace hmcl::fuzz {

int map_ply(const uint8_t* data, size_t size) {
  const std::string path = scratchFile("map.ply", data, size);
  try {
    const map::OccupancyMap map = map::OccupancyMap::load(path);
    if (map.occupiedPoints().empty()) __builtin_trap();  // load() promises a non-empty map
  } catch (const map::MapError&) {
  }
  return 0;
}

}  // namespace hmcl::fuzz
