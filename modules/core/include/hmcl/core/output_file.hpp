// Outputs that never destroy inputs: an output path that resolves to an input (same file by
// device and inode, so also through symlinks and hard links) is refused, and every output is
// written to a temporary file in the same folder and renamed over the target only on success, so
// a crash or Ctrl-C leaves the old file (or none) in place, never a truncated one.
#pragma once

#include <string>
#include <vector>

namespace hmcl {

// Throws RefusedOutputError ("OUT is the same file as the input IN") when `output` and one of
// `inputs` are the same existing file. Empty paths are ignored.
void refuseOutputOverInputs(const std::string& output, const std::vector<std::string>& inputs);

// A file being written: write to tempPath(), then commit() renames it to path(). Without commit()
// the temporary file is removed (destructor), and path() is left untouched.
class OutputFile {
 public:
  explicit OutputFile(std::string path);
  OutputFile(OutputFile&& other) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return temp_path_; }
  // Renames the temporary file to path(); throws std::runtime_error naming the file on failure.
  void commit();
  // Removes the temporary file now.
  void discard() noexcept;

 private:
  std::string path_, temp_path_;
  bool done_ = false;
};

}  // namespace hmcl
