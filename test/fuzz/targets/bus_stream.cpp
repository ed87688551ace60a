// A mixed stream: records [channel byte][u16 length][bytes] over every input channel, through the
// odometry module and the localizer at once (pipeline.hpp), so that state built by one channel
// (odometry, IMU, joints) meets the others (scans, initial poses).
#include "../pipeline.hpp"

namespace hmcl::fuzz {

int bus_stream(const uint8_t* data, size_t size) {
  Pipeline pipeline;
  for (const auto& [channel, record] : splitChannelRecords(data, size))
    pipeline.dispatch(pipeline.channelAt(channel), record);
  return 0;
}

}  // namespace hmcl::fuzz
