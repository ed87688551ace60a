#include "hmcl/core/stream_clock.hpp"

namespace hmcl {

StreamClock::Verdict StreamClock::check(int64_t utime) {
  if (!started_) {
    started_ = true;
    newest_ = utime;
    return Verdict::Accept;
  }
  // Differences in long double: utimes are arbitrary int64 here, their difference may overflow.
  const long double ahead = static_cast<long double>(utime) - static_cast<long double>(newest_);
  if (ahead > 0 && ahead <= max_jump_us_) {
    newest_ = utime;
    candidate_count_ = 0;
    return Verdict::Accept;
  }
  if (ahead <= 0 && -ahead <= max_jump_us_) return Verdict::Backwards;
  const long double from_candidate = static_cast<long double>(utime) - static_cast<long double>(candidate_);
  if (candidate_count_ > 0 && from_candidate > 0 && from_candidate <= max_jump_us_) {
    candidate_ = utime;
    if (++candidate_count_ >= confirm_) {
      newest_ = utime;
      candidate_count_ = 0;
      return Verdict::NewTimeline;
    }
    return Verdict::Jump;
  }
  candidate_ = utime;
  candidate_count_ = 1;
  return Verdict::Jump;
}

}  // namespace hmcl
