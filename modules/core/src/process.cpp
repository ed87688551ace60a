#include "hmcl/core/process.hpp"

#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/core/lcm_log.hpp"
#include "hmcl/core/lcm_url.hpp"
#include "hmcl/core/log_sniff.hpp"
#include "hmcl/core/output_file.hpp"

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

namespace hmcl {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

// Raw subscriptions go through LCM's C API with plain functions. lcm 1.3.1 cannot subscribe
// lambdas, and its C++ member-function subscription (LCMMHUntypedSubscription::cb_func, a call
// through a pointer to member) is miscompiled by gcc 12 under -fsanitize=vptr: on the
// non-virtual branch the vptr check and the call read a register set only on the virtual one,
// so scripts/sanitize.sh died in every live run (docs/reliability.md).
// removeAll() at a normal end: LCM's tcpq provider frees a channel's name only on unsubscribe
// (lcm_tcpq_destroy leaks them; LeakSanitizer reported it in OdometryApp's tcpq test). Not on an
// error: with the hub gone, tcpq would try to reconnect once per channel, loudly.
class RawSubscriptions {
 public:
  explicit RawSubscriptions(lcm::LCM& lcm) : lcm_(lcm.getUnderlyingLCM()) {}
  void removeAll() {
    for (lcm_subscription_t* subscription : subscriptions_) lcm_unsubscribe(lcm_, subscription);
    subscriptions_.clear();
  }
  lcm_subscription_t* add(const std::string& channel, lcm_msg_handler_t handler, void* user_data) {
    lcm_subscription_t* subscription = lcm_subscribe(lcm_, channel.c_str(), handler, user_data);
    if (subscription == nullptr) throw std::runtime_error("cannot subscribe to LCM channel '" + channel + "'");
    subscriptions_.push_back(subscription);
    return subscription;
  }

 private:
  lcm_t* lcm_;
  std::vector<lcm_subscription_t*> subscriptions_;
};

// Forwards raw LCM messages into the bus.
void forwardToBus(const lcm_recv_buf_t* rbuf, const char* channel, void* bus) {
  static_cast<Bus*>(bus)->dispatch(channel, rbuf->data, static_cast<int>(rbuf->data_size));
}

// Live mode: counts what arrives while the module is still being built (map loading can take
// seconds), so the summary can say how much a replay started too early lost.
void countEarly(const lcm_recv_buf_t*, const char* channel, void* counts) {
  ++(*static_cast<std::map<std::string, int64_t>*>(counts))[channel];
}

// Handles LCM on a thread while the module is built; stops (and unsubscribes) when destroyed.
class EarlyListener {
 public:
  EarlyListener(lcm::LCM& lcm, std::map<std::string, int64_t>& counts) : lcm_(lcm), subscriptions_(lcm) {
    subscriptions_.add(".*", &countEarly, &counts);
    thread_ = std::thread([this] {
      while (!stop_) lcm_.handleTimeout(20);
    });
  }
  ~EarlyListener() {
    stop_ = true;
    thread_.join();
    subscriptions_.removeAll();
  }

 private:
  lcm::LCM& lcm_;
  RawSubscriptions subscriptions_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

ModuleProcess::ModuleProcess(std::string name, std::string description)
    : name_(std::move(name)), cli_(std::move(description), name_) {
  cli_.add_option("--config", config_path_, "YAML configuration file")->required()->check(CLI::ExistingFile);
  addSetOption(cli_, set_assignments_);
  cli_.add_option("--lcm-url", lcm_url_, "LCM URL for live mode (default: $LCM_DEFAULT_URL or LCM's default)");
  auto* log_in = cli_.add_option("--log", log_in_, "batch mode: read this LCM log instead of live traffic")
                     ->check(CLI::ExistingFile);
  auto* log_out = cli_.add_option("--out", log_out_, "batch mode: write inputs and outputs to this LCM log");
  log_in->needs(log_out);
  log_out->needs(log_in);
}

int ModuleProcess::run(int argc, char** argv, const Factory& factory) {
  if (const std::optional<int> ended = parseCommandLine(cli_, argc, argv)) return *ended;
  try {
    overrides_ = parseCommandLineOverrides(cli_, set_assignments_, {});
    const Config config = loadConfig(config_path_, overrides_);
    const Channels channels = Channels::fromConfig(config);
    if (batchMode()) {
      std::vector<std::string> inputs{log_in_, config_path_};
      for (const std::string* p : extra_inputs_) inputs.push_back(*p);
      refuseOutputOverInputs(log_out_, inputs);
      requireLcmLog(log_in_);
    }
    Bus bus;
    ModuleContext context{config, channels, bus};
    if (batchMode()) {
      std::unique_ptr<Module> module = factory(context);
      config.requireAllKeysUsed();
      return runBatch(bus, *module);
    }
    lcm_url_ = lcmUrlWithReceiveBuffer(lcm_url_);
    lcm::LCM lcm(lcm_url_);
    if (!lcm.good()) throw std::runtime_error("cannot open LCM (url '" + lcm_url_ + "')");
    std::unique_ptr<Module> module;
    {
      // A log provider waits for its reader; only network traffic can pass by while we build.
      std::unique_ptr<EarlyListener> early;
      if (lcm_url_.rfind("file://", 0) != 0) early = std::make_unique<EarlyListener>(lcm, before_ready_);
      module = factory(context);
    }
    config.requireAllKeysUsed();
    return runLive(bus, *module, lcm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name_.c_str(), e.what());
    return exitCodeOf(e);
  }
}

int ModuleProcess::runLive(Bus& bus, Module& module, lcm::LCM& lcm) {
  bus.setSink([&lcm](const std::string& channel, const void* data, int size) {
    lcm.publish(channel, data, static_cast<unsigned>(size));
  });
  // LCM queues at most 30 received messages per subscription by default and silently drops the
  // rest: a module busy for 0.3 s in an update (or descheduled on a loaded machine) lost 100 Hz
  // inputs. 1000 messages is 10 s of a 100 Hz channel; memory is only used while the module lags.
  constexpr int kQueueCapacity = 1000;
  RawSubscriptions subscriptions(lcm);
  for (const auto& channel : bus.subscribedChannels())
    lcm_subscription_set_queue_capacity(subscriptions.add(channel, &forwardToBus, &bus), kQueueCapacity);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // Scripts wait for this line before they start a player (scripts/demo.sh).
  std::fprintf(stderr, "%s: live on %s (ready: %zu channels subscribed)\n", name_.c_str(), lcm_url_.c_str(),
               bus.subscribedChannels().size());
  const auto start = std::chrono::steady_clock::now();
  g_stop = false;
  // LCM's file:// provider (a log played as live traffic) reports the end of the log as an error.
  const bool from_file = lcm_url_.rfind("file://", 0) == 0;
  while (!g_stop) {
    if (lcm.handleTimeout(100) >= 0) continue;
    if (from_file || g_stop) break;  // a signal interrupts the wait (EINTR): a normal shutdown
    throw std::runtime_error("LCM receive failed");
  }
  subscriptions.removeAll();
  module.finish();
  std::fprintf(stderr, "%s\n", summaryLine(bus, module, secondsSince(start), -1).c_str());
  for (const auto& problem : module.runProblems(lcm_url_))
    std::fprintf(stderr, "%s: warning: %s\n", name_.c_str(), problem.message.c_str());
  return kExitOk;
}

int ModuleProcess::runBatch(Bus& bus, Module& module) {
  LogReader reader(log_in_);
  OutputFile out_file(log_out_);
  int64_t now_us = 0, first_us = -1, events = 0;
  {
    LogWriter writer(out_file.tempPath());
    bus.setSink([&](const std::string& channel, const void* data, int size) {
      writer.writeRaw(channel, now_us, data, size);
    });
    Progress progress(name_ + " " + log_in_, static_cast<double>(reader.size()));
    const auto start = std::chrono::steady_clock::now();
    g_stop = false;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    while (const lcm::LogEvent* event = reader.next()) {
      if (g_stop) {
        std::fprintf(stderr, "\n%s: interrupted; %s left as it was\n", name_.c_str(), log_out_.c_str());
        return kExitInterrupted;  // out_file's temporary is removed, the old OUT stays
      }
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
    bus.setSink(nullptr);
  }
  bool failed = false;
  for (const auto& problem : module.runProblems(log_in_)) {
    std::fprintf(stderr, "%s: %s: %s\n", name_.c_str(), problem.error ? "error" : "warning", problem.message.c_str());
    failed = failed || problem.error;
  }
  if (failed) {
    std::fprintf(stderr, "%s: %s not written\n", name_.c_str(), log_out_.c_str());
    return kExitUnusableInput;
  }
  out_file.commit();
  return kExitOk;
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
  if (!before_ready_.empty())
    line += "; before ready (arrived while starting, not used): " + formatCounts(before_ready_);
  const std::string extra = module.summary();
  if (!extra.empty()) line += "; " + extra;
  return line;
}

}  // namespace hmcl
