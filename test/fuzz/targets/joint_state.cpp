// joint_state_t bytes on JOINT_STATE through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int joint_state(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().joint_state, record);
  return 0;
}

}  // namespace hmcl::fuzz
