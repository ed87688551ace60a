// pose_t bytes on GROUND_TRUTH in a result log, read and evaluated as hmcl-eval does (eval_log.hpp).
#include "../eval_log.hpp"
#include "../harness.hpp"

namespace hmcl::fuzz {

int pose(const uint8_t* data, size_t size) {
  return evaluateRecords(defaultChannels().ground_truth, data, size);
}

}  // namespace hmcl::fuzz
