// odometry_t bytes: on ODOMETRY into the localizer (pipeline.hpp) and in a result log into hmcl-eval.
#include "../eval_log.hpp"
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int odometry(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const Bytes& record : splitRecords(data, size)) pipeline.dispatch(pipeline.channels().odometry, record);
  return evaluateRecords(pipeline.channels().odometry, data, size);
}

}  // namespace hmcl::fuzz
