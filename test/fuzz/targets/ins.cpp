// ins_t bytes on IMU through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int ins(const uint8_t* data, size_t size) { return dispatchRecords(defaultChannels().imu, data, size); }

}  // namespace hmcl::fuzz
