// hmcl-record: records LCM traffic to a log file like lcm-logger, without dropping messages when
// it lags behind the bus (a deep subscription queue: hmcl::Recorder). For hmcl-launch configs and
// scripts that must keep every message of a fast replay (docs/reliability.md, "Message loss").
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/lcm_url.hpp"
#include "hmcl/core/recorder.hpp"

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Record LCM traffic to an LCM log file (event timestamps: receive time, µs) until SIGINT/SIGTERM"};
  std::string out_path, url, channels = ".*";
  int queue = hmcl::Recorder::kDefaultQueueCapacity;
  bool force = false, quiet = false;
  app.add_option("out", out_path, "log file to write")->required();
  app.add_option("--lcm-url,-l", url, "LCM URL (default: $LCM_DEFAULT_URL or LCM's)");
  app.add_option("--channel,-c", channels, "channels to record, an LCM regular expression")->capture_default_str();
  app.add_option("--queue", queue, "messages queued while the recorder lags (LCM's default is 30)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_flag("--force,-f", force, "overwrite an existing file");
  app.add_flag("--quiet,-q", quiet, "no summary line at the end");
  if (const std::optional<int> ended = hmcl::parseCommandLine(app, argc, argv)) return *ended;
  try {
    if (!force && std::filesystem::exists(out_path))
      throw hmcl::RefusedOutputError(out_path + ": exists (--force overwrites it)");
    url = hmcl::lcmUrlWithReceiveBuffer(url);
    lcm::LCM lcm(url);
    if (!lcm.good()) throw std::runtime_error("cannot open LCM (url '" + url + "')");
    hmcl::Recorder recorder(lcm, channels, out_path, queue);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::fprintf(stderr, "hmcl-record: live on %s (ready: recording '%s' to %s)\n", url.c_str(), channels.c_str(),
                 out_path.c_str());
    const bool from_file = url.rfind("file://", 0) == 0;  // its end of log is an error return
    auto last_flush = std::chrono::steady_clock::now();
    while (!g_stop) {
      const int handled = lcm.handleTimeout(100);
      if (handled < 0) {
        if (from_file || g_stop) break;  // EINTR from the signal: a normal stop
        throw std::runtime_error("LCM receive failed");
      }
      if (std::chrono::steady_clock::now() - last_flush > std::chrono::seconds(1)) {
        recorder.flush();  // a killed recorder leaves a log complete to the last second
        last_flush = std::chrono::steady_clock::now();
      }
    }
    recorder.flush();
    if (!quiet) std::fprintf(stderr, "hmcl-record: %s: %s\n", out_path.c_str(), recorder.summary().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmcl-record: error: %s\n", e.what());
    return hmcl::exitCodeOf(e);
  }
  return hmcl::kExitOk;
}
