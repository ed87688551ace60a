#include "hmcl/core/data_paths.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace hmcl {
namespace fs = std::filesystem;

std::string dataDir() {
  if (const char* env = std::getenv("HMCL_DATA_DIR"); env && *env) {
    if (!fs::is_directory(env)) throw std::runtime_error(std::string("HMCL_DATA_DIR=") + env + " is not a folder");
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot locate this executable (/proc/self/exe); set HMCL_DATA_DIR");
  for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    const fs::path candidate = dir / "share" / "hmcl";
    if (fs::is_directory(candidate / "config", ec)) return candidate.string();
    if (dir == dir.root_path()) break;
  }
  throw std::runtime_error("no share/hmcl/config beside or above " + exe.string() +
                           " (install with cmake --install, or set HMCL_DATA_DIR to a folder holding config/)");
}

std::string dataFile(const std::string& relative) { return (fs::path(dataDir()) / relative).string(); }

}  // namespace hmcl
