#include "hmcl/core/output_file.hpp"

#include "hmcl/core/exit_codes.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <system_error>

namespace hmcl {
namespace fs = std::filesystem;

void refuseOutputOverInputs(const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  for (const auto& input : inputs) {
    if (input.empty()) continue;
    std::error_code ec;
    // fs::equivalent compares device and inode of the files the paths resolve to.
    if (fs::equivalent(output, input, ec) && !ec) {
      throw RefusedOutputError(output + " is the same file as the input " + input +
                               "; refusing to overwrite an input (choose another output path)");
    }
  }
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  static std::atomic<int> counter{0};
  const fs::path target(path_);
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(folder)) throw std::runtime_error(path_ + ": cannot write: the folder " + folder.string() + " does not exist");
  // Same folder as the target, so the final rename stays on one file system (atomic).
  // The extension stays last: writers that choose the format by it (PCL) see the right one.
  temp_path_ = (target.parent_path() / ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(counter++) + target.extension().string()))
                   .string();
}

OutputFile::OutputFile(OutputFile&& other) noexcept
    : path_(std::move(other.path_)), temp_path_(std::move(other.temp_path_)), done_(other.done_) {
  other.done_ = true;
}

OutputFile::~OutputFile() { discard(); }

void OutputFile::commit() {
  if (done_) return;
  std::error_code ec;
  fs::rename(temp_path_, path_, ec);
  if (ec) {
    discard();
    throw std::runtime_error(path_ + ": cannot write (" + ec.message() + ")");
  }
  done_ = true;
}

void OutputFile::discard() noexcept {
  if (done_) return;
  std::error_code ec;
  fs::remove(temp_path_, ec);
  done_ = true;
}

}  // namespace hmcl
