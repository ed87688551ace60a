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
      pending_.clear();  // holes of the old timeline can no longer be confirmed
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
    const double periods = static_cast<double>(interval) / period_us_;
    const int64_t whole = std::llround(periods);
    if (whole - 1 > kMaxLostRun) {
      ++pauses_;
      pending_.clear();
      return 0;
    }
    if (periodic() && std::abs(periods - static_cast<double>(whole)) <= kWholeTolerance) {
      pending_.push_back({interval, std::max<int64_t>(1, whole - 1), utime});
      if (pending_.size() >= kRateChangeHoles) {
        const auto [lo, hi] = std::minmax_element(pending_.begin(), pending_.end(),
                                                  [](const Hole& a, const Hole& b) { return a.interval < b.interval; });
        if (static_cast<double>(hi->interval) <= 1.2 * static_cast<double>(lo->interval)) {
          // The stream goes on at a new, slower rate: start learning it afresh.
          intervals_.clear();
          next_ = 0;
          period_us_ = 0.0;
          for (const Hole& h : pending_) addInterval(h.interval);
          pending_.clear();
          return 0;
        }
        pending_.erase(pending_.begin());  // the oldest of dissimilar holes: not confirmable, drop it
      }
      return 0;  // a hole is not a sample of the period
    }
    pending_.clear();  // an irregular stream's long interval: timing, not loss
    addInterval(interval);
    return 0;
  }
  int64_t confirmed = 0;
  if (!pending_.empty() && static_cast<double>(interval) >= kShortInterval * period_us_) {
    for (const Hole& h : pending_) {
      ++gaps_;
      missing_ += h.missing;
      confirmed += h.missing;
      confirmed_hole_utime_ = h.end_utime;
    }
  }
  pending_.clear();
  addInterval(interval);
  return confirmed;
}

bool GapCounter::periodic() const {
  for (int64_t i : intervals_)
    if (static_cast<double>(i) < kShortInterval * period_us_) return false;
  return true;
}

void GapCounter::addInterval(int64_t interval) {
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
