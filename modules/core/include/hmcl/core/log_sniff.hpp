// "Is this an LCM log?" — checked before a batch run, so a text file, an empty file or a truncated
// one is reported as such instead of giving an empty result.
#pragma once

#include <string>

namespace hmcl {

// Throws UnusableInputError naming `path` unless it starts with a complete LCM log event header
// (sync word 0xEDA1DA01, event number, timestamp, channel and data lengths: 28 bytes).
void requireLcmLog(const std::string& path);

}  // namespace hmcl
