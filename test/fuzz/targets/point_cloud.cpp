// point_cloud_t bytes on DEPTH_POINTS through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int point_cloud(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().depth_points, record);
  return 0;
}

}  // namespace hmcl::fuzz
