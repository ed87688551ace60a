// particle_cloud_t bytes on PARTICLES in a result log, read and evaluated as hmcl-eval does (eval_log.hpp).
#include "../eval_log.hpp"
#include "../harness.hpp"

namespace hmcl::fuzz {

int particle_cloud(const uint8_t* data, size_t size) {
  return evaluateRecords(defaultChannels().particles, data, size);
}

}  // namespace hmcl::fuzz
