// joint_state_t bytes on JOINT_STATE through the modules that subscribe it (see pipeline.hpp).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int joint_state(const uint8_t* data, size_t size) { return dispatchRecords(defaultChannels().joint_state, data, size); }

}  // namespace hmcl::fuzz
