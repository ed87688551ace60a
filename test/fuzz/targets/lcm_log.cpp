// Bytes as an LCM log file: hmcl::LogReader as the batch runner uses it (every event into the
// modules, pipeline.hpp) and hmcl-eval's reading of the same file (eval_log.hpp).
#include "../eval_log.hpp"
#include "../pipeline.hpp"

#include "hmcl/core/lcm_log.hpp"

namespace hmcl::fuzz {

int lcm_log(const uint8_t* data, size_t size) {
  const std::string path = scratchFile("in.lcmlog", data, size);
  Pipeline pipeline;
  try {
    LogReader reader(path);
    while (const lcm::LogEvent* event = reader.next()) {
      pipeline.dispatch(event->channel, {static_cast<const uint8_t*>(event->data), static_cast<size_t>(event->datalen)});
      reader.position();
    }
    evaluateLog(path);
  } catch (const LogError&) {  // cannot be opened: the apps report it and exit 1
  }
  return 0;
}

}  // namespace hmcl::fuzz
