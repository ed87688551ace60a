// The process skeleton every hmcl module app uses: command line, config, live LCM or batch log.
//
//   NAME --config FILE [--lcm-url URL] [--log IN.lcmlog --out OUT.lcmlog] [app options]
//
// Live mode handles LCM traffic until SIGINT/SIGTERM. Batch mode reads IN as fast as possible in
// file (= timestamp) order, writes every input event and every published message to OUT (outputs
// stamped with the event that caused them), shows progress on stderr and ends with a one-line
// summary. Modules compute with message utime only, so both modes give the same result.
#pragma once

#include "hmcl/core/bus.hpp"
#include "hmcl/core/channels.hpp"
#include "hmcl/core/config.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>

namespace hmcl {

// A module: subscribes in its constructor, publishes from its handlers.
class Module {
 public:
  virtual ~Module() = default;
  // Called once after the last message (batch) or at shutdown (live); may still publish.
  virtual void finish() {}
  // Module-specific words for the closing summary line ("" for none).
  virtual std::string summary() const { return ""; }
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
  // Parses argv, loads the config, builds the module and runs it. Returns the exit code:
  // 0 on success, 1 on a runtime or config error (message on stderr), CLI11's code on bad usage.
  int run(int argc, char** argv, const Factory& factory);

  bool batchMode() const { return !log_in_.empty(); }
  const std::string& name() const { return name_; }

 private:
  int runLive(Bus& bus, Module& module);
  int runBatch(Bus& bus, Module& module);
  std::string summaryLine(const Bus& bus, const Module& module, double wall_s, double log_s) const;

  std::string name_;
  CLI::App cli_;
  std::string config_path_, lcm_url_, log_in_, log_out_;
};

}  // namespace hmcl
