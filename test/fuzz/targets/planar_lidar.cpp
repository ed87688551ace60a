// planar_lidar_t bytes on SCAN through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int planar_lidar(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().scan, record);
  return 0;
}

}  // namespace hmcl::fuzz
