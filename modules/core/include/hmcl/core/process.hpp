// The process skeleton every hmcl module app uses: command line, config, live LCM or batch log.
//
//   NAME --config FILE [--set KEY=VALUE ...] [--lcm-url URL] [--log IN.lcmlog --out OUT.lcmlog] [app options]
//
// Live mode handles LCM traffic until SIGINT/SIGTERM. Batch mode reads IN as fast as possible in
// file (= timestamp) order, writes every input event and every published message to OUT (outputs
// stamped with the event that caused them), shows progress on stderr and ends with a one-line
// summary. Modules compute with message utime only, so both modes give the same result.
// Batch mode refuses an OUT that is an input, checks that IN is an LCM log, writes OUT through a
// temporary file renamed on success (Ctrl-C leaves the old OUT), and turns a run the module calls
// empty (runProblems) into an error naming what was missing. Exit codes: hmcl/core/exit_codes.hpp.
#pragma once

#include "hmcl/core/bus.hpp"
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"
#include "hmcl/core/config_overrides.hpp"

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hmcl {

// A module: subscribes in its constructor, publishes from its handlers.
class Module {
 public:
  virtual ~Module() = default;
  // Called once after the last message (batch) or at shutdown (live); may still publish.
  virtual void finish() {}
  // Module-specific words for the closing summary line ("" for none).
  virtual std::string summary() const { return ""; }
  // Why the run gave (next to) nothing, after finish(): `source` names the input (the log path,
  // or the LCM URL). Errors fail a batch run (exit code 3, no output written); in live mode every
  // problem is printed as a warning at shutdown.
  struct Problem {
    bool error;
    std::string message;  // says what was missing and what to run
  };
  virtual std::vector<Problem> runProblems(const std::string& /*source*/) const { return {}; }
};

struct ModuleContext {
  const Config& config;
  const Channels& channels;
  Bus& bus;
};

class ModuleProcess {
 public:
  using Factory = std::function<std::unique_ptr<Module>(const ModuleContext&)>;

  ModuleProcess(std::string name, std::string description);
  // For app-specific options; add them before run().
  CLI::App& cli() { return cli_; }
  // Parses argv, loads the config, builds the module and runs it. Returns the exit code
  // (exit_codes.hpp): 0 on success, 1 on a run-time or config error, 2 on bad usage, 3 for an
  // unusable input, 4 for a refused output, 130 when interrupted in batch mode.
  int run(int argc, char** argv, const Factory& factory);

  bool batchMode() const { return !log_in_.empty(); }
  const std::string& name() const { return name_; }
  // An app option naming an input file: batch mode refuses an --out that is the same file.
  void protectInput(const std::string& path_variable) { extra_inputs_.push_back(&path_variable); }
  // The --set overrides, after run() parsed them (flags that duplicate a key check against these).
  const std::vector<ConfigOverride>& overrides() const { return overrides_; }

 private:
  int runLive(Bus& bus, Module& module, lcm::LCM& lcm);
  int runBatch(Bus& bus, Module& module);
  std::string summaryLine(const Bus& bus, const Module& module, double wall_s, double log_s) const;

  std::string name_;
  CLI::App cli_;
  std::string config_path_, lcm_url_, log_in_, log_out_;
  std::vector<std::string> set_assignments_;
  std::vector<ConfigOverride> overrides_;
  std::vector<const std::string*> extra_inputs_;
  std::map<std::string, int64_t> before_ready_;  // live: messages that came while the module was being built
};

}  // namespace hmcl
