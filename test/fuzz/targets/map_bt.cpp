// Bytes as a .bt map file through hmcl::map::OccupancyMap::load (see harness.hpp, loadMap).
#include "../harness.hpp"

namespace hmcl::fuzz {

int map_bt(const uint8_t* data, size_t size) { return loadMap("bt", data, size); }

}  // namespace hmcl::fuzz
