// Records LCM traffic into an LCM log file, as lcm-logger does, without losing what it receives.
//
// LCM queues at most 30 received messages per subscription by default and drops the rest
// silently when the handler lags; Debian's lcm-logger (lcm 1.3.1) keeps that default, so a
// recorder descheduled for ~25 ms at a fast replay lost 0.2 % of a 100 Hz channel
// (docs/reliability.md). The Recorder raises the subscription's queue (10,000 messages by
// default: 100 s of a 100 Hz channel; memory is used only while it lags) and counts what it wrote.
// Event timestamps are receive times, as lcm-logger's are.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace hmcl {

class Recorder {
 public:
  static constexpr int kDefaultQueueCapacity = 10000;
  // Subscribes to `channels` (an LCM regular expression) on `lcm` and writes to a new log file at
  // `path`; throws LogError when it cannot be created, std::runtime_error when LCM refuses.
  Recorder(lcm::LCM& lcm, const std::string& channels, const std::string& path,
           int queue_capacity = kDefaultQueueCapacity);
  ~Recorder();  // unsubscribes and flushes
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void flush();
  int64_t messages() const { return messages_; }
  int64_t bytes() const { return bytes_; }
  const std::map<std::string, int64_t>& counts() const { return counts_; }
  // "12345 messages (6.1 MB): ODOMETRY 7000, POSE_ESTIMATE 140, ..."
  std::string summary() const;

 private:
  static void onMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* self);

  lcm_t* lcm_;
  lcm_subscription_t* subscription_ = nullptr;
  std::unique_ptr<lcm::LogFile> log_;
  std::string path_;
  int64_t messages_ = 0, bytes_ = 0;
  std::map<std::string, int64_t> counts_;
  bool write_failed_ = false;
};

}  // namespace hmcl
