#include "hmcl/core/process.hpp"

#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/lcm_log.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

namespace hmcl {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

// Forwards raw LCM messages into the bus (lcm 1.3.1 cannot subscribe lambdas).
struct LcmForwarder {
  Bus* bus;
  void onMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    bus->dispatch(channel, rbuf->data, static_cast<int>(rbuf->data_size));
  }
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

ModuleProcess::ModuleProcess(std::string name, std::string description)
    : name_(std::move(name)), cli_(std::move(description), name_) {
  cli_.add_option("--config", config_path_, "YAML configuration file")->required()->check(CLI::ExistingFile);
  cli_.add_option("--lcm-url", lcm_url_, "LCM URL for live mode (default: $LCM_DEFAULT_URL or LCM's default)");
  auto* log_in = cli_.add_option("--log", log_in_, "batch mode: read this LCM log instead of live traffic")
                     ->check(CLI::ExistingFile);
  auto* log_out = cli_.add_option("--out", log_out_, "batch mode: write inputs and outputs to this LCM log");
  log_in->needs(log_out);
  log_out->needs(log_in);
}

int ModuleProcess::run(int argc, char** argv, const Factory& factory) {
  try {
    cli_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli_.exit(e);
  }
  try {
    const Config config = Config::load(config_path_);
    const Channels channels = Channels::fromConfig(config);
    Bus bus;
    ModuleContext context{config, channels, bus};
    std::unique_ptr<Module> module = factory(context);
    config.requireAllKeysUsed();
    return batchMode() ? runBatch(bus, *module) : runLive(bus, *module);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name_.c_str(), e.what());
    return 1;
  }
}

int ModuleProcess::runLive(Bus& bus, Module& module) {
  lcm::LCM lcm(lcm_url_);
  if (!lcm.good()) throw std::runtime_error("cannot open LCM (url '" + lcm_url_ + "')");
  bus.setSink([&lcm](const std::string& channel, const void* data, int size) {
    lcm.publish(channel, data, static_cast<unsigned>(size));
  });
  LcmForwarder forwarder{&bus};
  for (const auto& channel : bus.subscribedChannels()) lcm.subscribe(channel, &LcmForwarder::onMessage, &forwarder);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::fprintf(stderr, "%s: live on %s\n", name_.c_str(), lcm_url_.empty() ? "LCM's default URL" : lcm_url_.c_str());
  const auto start = std::chrono::steady_clock::now();
  g_stop = false;
  // LCM's file:// provider (a log played as live traffic) reports the end of the log as an error.
  const bool from_file = lcm_url_.rfind("file://", 0) == 0;
  while (!g_stop) {
    if (lcm.handleTimeout(100) >= 0) continue;
    if (from_file || g_stop) break;  // a signal interrupts the wait (EINTR): a normal shutdown
    throw std::runtime_error("LCM receive failed");
  }
  module.finish();
  std::fprintf(stderr, "%s\n", summaryLine(bus, module, secondsSince(start), -1).c_str());
  return 0;
}

int ModuleProcess::runBatch(Bus& bus, Module& module) {
  LogReader reader(log_in_);
  LogWriter writer(log_out_);
  int64_t now_us = 0;
  bus.setSink([&](const std::string& channel, const void* data, int size) {
    writer.writeRaw(channel, now_us, data, size);
  });
  Progress progress(name_ + " " + log_in_, static_cast<double>(reader.size()));
  const auto start = std::chrono::steady_clock::now();
  int64_t first_us = -1, events = 0;
  while (const lcm::LogEvent* event = reader.next()) {
    ++events;
    now_us = event->timestamp;
    if (first_us < 0) first_us = now_us;
    writer.writeRaw(event->channel, event->timestamp, event->data, static_cast<int>(event->datalen));
    bus.dispatch(event->channel, event->data, static_cast<int>(event->datalen));
    if ((events & 255) == 0) progress.update(static_cast<double>(reader.position()));
  }
  module.finish();
  progress.finish();
  const double log_s = first_us < 0 ? 0.0 : static_cast<double>(now_us - first_us) * 1e-6;
  std::fprintf(stderr, "%s: %lld events read; %s\n", name_.c_str(), static_cast<long long>(events),
               summaryLine(bus, module, secondsSince(start), log_s).c_str());
  return 0;
}

std::string ModuleProcess::summaryLine(const Bus& bus, const Module& module, double wall_s, double log_s) const {
  char timing[128];
  if (log_s >= 0) {
    std::snprintf(timing, sizeof timing, "%.1f s of log in %.2f s (%.0fx real time)", log_s, wall_s,
                  wall_s > 0 ? log_s / wall_s : 0.0);
  } else {
    std::snprintf(timing, sizeof timing, "ran %.1f s", wall_s);
  }
  std::string line = "in: " + formatCounts(bus.receivedCounts()) + "; out: " + formatCounts(bus.publishedCounts()) +
                     "; " + std::to_string(bus.decodeErrors()) + " undecodable; " + timing +
                     "; gaps: " + formatGaps(bus.gapCounters());
  const std::string extra = module.summary();
  if (!extra.empty()) line += "; " + extra;
  return line;
}

}  // namespace hmcl
