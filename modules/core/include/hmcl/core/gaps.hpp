// Message loss seen by a receiver, from gaps in the utime of a periodic channel.
//
// LCM's C++ API does not expose UDP sequence numbers, and a lost datagram leaves no trace but a
// hole in the stream. Every hmcl message starts with its sensor utime, so a message arriving more
// than `gap_factor` × the channel's typical period after the previous one stands for
// round(gap / period) − 1 lost messages. The typical period is the median of the recent intervals,
// which stays right under moderate loss.
//
// Only loss is reported, never the timing of event-driven or irregular channels (a scanner that
// logs only while moving, a log whose rate changes), so a hole counts only when
//   - the channel is periodic right now: no recent interval is shorter than 0.6 periods (a lossy
//     periodic stream has jitter, never much shorter intervals; fr079's SCAN has many);
//   - the hole is close to a whole number of periods (within 0.35), and at most kMaxLostRun
//     periods long (longer silences are pauses of the sender, counted in pauses());
//   - the stream continues at the old period afterwards: a hole is confirmed by the next normal
//     interval, so add() reports it one message late; similar holes in a row are a rate
//     change instead (5 in a row), and reset the period.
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

  // Feeds the utime of the next received message; returns how many messages went missing in the
  // holes this message confirmed (0 for none); confirmedHoleUtime() is the utime that ended them.
  int64_t add(int64_t utime);
  int64_t confirmedHoleUtime() const { return confirmed_hole_utime_; }
  // Silences longer than kMaxLostRun periods (not counted as loss).
  int64_t pauses() const { return pauses_; }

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
  static constexpr double kShortInterval = 0.6;   // below this many periods: not a periodic stream
  static constexpr double kWholeTolerance = 0.35;  // a hole is k periods ± this
  static constexpr int64_t kMaxLostRun = 50;       // longer silences are pauses
  static constexpr size_t kRateChangeHoles = 5;    // this many similar holes in a row: a new rate
  struct Hole {
    int64_t interval, missing, end_utime;
  };
  bool periodic() const;
  void addInterval(int64_t interval);

  double gap_factor_;
  int64_t messages_ = 0, gaps_ = 0, missing_ = 0, out_of_order_ = 0, pauses_ = 0;
  int64_t last_utime_ = 0, confirmed_hole_utime_ = 0;
  std::vector<Hole> pending_;  // holes waiting for the next normal interval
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
