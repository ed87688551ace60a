#include "hmcl/core/config_overrides.hpp"

#include "hmcl/core/exit_codes.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <sstream>

namespace hmcl {
namespace {

// "a.b.c" -> {a, b, c}; empty parts kept, so that "a..b" and "a." can be refused.
std::vector<std::string> keyParts(const std::string& key) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
    parts.push_back(key.substr(start, dot - start));
  parts.push_back(key.substr(start));
  return parts;
}

bool validKeyPart(const std::string& part) {
  if (part.empty()) return false;
  for (char c : part)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

std::vector<ConfigOverride> parseOverrides(const std::vector<std::string>& assignments) {
  std::vector<ConfigOverride> overrides;
  std::map<std::string, std::string> seen;
  for (const auto& text : assignments) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos) throw ConfigError("--set '" + text + "': expected KEY=VALUE, e.g. filter.num_particles=500");
    ConfigOverride o{text.substr(0, eq), text.substr(eq + 1)};
    const auto parts = keyParts(o.key);
    bool ok = true;
    for (const auto& p : parts) ok = ok && validKeyPart(p);
    if (!ok) throw ConfigError("--set '" + text + "': '" + o.key + "' is not a dotted config key like filter.num_particles");
    if (o.key == "include" || o.key.rfind("include.", 0) == 0) throw ConfigError("--set '" + text + "': include cannot be set from the command line");
    for (const auto& other : overrides) {
      const bool nested = other.key.rfind(o.key + ".", 0) == 0 || o.key.rfind(other.key + ".", 0) == 0;
      if (nested) throw ConfigError("--set " + other.key + " and --set " + o.key + " conflict (one contains the other)");
    }
    const auto it = seen.find(o.key);
    if (it != seen.end()) {
      if (it->second != o.value)
        throw ConfigError("--set " + o.key + " given twice with different values ('" + it->second + "' and '" + o.value + "')");
      continue;
    }
    seen[o.key] = o.value;
    overrides.push_back(o);
  }
  return overrides;
}

CLI::Option* addSetOption(CLI::App& app, std::vector<std::string>& assignments) {
  return app.add_option("--set", assignments,
                        "KEY=VALUE: override one config key, typed and checked like the file "
                        "(repeatable), e.g. --set filter.num_particles=1000");
}

Config loadConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  if (overrides.empty()) return path.empty() ? Config::fromString("{}") : Config::load(path);
  YAML::Node root(YAML::NodeType::Map);
  if (!path.empty()) root["include"] = std::filesystem::absolute(path).lexically_normal().string();
  for (const auto& o : overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::ParserException& e) {
      throw ConfigError("--set " + o.key + "=" + o.value + ": YAML syntax error in the value: " + e.msg);
    }
    if (!value || value.IsNull()) value = YAML::Node(o.value);  // "" stays an empty string
    const auto parts = keyParts(o.key);
    std::vector<YAML::Node> chain{root};
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node child = chain.back()[parts[i]];
      if (!child.IsMap()) chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      chain.push_back(chain.back()[parts[i]]);
    }
    chain.back()[parts.back()] = value;
  }
  YAML::Emitter out;
  out << root;
  return Config::fromString(out.c_str(), kSetOrigin);
}

bool isOverridden(const std::vector<ConfigOverride>& overrides, const std::string& key) {
  for (const auto& o : overrides)
    if (o.key == key || key.rfind(o.key + ".", 0) == 0) return true;
  return false;
}

void requireNoConflicts(const CLI::App& app, const std::vector<ConfigOverride>& overrides,
                        const std::vector<FlagForKey>& flags) {
  for (const auto& f : flags)
    if (app.count(f.flag) > 0 && isOverridden(overrides, f.key))
      throw UsageError(f.flag + " and --set " + f.key + " set the same thing: give one");
}

std::vector<ConfigOverride> parseCommandLineOverrides(const CLI::App& app, const std::vector<std::string>& assignments,
                                                      const std::vector<FlagForKey>& flags) {
  try {
    std::vector<ConfigOverride> overrides = parseOverrides(assignments);
    requireNoConflicts(app, overrides, flags);
    return overrides;
  } catch (const ConfigError& e) {
    throw UsageError(e.what());
  }
}

std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

}  // namespace hmcl
