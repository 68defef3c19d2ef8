#include "peers/dds/rejection_log.h"

#include <spdlog/spdlog.h>

namespace cmap::peers {

void RejectionLog::Reject(const std::string& topic, const std::string& origin, const Status& why) {
  ++total_;
  ++reasons_[topic + "/" + RefusalReason(why.message())];
  if (++counts_[topic] == 1) {
    spdlog::warn("dropped a {} sample from {}: {} (later rejections on this topic are only counted)",
                 topic, origin, why.message());
  }
}

std::uint64_t RejectionLog::count(const std::string& topic) const {
  const auto it = counts_.find(topic);
  return it == counts_.end() ? 0 : it->second;
}

}  // namespace cmap::peers
