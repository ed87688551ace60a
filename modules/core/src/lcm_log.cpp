#include "hmcl/core/lcm_log.hpp"

#include <cstdint>
#include <cstdio>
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

const lcm::LogEvent* LogReader::next() {
  // liblcm allocates an event's channel and data sizes as its header gives them before it reads
  // them: a damaged header made it calloc 1.2 GB (found by fuzz_lcm_log). Peek at the next header
  // the way liblcm finds it (the sync word at any byte), and end the log where an event claims
  // more bytes than the file has left, as liblcm ends it when the bytes are missing.
  FILE* f = log_->getFilePtr();
  if (f) {
    const long start = std::ftell(f);
    uint32_t sync = 0;
    int c = 0;
    while (sync != 0xEDA1DA01u && (c = std::fgetc(f)) != EOF) sync = (sync << 8) | static_cast<uint32_t>(c);
    uint8_t header[24];
    const bool whole = sync == 0xEDA1DA01u && std::fread(header, 1, sizeof header, f) == sizeof header;
    const long after = std::ftell(f);
    std::fseek(f, start, SEEK_SET);
    if (whole) {
      const auto int32At = [&](int k) {
        return static_cast<int32_t>((uint32_t(header[k]) << 24) | (uint32_t(header[k + 1]) << 16) |
                                    (uint32_t(header[k + 2]) << 8) | header[k + 3]);
      };
      const int64_t channel_bytes = int32At(16), data_bytes = int32At(20);
      if (channel_bytes < 0 || data_bytes < 0 || after + channel_bytes + data_bytes > size_) return nullptr;
    }
  }
  return log_->readNextEvent();
}

int64_t LogReader::position() {
  FILE* f = log_->getFilePtr();
  return f ? static_cast<int64_t>(std::ftell(f)) : size_;
}

}  // namespace hmcl
