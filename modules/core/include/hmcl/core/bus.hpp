// Typed publish/subscribe that works the same on live LCM traffic and on a replayed log.
#pragma once

#include "hmcl/core/diagnostics.hpp"
#include "hmcl/core/gaps.hpp"
#include "hmcl/core/message_checks.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace hmcl {
namespace detail {
template <class Msg, class = void>
struct HasUtime : std::false_type {};
template <class Msg>
struct HasUtime<Msg, std::void_t<decltype(std::declval<Msg>().utime)>> : std::true_type {};
}  // namespace detail

// The message bus a module talks to. Runners (live LCM or batch log) feed raw messages into
// `dispatch` and carry published bytes out through the sink. A message that fails to decode is
// counted and reported (rate-limited), never fatal. Messages with a utime also feed a GapCounter
// per channel (the first typed subscriber of a channel), so every module can report the loss it saw
// (a rate-limited warning as it happens, counts in the summary).
class Bus {
 public:
  using RawHandler = std::function<void(const void* data, int size)>;
  using RawSink = std::function<void(const std::string& channel, const void* data, int size)>;

  Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Calls `handler(const Msg&)` for every message of type Msg on `channel`.
  template <class Msg, class Handler>
  void subscribe(const std::string& channel, Handler handler) {
    GapCounter* gaps = detail::HasUtime<Msg>::value ? newGapCounter(channel) : nullptr;
    subscribeRaw(channel, [this, channel, handler, gaps](const void* data, int size) {
      Msg msg{};
      if (!decodeChecked(msg, data, size)) {
        decodeFailed(channel, Msg::getTypeName());
        return;
      }
      if constexpr (detail::HasUtime<Msg>::value) {
        if (gaps) {
          const int64_t missing = gaps->add(static_cast<int64_t>(msg.utime));
          if (missing > 0) lossSeen(channel, missing, gaps->confirmedHoleUtime());
        }
      }
      handler(msg);
    });
  }

  template <class Msg>
  void publish(const std::string& channel, const Msg& msg) {
    const int size = msg.getEncodedSize();
    buffer_.resize(static_cast<size_t>(size));
    msg.encode(buffer_.data(), 0, size);
    publishRaw(channel, buffer_.data(), size);
  }

  void subscribeRaw(const std::string& channel, RawHandler handler);
  void publishRaw(const std::string& channel, const void* data, int size);

  // Runner side.
  void setSink(RawSink sink) { sink_ = std::move(sink); }
  // Delivers one message to the handlers of `channel`; returns false when nobody subscribes.
  bool dispatch(const std::string& channel, const void* data, int size);
  std::vector<std::string> subscribedChannels() const;

  // Counters per channel, for summaries.
  const std::map<std::string, int64_t>& receivedCounts() const { return received_; }
  const std::map<std::string, int64_t>& publishedCounts() const { return published_; }
  int64_t decodeErrors() const { return decode_errors_ ? decode_errors_->count() : 0; }
  // Loss seen per subscribed channel whose messages carry a utime.
  const std::map<std::string, GapCounter>& gapCounters() const { return gaps_; }

 private:
  void decodeFailed(const std::string& channel, const char* type_name);
  // The channel's counter if this is its first typed subscriber, else nullptr (count once).
  GapCounter* newGapCounter(const std::string& channel);
  void lossSeen(const std::string& channel, int64_t missing, int64_t utime);

  std::map<std::string, std::vector<RawHandler>> handlers_;
  std::map<std::string, int64_t> received_, published_;
  std::map<std::string, GapCounter> gaps_;  // std::map: element addresses stay valid
  std::unique_ptr<RateLimitedWarning> decode_errors_, losses_;
  RawSink sink_;
  std::vector<uint8_t> buffer_;
};

// "A 3, B 5" for summaries.
std::string formatCounts(const std::map<std::string, int64_t>& counts);

}  // namespace hmcl
