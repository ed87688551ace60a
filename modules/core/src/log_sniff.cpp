#include "hmcl/core/log_sniff.hpp"

#include "hmcl/core/exit_codes.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>

namespace hmcl {
namespace {

constexpr uint8_t kSyncWord[4] = {0xED, 0xA1, 0xDA, 0x01};  // big endian, as LCM writes it
constexpr size_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;

bool looksLikeText(const std::string& bytes) {
  for (unsigned char c : bytes)
    if (!std::isprint(c) && !std::isspace(c)) return false;
  return true;
}

}  // namespace

void requireLcmLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UnusableInputError(path + ": cannot open the log file");
  std::string head(64, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (head.empty()) throw UnusableInputError(path + ": the file is empty (0 bytes), not an LCM log");
  const bool sync = head.size() >= 4 && std::equal(kSyncWord, kSyncWord + 4, reinterpret_cast<const uint8_t*>(head.data()));
  if (!sync) {
    std::string what = "it does not start with LCM's sync word 0xEDA1DA01";
    if (looksLikeText(head)) {
      std::string start = head.substr(0, head.find('\n'));
      if (start.size() > 40) start = start.substr(0, 40) + "...";
      what = "it is a text file (starts with \"" + start + "\")";
    }
    throw UnusableInputError(path + ": not an LCM log: " + what + "; give a log written by lcm-logger or an hmcl app");
  }
  if (head.size() < kEventHeaderBytes) {
    throw UnusableInputError(path + ": " + std::to_string(head.size()) +
                             " bytes: too short for one LCM log event (a header alone is 28 bytes); the log is "
                             "truncated");
  }
}

}  // namespace hmcl
