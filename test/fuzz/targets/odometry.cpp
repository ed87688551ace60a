// odometry_t bytes: on ODOMETRY into the localizer (pipeline.hpp) and in a result log into hmcl-eval.
#include "../eval_log.hpp"
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int odometry(const uint8_t* data, size_t size) {
  dispatchRecords(defaultChannels().odometry, data, size);
  return evaluateRecords(defaultChannels().odometry, data, size);
}

}  // namespace hmcl::fuzz
