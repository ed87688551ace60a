// What hmcl-launch starts: the modules of one launch file that run on one host, as command lines.
//
// A launch file (YAML) lists the modules of a distributed set-up once, for every machine:
//
//   lcm_url: udpm://239.255.76.67:7667?ttl=1      # default for every module
//   variables: {SPEED: "1"}                       # defaults for ${VAR}; --set overrides
//   hosts:                                        # optional; names checked against --host
//     robot: {}
//     base: {lcm_url: "udpm://239.255.76.67:7667?ttl=1"}
//   restart: {initial_backoff_s: 0.5, max_backoff_s: 10, reset_after_s: 30, max_restarts: 10}
//   stop_timeout_s: 5
//   modules:
//     - name: odometry
//       host: robot
//       program: hmcl-odometry                     # searched beside hmcl-launch, then on PATH
//       config: ../robots/nao/odometry.yaml        # relative to this file; becomes --config
//       args: ["--foo", "${LAUNCH_DIR}/x"]         # ${VAR}: --set values, LAUNCH_DIR, environment
//       restart: on_failure                        # never | on_failure (default) | always
//
// Every module gets `--lcm-url=URL` (unless `pass_lcm_url: false`) and LCM_DEFAULT_URL=URL.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace hmcl::launch {

enum class RestartPolicy { kNever, kOnFailure, kAlways };

struct RestartSettings {
  double initial_backoff_s = 0.5;  // wait before the first restart
  double max_backoff_s = 10.0;     // the wait doubles per quick crash, up to this
  double reset_after_s = 30.0;     // a run at least this long resets the wait
  int max_restarts = 10;           // per module; -1: unlimited
};

struct ModuleSpec {
  std::string name;
  std::string host;               // "" when the file names no host
  std::vector<std::string> argv;  // argv[0]: resolved program path, or a bare name for PATH
  std::map<std::string, std::string> env;
  std::string lcm_url;
  RestartPolicy restart = RestartPolicy::kOnFailure;
  double start_delay_s = 0.0;  // after the launcher starts
  bool stops_all = false;      // when it ends for good, stop the others (e.g. a log player)
};

struct LaunchPlan {
  std::string file;
  std::vector<ModuleSpec> modules;  // in file order = start order; stopped in reverse
  RestartSettings restart;
  double stop_timeout_s = 5.0;    // SIGTERM, then SIGKILL after this
  double stop_all_delay_s = 2.0;  // after a `stops_all` module ended, for in-flight messages
};

struct LoadOptions {
  std::string host;                              // "" = every module
  std::map<std::string, std::string> variables;  // --set NAME=VALUE
  std::vector<std::string> program_dirs;         // searched in order before PATH
};

// Reads and checks a launch file. Throws hmcl::ConfigError naming file, line and key for a
// missing or unknown key, a bad value, an unknown host or an undefined ${VAR}.
LaunchPlan loadLaunchPlan(const std::string& path, const LoadOptions& options);

// Where a bare program name is found: `dir/name` or `dir/../name/name` (the build tree) for each
// dir in order; "" when in none of them (then PATH decides at start).
std::string findProgram(const std::string& name, const std::vector<std::string>& dirs);

// "a b 'c d'" for messages and --dry-run.
std::string shellJoin(const std::vector<std::string>& argv);

}  // namespace hmcl::launch
