// Bytes as a .pcd map file through hmcl::map::OccupancyMap::load (see harness.hpp, loadMap).
#include "../harness.hpp"

namespace hmcl::fuzz {

int map_pcd(const uint8_t* data, size_t size) { return loadMap("pcd", data, size); }

}  // namespace hmcl::fuzz
