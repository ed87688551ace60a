#include "hmcl/core/lcm_log.hpp"

#include <filesystem>

namespace hmcl {

LogWriter::LogWriter(const std::string& path) : path_(path) {
  log_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!log_->good()) throw LogError(path + ": cannot create LCM log file");
}

void LogWriter::writeRaw(const std::string& channel, int64_t timestamp_us, const void* data, int size) {
  lcm::LogEvent event;
  event.eventnum = 0;  // assigned by LCM
  event.timestamp = timestamp_us;
  event.channel = channel;
  event.datalen = size;
  event.data = const_cast<void*>(data);
  if (log_->writeEvent(&event) != 0) throw LogError(path_ + ": write failed");
}

LogReader::LogReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw LogError(path + ": no such LCM log file");
  size_ = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  log_ = std::make_unique<lcm::LogFile>(path, "r");
  if (!log_->good()) throw LogError(path + ": cannot open LCM log file");
}

const lcm::LogEvent* LogReader::next() { return log_->readNextEvent(); }

int64_t LogReader::position() {
  FILE* f = log_->getFilePtr();
  return f ? static_cast<int64_t>(std::ftell(f)) : size_;
}

}  // namespace hmcl
