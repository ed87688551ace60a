// Starts the modules of a LaunchPlan, restarts the ones that crash (with back-off), and stops them
// all on request. Every line a module prints is passed on with a "[name] " prefix; the
// supervisor's own reports start with "hmcl-launch: ".
#pragma once

#include "hmcl/launch/launch_plan.hpp"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace hmcl::launch {

// How one module's process ended, as the supervisor saw it.
struct ExitRecord {
  std::string module;
  int exit_code = 0;       // valid when signal == 0
  int signal = 0;          // the signal that killed it, 0 if it exited
  double run_s = 0.0;      // how long it ran
  bool requested = false;  // it ended because the supervisor stopped it
};

class Supervisor {
 public:
  // `out` / `err` receive the modules' stdout / stderr lines and the supervisor's reports (on err).
  explicit Supervisor(LaunchPlan plan, FILE* out = stdout, FILE* err = stderr);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Runs until every module has ended for good or a stop was requested, then stops the rest
  // (reverse start order: SIGTERM, SIGKILL after stop_timeout_s). Returns 0 when every module
  // ended cleanly or on request, 1 when one failed for good (restarts exhausted).
  int run();

  // Ask run() to stop everything; async-signal-safe (for SIGINT / SIGTERM handlers).
  static void requestStop();
  // Installs SIGINT / SIGTERM handlers that call requestStop().
  static void installSignalHandlers();

  const std::vector<ExitRecord>& exits() const { return exits_; }
  int restarts(const std::string& module) const;

 private:
  struct Child;
  void start(Child& child);
  void onExit(Child& child, int status);
  void pumpOutput(Child& child, int fd, bool eof);
  void stopAll();
  void reapAll();
  void waitForEvents(double timeout_s);
  double now() const;

  LaunchPlan plan_;
  FILE* out_;
  FILE* err_;
  std::vector<std::unique_ptr<Child>> children_;
  std::vector<ExitRecord> exits_;
  bool failed_ = false;
  double stop_all_at_ = -1.0;
};

}  // namespace hmcl::launch
