// planar_lidar_t bytes on SCAN through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int planar_lidar(const uint8_t* data, size_t size) { return dispatchRecords(defaultChannels().scan, data, size); }

}  // namespace hmcl::fuzz
