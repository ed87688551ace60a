#include "hmcl/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace hmcl {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(key);
  while (std::getline(stream, part, '.')) parts.push_back(part);
  return parts;
}

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

std::string lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? ":" + std::to_string(mark.line + 1) : "";
}

constexpr int kMaxIncludeDepth = 8;

// The layer of command-line `--set` values (config_overrides.hpp): no line numbers, and never
// "the main file" of a config.
bool fromCommandLine(const std::string& file) { return file == "--set"; }

}  // namespace

struct Config::Shared {
  struct Layer {
    std::string file;
    YAML::Node root;
  };
  std::vector<Layer> layers;  // main file first, then includes
  std::set<std::string> used;
  std::set<std::string> item_lists;  // lists read by sectionList: their items' keys are checked too

  void loadLayers(const std::string& path, int depth);
  void addLayer(YAML::Node root, const std::string& file, int depth);
  void markUsed(const std::string& full_key);
  void markUsedRecursive(const std::string& full_key, const YAML::Node& node);
};

struct Config::Found {
  const Shared::Layer* layer = nullptr;
  YAML::Node node;
};

template <> const char* configTypeName<double>() { return "a number"; }
template <> const char* configTypeName<float>() { return "a number"; }
template <> const char* configTypeName<int>() { return "an integer"; }
template <> const char* configTypeName<int64_t>() { return "an integer"; }
template <> const char* configTypeName<unsigned>() { return "a non-negative integer"; }
template <> const char* configTypeName<size_t>() { return "a non-negative integer"; }
template <> const char* configTypeName<bool>() { return "a boolean (true/false)"; }
template <> const char* configTypeName<std::string>() { return "a string"; }

Config::Config(std::shared_ptr<Shared> shared, std::string prefix)
    : shared_(std::move(shared)), prefix_(std::move(prefix)) {}

void Config::Shared::addLayer(YAML::Node root, const std::string& file, int depth) {
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(file + ": the top level must be a mapping of keys");
  YAML::Node includes = root["include"];
  layers.push_back({file, root});
  if (!includes) return;
  used.insert("include");
  std::vector<std::string> paths;
  if (includes.IsScalar()) {
    paths.push_back(includes.Scalar());
  } else if (includes.IsSequence()) {
    for (const auto& item : includes) {
      // as<std::string>() throws YAML::BadConversion on a map or list item (found by fuzz_config).
      if (!item.IsScalar())
        throw ConfigError(file + lineOf(item) + ": key 'include': every list item must be a path");
      paths.push_back(item.Scalar());
    }
  } else {
    throw ConfigError(file + lineOf(includes) + ": key 'include': expected a path or a list of paths");
  }
  const fs::path base = file == "<string>" ? fs::current_path() : fs::path(file).parent_path();
  for (const auto& p : paths) {
    const fs::path resolved = fs::path(p).is_absolute() ? fs::path(p) : base / p;
    if (depth >= kMaxIncludeDepth) throw ConfigError(file + ": includes nested too deeply (cycle?) at '" + p + "'");
    const std::string included = resolved.lexically_normal().string();
    if (!fs::exists(included))  // name the including file: that is where the wrong path is written
      throw ConfigError(file + lineOf(includes) + ": include '" + p + "': no such file " + included);
    if (fs::is_directory(included))
      throw ConfigError(file + lineOf(includes) + ": include '" + p + "': " + included + " is a directory, not a file");
    loadLayers(included, depth + 1);
  }
}

void Config::Shared::loadLayers(const std::string& path, int depth) {
  if (fs::is_directory(path)) throw ConfigError(path + ": is a directory, not a config file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file (" + (fs::exists(path) ? "not readable" : "no such file") + ")");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": YAML syntax error: " + e.msg);
  } catch (const std::ios_base::failure& e) {  // a read error under yaml-cpp (found by fuzzing)
    throw ConfigError(path + ": cannot read config file (" + e.what() + ")");
  }
  addLayer(root, path, depth);
}

Config Config::load(const std::string& path) {
  auto shared = std::make_shared<Shared>();
  shared->loadLayers(path, 0);
  return Config(shared, "");
}

Config Config::fromString(const std::string& yaml_text, const std::string& origin) {
  auto shared = std::make_shared<Shared>();
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  shared->addLayer(root, origin, 0);
  return Config(shared, "");
}

std::string Config::fullKey(const std::string& key) const { return prefix_ + key; }
const std::string& Config::file() const {
  for (const Shared::Layer& layer : shared_->layers)
    if (!fromCommandLine(layer.file)) return layer.file;
  return shared_->layers.front().file;
}

Config::Found Config::find(const std::string& key) const {
  const auto parts = splitKey(fullKey(key));
  for (const Shared::Layer& layer : shared_->layers) {
    YAML::Node node = layer.root;  // yaml-cpp nodes are handles; reassigning a copy is safe
    bool ok = true, in_list = false;
    for (const auto& part : parts) {
      YAML::Node child;
      if (node.IsSequence() && !part.empty() && part.find_first_not_of("0123456789") == std::string::npos) {
        // "list.3.key": a list belongs as a whole to the first file that has it (no per-element layering).
        in_list = true;
        const size_t index = std::stoul(part);
        if (index < node.size()) child = node[index];
      } else if (node.IsMap()) {
        child = node[part];
      }
      if (!child) {
        ok = false;
        break;
      }
      node.reset(child);
    }
    if (ok) return {&layer, node};
    if (in_list) return {};
  }
  return {};
}

Config::Found Config::require(const std::string& key) const {
  Found found = find(key);
  if (!found.layer) throw ConfigError(file() + ": missing required key '" + fullKey(key) + "'");
  return found;
}

std::string Config::where(const Found& found, const std::string& key) const {
  return found.layer->file + (fromCommandLine(found.layer->file) ? "" : lineOf(found.node)) + ": key '" +
         fullKey(key) + "'";
}

bool Config::has(const std::string& key) const { return find(key).layer != nullptr; }

template <class T>
T Config::convert(const Found& found, const std::string& key) const {
  markKeyUsed(fullKey(key));
  if (!found.node.IsScalar()) {
    throw ConfigError(where(found, key) + ": expected " + configTypeName<T>() + ", got " + describe(found.node));
  }
  try {
    T value = found.node.as<T>();
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(value)) throw YAML::BadConversion(found.node.Mark());
    }
    return value;
  } catch (const YAML::BadConversion&) {
    throw ConfigError(where(found, key) + ": expected " + configTypeName<T>() + ", got " + describe(found.node));
  }
}

template <class T>
T Config::get(const std::string& key) const {
  return convert<T>(require(key), key);
}

template <class T>
T Config::get(const std::string& key, const T& fallback) const {
  const Found found = find(key);
  return found.layer ? convert<T>(found, key) : fallback;
}

template <class T>
T Config::getInRange(const std::string& key, T min, T max) const {
  const Found found = require(key);
  const T value = convert<T>(found, key);
  if (value < min || value > max) {
    std::ostringstream msg;
    msg << where(found, key) << ": value " << value << " is out of range [" << min << ", " << max << "]";
    throw ConfigError(msg.str());
  }
  return value;
}

template <class T>
T Config::getInRange(const std::string& key, T min, T max, T fallback) const {
  return has(key) ? getInRange<T>(key, min, max) : fallback;
}

std::vector<double> Config::getVector(const std::string& key, size_t expected_size) const {
  const Found found = require(key);
  markKeyUsed(fullKey(key));
  if (!found.node.IsSequence()) throw ConfigError(where(found, key) + ": expected a list of numbers, got " + describe(found.node));
  std::vector<double> values;
  for (const auto& item : found.node) {
    try {
      values.push_back(item.as<double>());
    } catch (const YAML::BadConversion&) {
      throw ConfigError(where(found, key) + ": expected a list of numbers, found " + describe(item));
    }
  }
  if (expected_size != 0 && values.size() != expected_size) {
    throw ConfigError(where(found, key) + ": expected " + std::to_string(expected_size) + " numbers, got " +
                      std::to_string(values.size()));
  }
  return values;
}

Eigen::MatrixXd Config::getMatrix(const std::string& key, int rows, int cols) const {
  const Found found = require(key);
  markKeyUsed(fullKey(key));
  std::vector<double> flat;
  const std::string expected = "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
  if (!found.node.IsSequence()) throw ConfigError(where(found, key) + ": " + expected + ", got " + describe(found.node));
  try {
    for (const auto& item : found.node) {
      if (item.IsSequence()) {
        if (static_cast<int>(item.size()) != cols) throw ConfigError(where(found, key) + ": " + expected + ", a row has " + std::to_string(item.size()) + " entries");
        for (const auto& v : item) flat.push_back(v.as<double>());
      } else {
        flat.push_back(item.as<double>());
      }
    }
  } catch (const YAML::BadConversion&) {
    throw ConfigError(where(found, key) + ": " + expected + " of numbers");
  }
  if (static_cast<int>(flat.size()) != rows * cols) {
    throw ConfigError(where(found, key) + ": " + expected + ", got " + std::to_string(flat.size()) + " numbers");
  }
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = flat[r * cols + c];
  return m;
}

std::string Config::getChoice(const std::string& key, const std::vector<std::string>& allowed,
                              const std::string& fallback) const {
  const Found found = find(key);
  if (!found.layer) return fallback;
  const std::string value = convert<std::string>(found, key);
  for (const auto& a : allowed)
    if (a == value) return value;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw ConfigError(where(found, key) + ": '" + value + "' is not one of: " + list);
}

std::string Config::getPath(const std::string& key) const {
  const Found found = require(key);
  const std::string value = convert<std::string>(found, key);
  if (fs::path(value).is_absolute() || found.layer->file == "<string>") return value;
  return (fs::path(found.layer->file).parent_path() / value).lexically_normal().string();
}

std::string Config::getPath(const std::string& key, const std::string& fallback) const {
  return has(key) ? getPath(key) : fallback;
}

Config Config::section(const std::string& key) const {
  const Found found = require(key);
  if (!found.node.IsMap()) throw ConfigError(where(found, key) + ": expected a mapping, got " + describe(found.node));
  markKeyUsed(fullKey(key));
  return Config(shared_, fullKey(key) + ".");
}

std::vector<Config> Config::sectionList(const std::string& key) const {
  const Found found = require(key);
  if (!found.node.IsSequence()) throw ConfigError(where(found, key) + ": expected a list, got " + describe(found.node));
  markKeyUsed(fullKey(key));
  shared_->item_lists.insert(fullKey(key));
  std::vector<Config> items;
  for (size_t i = 0; i < found.node.size(); ++i) {
    if (!found.node[i].IsMap())
      throw ConfigError(where(found, key) + ": item " + std::to_string(i) + ": expected a mapping, got " +
                        describe(found.node[i]));
    items.push_back(Config(shared_, fullKey(key) + "." + std::to_string(i) + "."));
  }
  return items;
}

Config Config::sectionOrEmpty(const std::string& key) const {
  if (has(key)) return section(key);
  return Config(shared_, fullKey(key) + ".");
}

void Config::Shared::markUsed(const std::string& full_key) {
  // A key counts as used together with every mapping above it.
  for (size_t dot = full_key.find('.'); dot != std::string::npos; dot = full_key.find('.', dot + 1))
    used.insert(full_key.substr(0, dot));
  used.insert(full_key);
}

void Config::Shared::markUsedRecursive(const std::string& full_key, const YAML::Node& node) {
  markUsed(full_key);
  if (node.IsMap())
    for (const auto& kv : node) markUsedRecursive(full_key + "." + kv.first.Scalar(), kv.second);
}

void Config::markKeyUsed(const std::string& full_key) const { shared_->markUsed(full_key); }

void Config::markUsed(const std::string& key) const {
  const Found found = find(key);
  if (found.layer) shared_->markUsedRecursive(fullKey(key), found.node);
}

std::vector<std::string> Config::unknownKeys() const {
  std::vector<std::string> unknown;
  std::set<std::string> reported;
  // Walks every mapping; a key is unknown when neither it nor any key below it was read.
  std::function<void(const YAML::Node&, const std::string&, const std::string&)> walk =
      [&](const YAML::Node& node, const std::string& path, const std::string& file) {
        if (node.IsSequence()) {  // a list of mappings read by sectionList: its items' keys count
          if (!shared_->item_lists.count(path)) return;
          const Found owner = Config(shared_, "").find(path);
          if (!owner.layer || owner.layer->file != file) return;  // overridden by another file's list
          for (size_t i = 0; i < node.size(); ++i)
            if (node[i].IsMap()) walk(node[i], path + "." + std::to_string(i), file);
          return;
        }
        for (const auto& kv : node) {
          const std::string key = path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar();
          if (key.rfind(prefix_, 0) != 0 && prefix_.rfind(key + ".", 0) != 0) continue;  // outside this view
          if (shared_->used.count(key)) {
            if (kv.second.IsMap() || kv.second.IsSequence()) walk(kv.second, key, file);
            continue;
          }
          if (kv.second.IsMap() && prefix_.rfind(key + ".", 0) == 0) {
            walk(kv.second, key, file);
            continue;
          }
          if (reported.insert(key).second) unknown.push_back(file + (fromCommandLine(file) ? "" : lineOf(kv.first)) + ": " + key);
        }
      };
  for (const Shared::Layer& layer : shared_->layers) walk(layer.root, "", layer.file);
  return unknown;
}

void Config::requireAllKeysUsed() const {
  const auto unknown = unknownKeys();
  if (unknown.empty()) return;
  std::string msg = "unknown config key" + std::string(unknown.size() > 1 ? "s" : "") + " (misspelt or unused):";
  for (const auto& u : unknown) msg += "\n  " + u;
  throw ConfigError(msg);
}

#define HMCL_CONFIG_INSTANTIATE(T)                                          \
  template T Config::get<T>(const std::string&) const;                      \
  template T Config::get<T>(const std::string&, const T&) const;            \
  template T Config::getInRange<T>(const std::string&, T, T) const;         \
  template T Config::getInRange<T>(const std::string&, T, T, T) const;
HMCL_CONFIG_INSTANTIATE(double)
HMCL_CONFIG_INSTANTIATE(float)
HMCL_CONFIG_INSTANTIATE(int)
HMCL_CONFIG_INSTANTIATE(int64_t)
HMCL_CONFIG_INSTANTIATE(size_t)
template std::string Config::get<std::string>(const std::string&) const;
template std::string Config::get<std::string>(const std::string&, const std::string&) const;
template bool Config::get<bool>(const std::string&) const;
template bool Config::get<bool>(const std::string&, const bool&) const;
#undef HMCL_CONFIG_INSTANTIATE

}  // namespace hmcl
