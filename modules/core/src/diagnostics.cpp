#include "hmcl/core/diagnostics.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace hmcl {

RateLimitedWarning::RateLimitedWarning(std::string what, double interval_s)
    : what_(std::move(what)), interval_s_(interval_s) {}

void RateLimitedWarning::report(const std::string& detail) {
  ++count_;
  const auto now = std::chrono::steady_clock::now();
  if (printed_once_ && std::chrono::duration<double>(now - last_print_).count() < interval_s_) return;
  printed_once_ = true;
  last_print_ = now;
  std::fprintf(stderr, "warning: %s: %s (%lld so far)\n", what_.c_str(), detail.c_str(),
               static_cast<long long>(count_));
}

Progress::Progress(std::string label, double total)
    : label_(std::move(label)), total_(std::max(total, 1e-12)), tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(double done) {
  if (finished_) return;
  const double fraction = std::clamp(done / total_, 0.0, 1.0);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (std::chrono::duration<double>(now - last_draw_).count() < 0.1 && fraction < 1.0) return;
    last_draw_ = now;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%s%s] %3d%% %.1f s", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), static_cast<int>(fraction * 100), elapsed);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(fraction * 10);
    if (decile <= last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d%% (%.1f s)\n", label_.c_str(), decile * 10, elapsed);
  }
}

void Progress::finish() {
  if (finished_) return;
  update(total_);
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace hmcl
