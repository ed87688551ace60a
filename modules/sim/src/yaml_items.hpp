// Checked reading of list items (walls, boxes, path segments) that hmcl::Config does not index:
// every error names file:line and the full key, unknown keys in an item are errors.
#pragma once

#include "hmcl/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

namespace hmcl::sim::detail {

class YamlItem {
 public:
  YamlItem(YAML::Node node, std::string file, std::string key)
      : node_(node), file_(std::move(file)), key_(std::move(key)) {}

  std::string where(const std::string& sub = "") const {
    const YAML::Node& at = (!sub.empty() && node_.IsMap() && node_[sub]) ? node_[sub] : node_;
    const int line = at.Mark().line;
    return file_ + (line >= 0 ? ":" + std::to_string(line + 1) : "") + ": key '" + key_ +
           (sub.empty() ? "" : "." + sub) + "'";
  }
  [[noreturn]] void fail(const std::string& sub, const std::string& what) const {
    throw ConfigError(where(sub) + ": " + what);
  }

  bool isMap() const { return node_.IsMap(); }
  bool isScalar() const { return node_.IsScalar(); }
  bool has(const std::string& sub) const { return node_.IsMap() && node_[sub]; }
  const YAML::Node& node() const { return node_; }
  // The raw value of `sub` (marked as read), for nested lists the typed readers do not cover.
  YAML::Node child(const std::string& sub) const {
    used_.insert(sub);
    if (!has(sub)) fail("", "missing required key '" + sub + "'");
    return node_[sub];
  }

  double scalarNumber() const {
    try {
      return node_.as<double>();
    } catch (const YAML::Exception&) {
      fail("", "expected a number");
    }
  }
  double number(const std::string& sub) const {
    used_.insert(sub);
    if (!has(sub)) fail("", "missing required key '" + sub + "'");
    try {
      return node_[sub].as<double>();
    } catch (const YAML::Exception&) {
      fail(sub, "expected a number");
    }
  }
  double number(const std::string& sub, double fallback) const {
    return has(sub) ? number(sub) : (used_.insert(sub), fallback);
  }
  double positive(const std::string& sub, double fallback = -1.0) const {
    const double v = (fallback < 0.0) ? number(sub) : number(sub, fallback);
    if (!(v > 0.0)) fail(sub, "must be > 0, got " + std::to_string(v));
    return v;
  }
  bool flag(const std::string& sub, bool fallback) const {
    used_.insert(sub);
    if (!has(sub)) return fallback;
    try {
      return node_[sub].as<bool>();
    } catch (const YAML::Exception&) {
      fail(sub, "expected true or false");
    }
  }
  std::string text(const std::string& sub, const std::string& fallback) const {
    used_.insert(sub);
    if (!has(sub)) return fallback;
    return node_[sub].as<std::string>();
  }
  std::vector<double> vector(const std::string& sub, size_t n) const {
    used_.insert(sub);
    if (!has(sub)) fail("", "missing required key '" + sub + "'");
    const YAML::Node v = node_[sub];
    if (!v.IsSequence() || v.size() != n) fail(sub, "expected a list of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    try {
      for (const auto& x : v) out.push_back(x.as<double>());
    } catch (const YAML::Exception&) {
      fail(sub, "expected a list of " + std::to_string(n) + " numbers");
    }
    return out;
  }
  // Throws naming the first key of this item that was never read.
  void finish() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (!used_.count(k)) {
        throw ConfigError(file_ + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" + key_ + "." + k +
                          "'");
      }
    }
  }

 private:
  YAML::Node node_;
  std::string file_, key_;
  mutable std::set<std::string> used_;
};

// The list at dotted `key` of the config's main file as items (empty if absent); marks it used.
inline std::vector<YamlItem> listItems(const Config& config, const std::string& key) {
  std::vector<YamlItem> items;
  if (!config.has(key)) return items;
  YAML::Node node = YAML::LoadFile(config.file());
  std::string full = config.fullKey(key);
  size_t start = 0;
  while (true) {
    const size_t dot = full.find('.', start);
    const std::string part = full.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    node.reset(node[part]);
    if (!node) throw ConfigError(config.file() + ": key '" + full + "' must be set in this file (not in an include)");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  config.markUsed(key);
  if (!node.IsSequence()) {
    throw ConfigError(config.file() + ":" + std::to_string(node.Mark().line + 1) + ": key '" + full +
                      "': expected a list");
  }
  for (size_t i = 0; i < node.size(); ++i)
    items.emplace_back(node[i], config.file(), full + "[" + std::to_string(i) + "]");
  return items;
}

}  // namespace hmcl::sim::detail
