// `--set key=value` on every app: one config key from the command line, over the file's value.
//
// The overrides form a YAML layer above the config file (like an including file), so a value is
// typed, range-checked and reported exactly as the same value in the file would be; errors name
// the key and say "--set"; a key nobody reads is reported as unknown.
#pragma once

#include "hmcl/core/config.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace hmcl {

// The pseudo file name messages give for values that came from --set.
inline const std::string kSetOrigin = "--set";

struct ConfigOverride {
  std::string key;    // dotted path, e.g. "filter.num_particles"
  std::string value;  // YAML text, e.g. "500", "[1, 2, 0, 0, 0, 0]", "laser"
};

// "filter.num_particles=500" -> {key, value}. Throws ConfigError for a missing '=', an empty or
// malformed key, or the same key given twice with different values.
std::vector<ConfigOverride> parseOverrides(const std::vector<std::string>& assignments);

// Adds the repeatable --set option to `app`, collecting into `assignments`.
CLI::Option* addSetOption(CLI::App& app, std::vector<std::string>& assignments);

// The config file at `path` (none: an empty config) with `overrides` layered above it.
Config loadConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);

// True when `key` (a full dotted path) or a section above it was given by --set.
bool isOverridden(const std::vector<ConfigOverride>& overrides, const std::string& key);

// A flag that sets a config key (e.g. {"--form", "calibration.fit.form"}): the flag wins over the
// file; the flag together with --set of its key is a conflict (UsageError naming both).
struct FlagForKey {
  std::string flag, key;
};
void requireNoConflicts(const CLI::App& app, const std::vector<ConfigOverride>& overrides,
                        const std::vector<FlagForKey>& flags);

// parseOverrides + requireNoConflicts for an app's command line; every problem is a UsageError.
std::vector<ConfigOverride> parseCommandLineOverrides(const CLI::App& app, const std::vector<std::string>& assignments,
                                                      const std::vector<FlagForKey>& flags);

// Parses argv into `app`. Returns the exit code when parsing ends the run (--help: kExitOk, a bad
// command line: the message on stderr and kExitUsage), nothing when the app should go on.
std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv);

}  // namespace hmcl
