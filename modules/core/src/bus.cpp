#include "hmcl/core/bus.hpp"

namespace hmcl {

void Bus::subscribeRaw(const std::string& channel, RawHandler handler) {
  handlers_[channel].push_back(std::move(handler));
}

void Bus::publishRaw(const std::string& channel, const void* data, int size) {
  ++published_[channel];
  if (sink_) sink_(channel, data, size);
}

bool Bus::dispatch(const std::string& channel, const void* data, int size) {
  auto it = handlers_.find(channel);
  if (it == handlers_.end()) return false;
  ++received_[channel];
  for (auto& handler : it->second) handler(data, size);
  return true;
}

std::vector<std::string> Bus::subscribedChannels() const {
  std::vector<std::string> channels;
  for (const auto& kv : handlers_) channels.push_back(kv.first);
  return channels;
}

void Bus::decodeFailed(const std::string& channel, const char* type_name) {
  if (!decode_errors_) decode_errors_ = std::make_unique<RateLimitedWarning>("undecodable messages");
  decode_errors_->report("channel " + channel + " is not a valid " + type_name);
}

GapCounter* Bus::newGapCounter(const std::string& channel) {
  auto [it, inserted] = gaps_.try_emplace(channel);
  return inserted ? &it->second : nullptr;
}

void Bus::lossSeen(const std::string& channel, int64_t missing, int64_t utime) {
  if (!losses_) losses_ = std::make_unique<RateLimitedWarning>("message loss");
  losses_->report("~" + std::to_string(missing) + " missing on " + channel + " before utime " + std::to_string(utime));
}

std::string formatCounts(const std::map<std::string, int64_t>& counts) {
  std::string out;
  for (const auto& kv : counts) out += (out.empty() ? "" : ", ") + kv.first + " " + std::to_string(kv.second);
  return out.empty() ? "none" : out;
}

}  // namespace hmcl
