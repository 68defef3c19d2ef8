#include "peers/dds/dds_options.h"

#include <arpa/inet.h>
#include <fmt/format.h>

namespace cmap::peers {

bool IsIpv4Address(const std::string& text) {
  in_addr address{};
  return ::inet_pton(AF_INET, text.c_str(), &address) == 1;
}

bool DdsOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string message) {
    if (why) *why = std::move(message);
    return false;
  };
  if (domain_id < 0 || domain_id > 232) {
    return fail(fmt::format("domain_id {} is outside 0..232", domain_id));
  }
  if (!(liveliness_lease_s > 0.0)) return fail("liveliness_lease_s must be > 0");
  if (!(participant_lease_s > 0.0)) return fail("participant_lease_s must be > 0");
  if (!(participant_announcement_s > 0.0 && participant_announcement_s < participant_lease_s)) {
    return fail("participant_announcement_s must be > 0 and below participant_lease_s");
  }
  if (consensus_history_depth < 1) return fail("consensus_history_depth must be >= 1");
  if (!(heartbeat_period_s > 0.0)) return fail("heartbeat_period_s must be > 0");
  if (max_instances_per_neighbour < 1) return fail("max_instances_per_neighbour must be >= 1");
  if (!(max_bytes_per_s_per_neighbour > 0.0)) return fail("max_bytes_per_s_per_neighbour must be > 0");
  if (loopback_only && !interface_address.empty()) {
    return fail("loopback_only and interface name two different interfaces: set one");
  }
  if (!interface_address.empty() && !IsIpv4Address(interface_address)) {
    return fail(fmt::format("interface '{}' is not an IPv4 address", interface_address));
  }
  for (const std::string& peer : initial_peers) {
    if (!IsIpv4Address(peer)) return fail(fmt::format("initial peer '{}' is not an IPv4 address", peer));
  }
  return true;
}

}  // namespace cmap::peers
