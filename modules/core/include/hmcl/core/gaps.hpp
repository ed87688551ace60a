// Message loss seen by a receiver, from gaps in the utime of a periodic channel.
//
// LCM's C++ API does not expose UDP sequence numbers, and a lost datagram leaves no trace but a
// hole in the stream. Every hmcl message starts with its sensor utime, so a message arriving more
// than `gap_factor` × the channel's typical period after the previous one stands for
// round(gap / period) − 1 lost messages. The typical period is the median of the recent intervals,
// which stays right under moderate loss. Meaningful for periodic (sensor-rate) channels only.
#pragma once

#include "hmcl/core/stream_clock.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hmcl {

class GapCounter {
 public:
  explicit GapCounter(double gap_factor = 1.5);

  // Feeds the utime of the next received message; returns how many messages went missing just
  // before it (0 for none).
  int64_t add(int64_t utime);

  int64_t messages() const { return messages_; }
  // Holes in the stream, and the messages they stand for.
  int64_t gaps() const { return gaps_; }
  int64_t missing() const { return missing_; }
  // Messages whose utime did not advance (reordered or repeated); they do not move the stream on.
  int64_t outOfOrder() const { return out_of_order_; }
  // Median of the recent intervals in µs; 0 until enough intervals were seen.
  double periodUs() const { return period_us_; }

 private:
  static constexpr size_t kWindow = 31;
  static constexpr size_t kMinIntervals = 4;

  double gap_factor_;
  int64_t messages_ = 0, gaps_ = 0, missing_ = 0, out_of_order_ = 0;
  int64_t last_utime_ = 0;
  // Utimes jumping by more than an hour (a corrupt or hostile stamp) count as out of order, not as
  // hours of loss, and cannot stall the counter; a jump confirmed by the messages after it restarts it.
  StreamClock clock_{3600LL * 1000000};
  double period_us_ = 0.0;
  std::vector<int64_t> intervals_;  // ring buffer of the last kWindow intervals
  size_t next_ = 0;
};

// "SCAN 3 (~4 lost), IMU 1 (~1 lost, 2 out of order)" over the channels with problems; "none" if none.
std::string formatGaps(const std::map<std::string, GapCounter>& counters);

}  // namespace hmcl
