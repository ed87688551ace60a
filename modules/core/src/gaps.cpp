#include "hmcl/core/gaps.hpp"

#include <algorithm>
#include <cmath>

namespace hmcl {

GapCounter::GapCounter(double gap_factor) : gap_factor_(gap_factor) { intervals_.reserve(kWindow); }

int64_t GapCounter::add(int64_t utime) {
  ++messages_;
  switch (clock_.check(utime)) {
    case StreamClock::Verdict::Backwards:
    case StreamClock::Verdict::Jump:
      ++out_of_order_;
      return 0;
    case StreamClock::Verdict::NewTimeline:
      last_utime_ = utime;
      return 0;
    case StreamClock::Verdict::Accept:
      break;
  }
  if (messages_ == 1) {
    last_utime_ = utime;
    return 0;
  }
  const int64_t interval = utime - last_utime_;  // in (0, 1 h]: the clock bounds it
  last_utime_ = utime;
  if (period_us_ > 0.0 && static_cast<double>(interval) > gap_factor_ * period_us_) {
    const int64_t missing = std::max<int64_t>(1, std::llround(static_cast<double>(interval) / period_us_) - 1);
    ++gaps_;
    missing_ += missing;
    return missing;  // a hole is not a sample of the period
  }
  if (intervals_.size() < kWindow) {
    intervals_.push_back(interval);
  } else {
    intervals_[next_] = interval;
    next_ = (next_ + 1) % kWindow;
  }
  if (intervals_.size() >= kMinIntervals) {
    std::vector<int64_t> sorted = intervals_;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    period_us_ = static_cast<double>(sorted[sorted.size() / 2]);
  }
  return 0;
}

std::string formatGaps(const std::map<std::string, GapCounter>& counters) {
  std::string out;
  for (const auto& [channel, counter] : counters) {
    if (counter.gaps() == 0 && counter.outOfOrder() == 0) continue;
    std::string item =
        channel + " " + std::to_string(counter.gaps()) + " (~" + std::to_string(counter.missing()) + " lost";
    if (counter.outOfOrder() > 0) item += ", " + std::to_string(counter.outOfOrder()) + " out of order";
    out += (out.empty() ? "" : ", ") + item + ")";
  }
  return out.empty() ? "none" : out;
}

}  // namespace hmcl
