#include "peers/dds/rejection_log.h"

#include <spdlog/spdlog.h>

namespace cmap::peers {

void RejectionLog::Reject(const std::string& topic, const std::string& origin, const Status& why) {
  ++total_;
  ++reasons_[topic + "/" + ReasonOf(why.message())];
  if (++counts_[topic] == 1) {
    spdlog::warn("dropped a {} sample from {}: {} (later rejections on this topic are only counted)",
                 topic, origin, why.message());
  }
}

std::string RejectionLog::ReasonOf(const std::string& message) {
  std::size_t n = 0;
  while (n < message.size() && ((message[n] >= 'a' && message[n] <= 'z') || message[n] == '_')) ++n;
  if (n == 0 || n >= message.size() || message[n] != ':') return "invalid";
  return message.substr(0, n);
}

std::uint64_t RejectionLog::count(const std::string& topic) const {
  const auto it = counts_.find(topic);
  return it == counts_.end() ? 0 : it->second;
}

}  // namespace cmap::peers
