// Bytes as a TUM trajectory file through hmcl::eval::readTum. hmcl::eval::EvalError is the only
// accepted failure.
#include "../harness.hpp"

#include "hmcl/eval/trajectory.hpp"

namespace hmcl::fuzz {

int tum(const uint8_t* data, size_t size) {
  const std::string path = scratchFile("t.tum", data, size);
  try {
    const eval::Trajectory t = eval::readTum(path);
    if (!t.empty()) t.interpolate((t.front().utime + t.back().utime) / 2);
  } catch (const eval::EvalError&) {
  }
  return 0;
}

}  // namespace hmcl::fuzz
