// hmcl-launch: starts the modules a launch file assigns to this host, restarts the ones that crash
// (with back-off, reported), and stops them all on Ctrl-C / SIGTERM. See docs/distributed.md.
#include "hmcl/core/config.hpp"
#include "hmcl/core/config_overrides.hpp"
#include "hmcl/core/exit_codes.hpp"
#include "hmcl/launch/launch_plan.hpp"
#include "hmcl/launch/supervisor.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  CLI::App cli("Starts, supervises and stops hmcl modules (and LCM tools) listed in a launch file", "hmcl-launch");
  std::string file, host;
  std::vector<std::string> sets;
  bool dry_run = false;
  cli.add_option("file", file, "launch file (YAML), e.g. config/launch/two_hosts.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cli.add_option("--host", host, "start only the modules of this host (default: every module)");
  cli.add_option("--set", sets, "NAME=VALUE for ${NAME} in the launch file (repeatable)");
  cli.add_flag("--dry-run", dry_run, "print the command lines and exit");
  if (const std::optional<int> ended = hmcl::parseCommandLine(cli, argc, argv)) return *ended;

  try {
    hmcl::launch::LoadOptions options;
    options.host = host;
    for (const auto& set : sets) {
      const size_t eq = set.find('=');
      if (eq == std::string::npos || eq == 0) throw hmcl::UsageError("--set '" + set + "': expected NAME=VALUE");
      const std::string name = set.substr(0, eq), value = set.substr(eq + 1);
      const auto [it, inserted] = options.variables.emplace(name, value);
      if (!inserted && it->second != value)
        throw hmcl::UsageError("--set " + name + " given twice with different values ('" + it->second + "' and '" + value + "')");
    }
    // Programs are looked for beside this executable first (install layout, or the build tree's apps/).
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) options.program_dirs.push_back(self.parent_path().string());
    hmcl::launch::LaunchPlan plan = hmcl::launch::loadLaunchPlan(file, options);
    if (plan.modules.empty()) {
      std::fprintf(stderr, "hmcl-launch: %s lists no module for host '%s'\n", file.c_str(), host.c_str());
      return 1;
    }
    if (dry_run) {
      for (const auto& m : plan.modules) {
        std::printf("%s%s%s: %s\n", m.name.c_str(), m.host.empty() ? "" : "@", m.host.c_str(),
                    hmcl::launch::shellJoin(m.argv).c_str());
      }
      return 0;
    }
    hmcl::launch::Supervisor supervisor(std::move(plan));
    hmcl::launch::Supervisor::installSignalHandlers();
    return supervisor.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmcl-launch: error: %s\n", e.what());
    return hmcl::exitCodeOf(e);
  }
}
