// ins_t bytes on IMU through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int ins(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().imu, record);
  return 0;
}

}  // namespace hmcl::fuzz
