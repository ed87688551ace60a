// Warnings that may repeat at sensor rate, and progress on long batch work. Both write to stderr.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace hmcl {

// Counts occurrences of one kind of problem and prints at most one line per interval
// (wall clock: this is for humans, not for the algorithm).
class RateLimitedWarning {
 public:
  explicit RateLimitedWarning(std::string what, double interval_s = 5.0);
  // Counts one occurrence; prints "<what>: <detail> (N so far)" when the interval has passed.
  void report(const std::string& detail);
  int64_t count() const { return count_; }
  const std::string& what() const { return what_; }

 private:
  std::string what_;
  double interval_s_;
  int64_t count_ = 0;
  bool printed_once_ = false;
  std::chrono::steady_clock::time_point last_print_;
};

// A progress bar on stderr: redrawn in place on a terminal, one line per 10 % otherwise.
class Progress {
 public:
  Progress(std::string label, double total);
  ~Progress();
  void update(double done);
  void finish();

 private:
  std::string label_;
  double total_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace hmcl
