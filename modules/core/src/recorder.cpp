#include "hmcl/core/recorder.hpp"

#include "hmcl/core/lcm_log.hpp"

#include <cstdio>
#include <sstream>

namespace hmcl {

Recorder::Recorder(lcm::LCM& lcm, const std::string& channels, const std::string& path, int queue_capacity)
    : lcm_(lcm.getUnderlyingLCM()), path_(path) {
  log_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!log_->good()) throw LogError(path + ": cannot create log file");
  // The C API with a plain function: lcm 1.3.1 cannot subscribe lambdas, and its member-function
  // subscription is miscompiled under -fsanitize=vptr (see process.cpp).
  subscription_ = lcm_subscribe(lcm_, channels.c_str(), &Recorder::onMessage, this);
  if (subscription_ == nullptr) throw std::runtime_error("cannot subscribe to LCM channels '" + channels + "'");
  if (lcm_subscription_set_queue_capacity(subscription_, queue_capacity) != 0)
    throw std::runtime_error("cannot set the LCM queue capacity to " + std::to_string(queue_capacity));
}

Recorder::~Recorder() {
  if (subscription_) lcm_unsubscribe(lcm_, subscription_);
  flush();
}

void Recorder::flush() {
  if (log_ && log_->getFilePtr()) std::fflush(log_->getFilePtr());
}

void Recorder::onMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  auto* self = static_cast<Recorder*>(user);
  lcm::LogEvent event;
  event.eventnum = 0;  // numbered by the log file
  event.timestamp = rbuf->recv_utime;
  event.channel = channel;
  event.datalen = static_cast<int32_t>(rbuf->data_size);
  event.data = rbuf->data;
  if (self->log_->writeEvent(&event) != 0) {
    if (!self->write_failed_) std::fprintf(stderr, "hmcl-record: warning: %s: write failed\n", self->path_.c_str());
    self->write_failed_ = true;
    return;
  }
  ++self->messages_;
  self->bytes_ += rbuf->data_size;
  ++self->counts_[channel];
}

std::string Recorder::summary() const {
  std::ostringstream out;
  char size[32];
  std::snprintf(size, sizeof size, "%.1f MB", static_cast<double>(bytes_) / 1e6);
  out << messages_ << " messages (" << size << ")";
  const char* separator = ": ";
  for (const auto& [channel, count] : counts_) out << separator << channel << " " << count, separator = ", ";
  if (write_failed_) out << "; WRITE FAILED";
  return out.str();
}

}  // namespace hmcl
