// pose_cov_t bytes: on INITIAL_POSE into the localizer (pipeline.hpp) and as POSE_ESTIMATE in a result
// log into hmcl-eval.
#include "../eval_log.hpp"
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int pose_cov(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().initial_pose, record);
  return evaluateRecords(pipeline.channels().pose_estimate, data, size);
}

}  // namespace hmcl::fuzz
