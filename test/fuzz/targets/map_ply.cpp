// Bytes as a .ply map file through hmcl::map::OccupancyMap::load (see harness.hpp, loadMap).
#include "../harness.hpp"

namespace hmcl::fuzz {

int map_ply(const uint8_t* data, size_t size) { return loadMap("ply", data, size); }

}  // namespace hmcl::fuzz
