// localization_status_t bytes on LOCALIZATION_STATUS in a result log, read and evaluated as hmcl-eval does (eval_log.hpp).
#include "../eval_log.hpp"
#include "../harness.hpp"

namespace hmcl::fuzz {

int localization_status(const uint8_t* data, size_t size) {
  return evaluateRecords(defaultChannels().localization_status, data, size);
}

}  // namespace hmcl::fuzz
