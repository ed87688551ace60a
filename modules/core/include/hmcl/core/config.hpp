// Typed, checked access to YAML configuration files (library hmcl::config: yaml-cpp stays a
// private dependency, so code that reads a Config does not see yaml-cpp's headers).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hmcl {

// Any configuration problem. The message names the file (and line where known) and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A view of a YAML configuration: the whole file or one section of it.
//
// Keys are dotted paths ("filter.num_particles"). A top-level `include:` (a path or a list of
// paths, relative to the including file) layers other files below this one: a key is looked up
// in the including file first, then in the included files in order. Every key read is recorded,
// so that keys nobody asked for can be reported as unknown instead of being silently ignored.
class Config {
 public:
  // Loads `path` and its includes. Throws ConfigError for a missing file or a syntax error.
  static Config load(const std::string& path);
  // Parses YAML text; `origin` stands in for the file name in messages.
  static Config fromString(const std::string& yaml_text, const std::string& origin = "<string>");

  bool has(const std::string& key) const;

  // Required value; throws ConfigError when missing or of the wrong type.
  template <class T>
  T get(const std::string& key) const;
  // Optional value with a default.
  template <class T>
  T get(const std::string& key, const T& fallback) const;
  // Required / optional numeric value that must lie in [min, max].
  template <class T>
  T getInRange(const std::string& key, T min, T max) const;
  template <class T>
  T getInRange(const std::string& key, T min, T max, T fallback) const;
  // A sequence of numbers; `expected_size` 0 accepts any length.
  std::vector<double> getVector(const std::string& key, size_t expected_size = 0) const;
  // A rows × cols matrix given as a flat row-major list or a list of rows.
  Eigen::MatrixXd getMatrix(const std::string& key, int rows, int cols) const;
  // One of the allowed strings.
  std::string getChoice(const std::string& key, const std::vector<std::string>& allowed,
                        const std::string& fallback) const;
  // A file path; relative paths are resolved against the directory of the file that set it.
  std::string getPath(const std::string& key) const;
  std::string getPath(const std::string& key, const std::string& fallback) const;

  // A sub-mapping. `section` requires it; `sectionOrEmpty` gives an empty view when absent.
  Config section(const std::string& key) const;
  Config sectionOrEmpty(const std::string& key) const;
  // A list of mappings, one view per item (keys "key.0.x", "key.1.x", ...). A list belongs as a
  // whole to the first file that has it: items are not layered over an included file's list.
  std::vector<Config> sectionList(const std::string& key) const;

  // Keys present in the files (below this view) that were never read, as full dotted paths
  // with file and line, e.g. "nao.yaml:12: filter.num_partciles".
  std::vector<std::string> unknownKeys() const;
  // Throws ConfigError listing every unknown key.
  void requireAllKeysUsed() const;
  // Marks every key below `key` as used (for sections handed over as free-form data).
  void markUsed(const std::string& key) const;

  // The main file's path ("<string>" for fromString).
  const std::string& file() const;
  // The full dotted path of `key` inside this view.
  std::string fullKey(const std::string& key) const;

 private:
  // The parsed files (main file first, then includes) and the keys read so far, and a key's
  // place in them; defined in config.cpp, where the YAML nodes are.
  struct Shared;
  struct Found;

  Config(std::shared_ptr<Shared> shared, std::string prefix);
  Found find(const std::string& key) const;
  Found require(const std::string& key) const;
  std::string where(const Found& found, const std::string& key) const;
  template <class T>
  T convert(const Found& found, const std::string& key) const;
  void markKeyUsed(const std::string& full_key) const;

  std::shared_ptr<Shared> shared_;
  std::string prefix_;  // "" or "a.b." for a section
};

// Human-readable name of a config value type, used in error messages.
template <class T>
const char* configTypeName();

}  // namespace hmcl
