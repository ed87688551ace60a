// pose_cov_t bytes: on INITIAL_POSE into the localizer (pipeline.hpp) and as POSE_ESTIMATE in a result
// log into hmcl-eval.
#include "../eval_log.hpp"
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int pose_cov(const uint8_t* data, size_t size) {
  dispatchRecords(defaultChannels().initial_pose, data, size);
  return evaluateRecords(defaultChannels().pose_estimate, data, size);
}

}  // namespace hmcl::fuzz
