// Figures of a soak or kill -9 run from lcm-logger's recording (scripts/soak.sh):
//   hmcl_soak_figures RECORD.lcmlog [--windows N]
// Per localizer run (a restart begins a new one: num_updates starts again): LOCALIZATION_STATUS
// count, statuses missing from the recording (gaps in num_updates, which the localizer increments by
// one per published status), POSE_ESTIMATE count; per window of the recording: update_ms median /
// p95 / max and the xy error against GROUND_TRUTH (median / max); after each restart, the error
// of the first estimates.
#include "hmcl/core/lcm_log.hpp"

#include <hmcl/localization_status_t.hpp>
#include <hmcl/pose_cov_t.hpp>
#include <hmcl/pose_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

struct Estimate {
  int64_t utime;
  double x, y;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: hmcl_soak_figures RECORD.lcmlog [--windows N]\n");
    return 2;
  }
  int windows = 8;
  if (argc >= 4 && std::strcmp(argv[2], "--windows") == 0) windows = std::max(1, std::atoi(argv[3]));
  try {
    const auto statuses = hmcl::readChannel<hmcl::localization_status_t>(argv[1], "LOCALIZATION_STATUS");
    const auto poses = hmcl::readChannel<hmcl::pose_cov_t>(argv[1], "POSE_ESTIMATE");
    auto truth = hmcl::readChannel<hmcl::pose_t>(argv[1], "GROUND_TRUTH");
    std::sort(truth.begin(), truth.end(), [](const auto& a, const auto& b) { return a.utime < b.utime; });
    if (statuses.empty()) {
      std::fprintf(stderr, "hmcl_soak_figures: %s: no LOCALIZATION_STATUS\n", argv[1]);
      return 1;
    }
    // Runs and missing statuses.
    std::vector<size_t> run_starts = {0};
    int64_t missing = 0;
    for (size_t i = 1; i < statuses.size(); ++i) {
      const int64_t step = statuses[i].num_updates - statuses[i - 1].num_updates;
      if (step <= 0) {
        run_starts.push_back(i);
        missing += statuses[i].num_updates - 1;  // the new run's statuses before the first recorded
      } else {
        missing += step - 1;
      }
    }
    missing += statuses.front().num_updates - 1;
    std::printf("recording %s: %zu LOCALIZATION_STATUS, %zu POSE_ESTIMATE, %zu GROUND_TRUTH; %zu localizer run(s); "
                "%lld statuses missing (num_updates gaps)\n",
                argv[1], statuses.size(), poses.size(), truth.size(), run_starts.size(),
                static_cast<long long>(missing));

    std::map<std::string, int64_t> counts;
    {
      hmcl::LogReader reader(argv[1]);
      while (const auto* e = reader.next()) ++counts[e->channel];
    }
    std::printf("recorded:");
    for (const auto& [channel, count] : counts) std::printf(" %s %lld", channel.c_str(), static_cast<long long>(count));
    std::printf("\n");

    // xy error of each estimate against the ground truth at its utime (nearest earlier sample).
    std::vector<double> errors;
    for (const auto& p : poses) {
      auto it = std::upper_bound(truth.begin(), truth.end(), p.utime,
                                 [](int64_t t, const hmcl::pose_t& g) { return t < g.utime; });
      if (it == truth.begin()) {
        errors.push_back(NAN);
        continue;
      }
      --it;
      errors.push_back(std::hypot(p.pos[0] - it->pos[0], p.pos[1] - it->pos[1]));
    }

    const size_t n = statuses.size();
    std::printf("%-8s %10s %10s %10s %10s %10s %10s\n", "window", "statuses", "upd_p50_ms", "upd_p95_ms", "upd_max_ms",
                "xy_p50_m", "xy_max_m");
    for (int w = 0; w < windows; ++w) {
      const size_t a = n * w / windows, b = n * (w + 1) / windows;
      std::vector<double> ms, xy;
      for (size_t i = a; i < b; ++i) ms.push_back(statuses[i].update_ms);
      const size_t pa = poses.size() * w / windows, pb = poses.size() * (w + 1) / windows;
      for (size_t i = pa; i < pb; ++i)
        if (!std::isnan(errors[i])) xy.push_back(errors[i]);
      std::printf("%-8d %10zu %10.2f %10.2f %10.2f %10.4f %10.4f\n", w + 1, b - a, percentile(ms, 0.5),
                  percentile(ms, 0.95), percentile(ms, 1.0), percentile(xy, 0.5), percentile(xy, 1.0));
    }
    // After each restart: the first estimates of the new run (by utime order of POSE_ESTIMATE).
    for (size_t r = 1; r < run_starts.size(); ++r) {
      const int64_t t = statuses[run_starts[r]].utime;
      size_t first = 0;
      while (first < poses.size() && poses[first].utime < t) ++first;
      double max_first = 0;
      size_t k = first;
      for (; k < poses.size() && k < first + 20; ++k)
        if (!std::isnan(errors[k])) max_first = std::max(max_first, errors[k]);
      std::printf("restart %zu at utime %lld: first estimate xy error %.4f m, max over its first %zu estimates %.4f m\n",
                  r, static_cast<long long>(t), first < errors.size() ? errors[first] : NAN, k - first, max_first);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmcl_soak_figures: %s\n", e.what());
    return 1;
  }
  return 0;
}
