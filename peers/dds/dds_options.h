// How a peer joins the DDS domain. The QoS of each topic follows from these
// options and is tabulated in docs/ARCHITECTURE.md ("DDS topics and QoS").
#pragma once

#include <string>
#include <vector>

namespace cmap::peers {

struct DdsOptions {
  // DDS domain, 0..232 (Fast DDS maps it to UDP ports 7400 + 250 * id + ...).
  // Teams, or concurrent test runs, on different domains never see each other.
  int domain_id = 0;
  // false: shared memory + UDPv4 on every interface (Fast DDS's builtin
  // transports). true: builtin transports off, UDPv4 on 127.0.0.1 only, for
  // tests and single-host swarms.
  bool loopback_only = false;
  // Non-empty: builtin transports off, UDPv4 on this one IPv4 address of the
  // host (one interface: a radio link, or a network namespace's veth). As
  // loopback_only, no shared memory: every sample crosses that interface.
  std::string interface_address;
  // IPv4 addresses to announce this participant to by unicast, besides
  // multicast: discovery on links that drop multicast (many radio meshes
  // do). Each address is tried on the discovery ports of the first few
  // participants of its host.
  std::vector<std::string> initial_peers;
  // A writer that has not asserted itself (AUTOMATIC liveliness: its
  // participant's threads run) for this long is reported dead.
  double liveliness_lease_s = 1.0;
  // A participant silent for this long is removed with all its endpoints.
  // Fast DDS's default of 20 s would keep a killed peer matched for 20 s.
  double participant_lease_s = 2.0;
  // How often a participant announces itself; must be below the lease.
  double participant_announcement_s = 0.5;
  // Keep-last depth of the consensus topics, per (sender, destination):
  // messages are full snapshots, so only the newest few matter.
  int consensus_history_depth = 4;
  // How often reliable writers ask for acknowledgements (only while a
  // sample is unacknowledged); bounds how long a lost sample waits for
  // repair, and every consensus sweep waits for its slowest message, so on
  // a lossy link the time to converge scales with it (docs/BENCHMARKS.md,
  // "Faults on a real network").
  double heartbeat_period_s = 0.01;
  // Non-empty: DDS Security with this keystore (src/security/keystore.h,
  // made by `cmap keys`): the peer authenticates with its robot's enclave,
  // matches only participants certified by the same CAs and permitted by
  // the signed permissions, and encrypts what it sends. Empty: an open
  // domain (README, "What an unsecured domain trusts").
  std::string keystore;
  // What one neighbour robot may make this peer hold and process
  // (neighbour_caps.h): distinct instances per topic (keyframes,
  // separators), and serialised bytes per second over all topics. Over a
  // cap, its samples are dropped, logged once and counted (caps_hit).
  int max_instances_per_neighbour = 20000;
  double max_bytes_per_s_per_neighbour = 64e6;

  // Empty when valid; otherwise names the first bad field.
  bool IsValid(std::string* why) const;
};

// Dotted-quad IPv4, as inet_pton reads it.
bool IsIpv4Address(const std::string& text);

}  // namespace cmap::peers
