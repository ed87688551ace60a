// Reading and writing LCM log files with typed messages (for batch tools and tests).
#pragma once

#include "hmcl/core/message_checks.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace hmcl {

class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes events to a new log file; throws LogError naming the file if it cannot be created.
class LogWriter {
 public:
  explicit LogWriter(const std::string& path);
  void writeRaw(const std::string& channel, int64_t timestamp_us, const void* data, int size);
  template <class Msg>
  void write(const std::string& channel, int64_t timestamp_us, const Msg& msg) {
    const int size = msg.getEncodedSize();
    buffer_.resize(static_cast<size_t>(size));
    msg.encode(buffer_.data(), 0, size);
    writeRaw(channel, timestamp_us, buffer_.data(), size);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> log_;
  std::vector<uint8_t> buffer_;
};

// Reads events in file order; throws LogError naming the file if it cannot be opened.
class LogReader {
 public:
  explicit LogReader(const std::string& path);
  // Next event, or nullptr at the end of the log.
  const lcm::LogEvent* next();
  // Bytes read so far and the file size, for progress.
  int64_t position();
  int64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> log_;
  int64_t size_ = 0;
};

// All messages of one type on one channel, in log order, with their event timestamps.
// Undecodable events are skipped and counted in `decode_errors` when given.
template <class Msg>
std::vector<Msg> readChannel(const std::string& path, const std::string& channel, int64_t* decode_errors = nullptr) {
  LogReader reader(path);
  std::vector<Msg> messages;
  while (const lcm::LogEvent* event = reader.next()) {
    if (event->channel != channel) continue;
    Msg msg;
    if (!decodeChecked(msg, event->data, static_cast<int>(event->datalen))) {
      if (decode_errors) ++*decode_errors;
      continue;
    }
    messages.push_back(std::move(msg));
  }
  return messages;
}

}  // namespace hmcl
