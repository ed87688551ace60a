// point_cloud_t bytes on DEPTH_POINTS through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int point_cloud(const uint8_t* data, size_t size) { return dispatchRecords(defaultChannels().depth_points, data, size); }

}  // namespace hmcl::fuzz
