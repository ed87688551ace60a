// Time checks for one message stream whose utimes come from an untrusted sender.
#pragma once

#include <cstdint>

namespace hmcl {

// Per-stream time check: utimes must increase; a jump of more than `max_jump_us` either way is only
// believed once `confirm` consecutive samples continue from it, so a single absurd stamp can neither
// stall a stream nor make it reject all its true samples afterwards.
class StreamClock {
 public:
  enum class Verdict { Accept, Backwards, Jump, NewTimeline };
  explicit StreamClock(int64_t max_jump_us, int confirm = 3) : max_jump_us_(max_jump_us), confirm_(confirm) {}
  Verdict check(int64_t utime);
  bool started() const { return started_; }
  int64_t newest() const { return newest_; }

 private:
  int64_t max_jump_us_;
  int confirm_;
  bool started_ = false;
  int64_t newest_ = 0, candidate_ = 0;
  int candidate_count_ = 0;
};

}  // namespace hmcl
