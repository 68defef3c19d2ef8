#include "peers/dds/neighbour_caps.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

namespace cmap::peers {

bool NeighbourCapOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (max_instances < 1) return fail("max_instances_per_neighbour must be >= 1");
  if (!(max_bytes_per_s > 0.0)) return fail("max_bytes_per_s_per_neighbour must be > 0");
  if (!(burst_s > 0.0)) return fail("the neighbour byte budget's burst must be > 0 s");
  return true;
}

bool NeighbourCaps::Refused(const std::string& topic, RobotId robot, const char* cap, std::string* reason) {
  std::uint64_t& hits = hits_[fmt::format("{}/robot{}", topic, robot)];
  if (hits++ == 0) {
    spdlog::warn("robot {} went over its {} on {} (max {} instances per topic, {:.0f} bytes/s): its samples "
                 "beyond it are dropped and counted (caps_hit in status.json)",
                 robot, cap, topic, options_.max_instances, options_.max_bytes_per_s);
  }
  *reason = cap;
  return false;
}

bool NeighbourCaps::Admit(const std::string& topic, RobotId robot, const InstanceId& instance,
                          std::uint64_t bytes, double now_s, std::string* reason) {
  const double capacity = options_.max_bytes_per_s * options_.burst_s;
  Bucket& bucket = buckets_[robot];
  if (!bucket.started) bucket = {capacity, now_s, true};
  bucket.tokens = std::min(capacity, bucket.tokens + options_.max_bytes_per_s * std::max(0.0, now_s - bucket.at_s));
  bucket.at_s = now_s;
  // A sample larger than the burst passes once the bucket is full, so
  // none is refused forever.
  if (bucket.tokens < std::min(static_cast<double>(bytes), capacity)) {
    return Refused(topic, robot, "cap_bytes_per_s", reason);
  }
  std::set<InstanceId>& seen = instances_[{topic, robot}];
  if (!seen.count(instance)) {
    if (static_cast<int>(seen.size()) >= options_.max_instances) return Refused(topic, robot, "cap_instances", reason);
    seen.insert(instance);
  }
  bucket.tokens -= static_cast<double>(bytes);
  return true;
}

}  // namespace cmap::peers
