#include "hmcl/launch/launch_plan.hpp"

#include "hmcl/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace hmcl::launch {
namespace {

namespace fs = std::filesystem;

// Checked access to one YAML mapping of the launch file, with file:line in every error.
class Node {
 public:
  Node(const std::string& file, YAML::Node node, std::string key) : file_(file), node_(node), key_(std::move(key)) {}

  [[noreturn]] void fail(const std::string& what) const {
    std::string where = file_;
    if (node_.Mark().line >= 0) where += ":" + std::to_string(node_.Mark().line + 1);
    throw ConfigError(where + ": " + (key_.empty() ? "" : "key '" + key_ + "': ") + what);
  }
  bool has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  Node child(const std::string& key) const {
    used_.insert(key);
    return Node(file_, node_[key], key_.empty() ? key : key_ + "." + key);
  }
  Node item(size_t i) const { return Node(file_, node_[i], key_ + "[" + std::to_string(i) + "]"); }
  size_t size() const { return node_.size(); }
  bool isMap() const { return node_.IsMap(); }
  bool isList() const { return node_.IsSequence(); }
  bool isNull() const { return node_.IsNull(); }

  template <class T>
  T as() const {
    if (!node_.IsScalar()) fail("expected a single value");
    try {
      return node_.as<T>();
    } catch (const YAML::BadConversion&) {
      fail("cannot read '" + node_.Scalar() + "' as " + configTypeName<T>());
    }
  }
  template <class T>
  T get(const std::string& key, const T& fallback) const {
    return has(key) ? child(key).as<T>() : fallback;
  }
  double getRange(const std::string& key, double min, double max, double fallback) const {
    if (!has(key)) return fallback;
    const Node c = child(key);
    const double v = c.as<double>();
    if (!(v >= min && v <= max)) c.fail("must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
  }
  std::vector<std::string> mapKeys() const {
    std::vector<std::string> keys;
    for (const auto& kv : node_) keys.push_back(kv.first.as<std::string>());
    return keys;
  }
  std::vector<std::string> strings(const std::string& key) const {
    std::vector<std::string> out;
    if (!has(key)) return out;
    const Node list = child(key);
    if (!list.isList()) list.fail("expected a list of strings");
    for (size_t i = 0; i < list.size(); ++i) out.push_back(list.item(i).as<std::string>());
    return out;
  }
  // Unknown keys are errors: a misspelt `restart` must not silently mean the default.
  void requireKnown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!used_.count(key)) Node(file_, kv.first, key_.empty() ? key : key_ + "." + key).fail("unknown key");
    }
  }

 private:
  std::string file_;
  YAML::Node node_;
  std::string key_;
  mutable std::set<std::string> used_;
};

// Expands ${NAME} from the --set variables, then the environment. `lenient` (modules of other
// hosts) keeps undefined ones as they are: their variables are set on their own host.
std::string expand(const Node& where, const std::string& text, const std::map<std::string, std::string>& variables,
                   bool lenient = false) {
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = text.find("${", pos);
    if (open == std::string::npos) break;
    const size_t close = text.find('}', open);
    if (close == std::string::npos) where.fail("unterminated ${ in '" + text + "'");
    out += text.substr(pos, open - pos);
    const std::string name = text.substr(open + 2, close - open - 2);
    if (auto it = variables.find(name); it != variables.end()) {
      out += it->second;
    } else if (const char* value = std::getenv(name.c_str())) {
      out += value;
    } else if (lenient) {
      out += text.substr(open, close - open + 1);
    } else {
      where.fail("undefined variable ${" + name + "} (define it with --set " + name + "=VALUE)");
    }
    pos = close + 1;
  }
  return out + text.substr(pos);
}

RestartPolicy parsePolicy(const Node& node) {
  const std::string text = node.as<std::string>();
  if (text == "never") return RestartPolicy::kNever;
  if (text == "on_failure") return RestartPolicy::kOnFailure;
  if (text == "always") return RestartPolicy::kAlways;
  node.fail("expected one of never, on_failure, always; got '" + text + "'");
}

std::string absoluteFrom(const fs::path& dir, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : (dir / p)).lexically_normal().string();
}

}  // namespace

std::string findProgram(const std::string& name, const std::vector<std::string>& dirs) {
  for (const auto& dir : dirs) {
    for (const fs::path& candidate : {fs::path(dir) / name, fs::path(dir) / ".." / name / name}) {
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
        return candidate.lexically_normal().string();
    }
  }
  return "";
}

std::string shellJoin(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& arg : argv) {
    const bool plain = !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?;&|<>()[]{}!#~") == std::string::npos;
    std::string quoted = "'";
    for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += (out.empty() ? "" : " ") + (plain ? arg : quoted + "'");
  }
  return out;
}

LaunchPlan loadLaunchPlan(const std::string& path, const LoadOptions& options) {
  YAML::Node root_yaml;
  try {
    root_yaml = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open launch file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  const Node root(path, root_yaml, "");
  if (!root.isMap()) root.fail("a launch file is a mapping with a 'modules' list");
  const fs::path dir = fs::absolute(path).parent_path();
  std::map<std::string, std::string> variables = options.variables;
  variables.emplace("LAUNCH_DIR", dir.lexically_normal().string());
  if (root.has("variables")) {  // defaults; --set wins
    const Node v = root.child("variables");
    if (!v.isMap()) v.fail("expected a mapping NAME: default value");
    for (const auto& name : v.mapKeys()) variables.emplace(name, v.child(name).as<std::string>());
  }

  LaunchPlan plan;
  plan.file = path;
  const std::string default_url = root.get<std::string>("lcm_url", "");
  plan.stop_timeout_s = root.getRange("stop_timeout_s", 0.0, 600.0, plan.stop_timeout_s);
  plan.stop_all_delay_s = root.getRange("stop_all_delay_s", 0.0, 600.0, plan.stop_all_delay_s);
  if (root.has("restart")) {
    const Node r = root.child("restart");
    RestartSettings& s = plan.restart;
    s.initial_backoff_s = r.getRange("initial_backoff_s", 0.0, 3600.0, s.initial_backoff_s);
    s.max_backoff_s =
        r.getRange("max_backoff_s", s.initial_backoff_s, 3600.0, std::max(s.max_backoff_s, s.initial_backoff_s));
    s.reset_after_s = r.getRange("reset_after_s", 0.0, 86400.0, s.reset_after_s);
    s.max_restarts = static_cast<int>(r.getRange("max_restarts", -1.0, 1e6, s.max_restarts));
    r.requireKnown();
  }

  std::map<std::string, std::string> host_urls;
  std::set<std::string> hosts;
  if (root.has("hosts")) {
    const Node h = root.child("hosts");
    if (!h.isMap()) h.fail("expected a mapping of host names");
    for (const auto& name : h.mapKeys()) {
      hosts.insert(name);
      const Node host = h.child(name);
      if (host.isNull()) continue;
      if (!host.isMap()) host.fail("expected a mapping (lcm_url) or nothing");
      if (host.has("lcm_url")) host_urls[name] = expand(host, host.child("lcm_url").as<std::string>(), variables);
      host.requireKnown();
    }
  }
  if (!options.host.empty() && !hosts.empty() && !hosts.count(options.host)) {
    root.child("hosts").fail("host '" + options.host + "' is not listed");
  }

  if (!root.has("modules")) root.fail("missing required key 'modules'");
  const Node modules = root.child("modules");
  if (!modules.isList()) modules.fail("expected a list of modules");
  std::set<std::string> names;
  for (size_t i = 0; i < modules.size(); ++i) {
    const Node m = modules.item(i);
    if (!m.isMap()) m.fail("expected a mapping with name and program");
    ModuleSpec spec;
    if (!m.has("name")) m.fail("missing required key 'name'");
    spec.name = m.child("name").as<std::string>();
    if (!names.insert(spec.name).second) m.child("name").fail("module name '" + spec.name + "' used twice");
    spec.host = m.get<std::string>("host", "");
    if (!hosts.empty() && !spec.host.empty() && !hosts.count(spec.host))
      m.child("host").fail("host '" + spec.host + "' is not listed under 'hosts'");
    // Modules of other hosts are checked for structure only.
    const bool selected = options.host.empty() || spec.host == options.host;
    const auto expandHere = [&](const Node& where, const std::string& text) {
      return expand(where, text, variables, !selected);
    };
    if (!m.has("program")) m.fail("missing required key 'program'");
    const std::string program = expandHere(m, m.child("program").as<std::string>());
    std::string resolved = program;
    if (program.find('/') != std::string::npos) {
      resolved = absoluteFrom(dir, program);
    } else if (const std::string found = findProgram(program, options.program_dirs); !found.empty()) {
      resolved = found;
    }
    spec.argv.push_back(resolved);
    if (m.has("config")) {
      const Node c = m.child("config");
      const std::string config = absoluteFrom(dir, expandHere(c, c.as<std::string>()));
      if (selected && !fs::exists(config)) c.fail("no such file: " + config);
      spec.argv.push_back("--config");
      spec.argv.push_back(config);
    }
    spec.lcm_url = m.has("lcm_url")             ? expandHere(m, m.child("lcm_url").as<std::string>())
                   : host_urls.count(spec.host) ? host_urls[spec.host]
                                                : expand(root, default_url, variables);
    if (m.get<bool>("pass_lcm_url", true) && !spec.lcm_url.empty()) spec.argv.push_back("--lcm-url=" + spec.lcm_url);
    for (const auto& arg : m.strings("args")) spec.argv.push_back(expandHere(m, arg));
    if (!spec.lcm_url.empty()) spec.env["LCM_DEFAULT_URL"] = spec.lcm_url;
    if (m.has("env")) {
      const Node e = m.child("env");
      if (!e.isMap()) e.fail("expected a mapping NAME: value");
      for (const auto& name : e.mapKeys()) spec.env[name] = expandHere(e, e.child(name).as<std::string>());
    }
    if (m.has("restart")) spec.restart = parsePolicy(m.child("restart"));
    spec.start_delay_s = m.getRange("start_delay_s", 0.0, 3600.0, 0.0);
    spec.stops_all = m.get<bool>("stops_all", false);
    m.requireKnown();
    if (selected) plan.modules.push_back(std::move(spec));
  }
  root.requireKnown();
  return plan;
}

}  // namespace hmcl::launch
