// hmcl-eval's reading of a result log for the harnesses: records on one channel, written into an
// LCM log around a short fixed ground truth and estimate, then read and evaluated as hmcl-eval does
// (hmcl::eval::readResultLog, Trajectory, evaluate).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hmcl::fuzz {

int evaluateRecords(const std::string& channel, const uint8_t* data, size_t size);
// hmcl-eval on an LCM log file as it is.
void evaluateLog(const std::string& path);

}  // namespace hmcl::fuzz
