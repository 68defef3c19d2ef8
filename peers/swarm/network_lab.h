// NetworkLab: a team's own network on this host, for `cmap swarm --netns`
// and the fault tests. Each peer gets a network namespace with one veth
// interface on a bridge of the lab's and one IPv4 address, so discovery and
// every sample cross real interfaces, as between separate hosts (a peer
// told to use only its interface address has no shared memory and no
// loopback path to the others).
//
// Network faults are nftables rules inside the namespaces, on the receive
// side: random loss (`numgen random`, one draw per packet, so each link
// loses that share independently), partitions (packets from the other
// groups' addresses dropped) and a multicast block (discovery must then go
// through an initial-peers list). The kernel's netem qdisc is not needed.
//
// Needs root (CAP_NET_ADMIN), iproute2 and nftables. Every name it makes
// carries its tag (the DDS domain, unique per run), and it removes exactly
// what it made when destroyed; it refuses to start when one of those names
// exists already (a crashed run's leftovers: the error says how to remove
// them), so it never touches anything it did not create. Not thread-safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace cmap::peers {

class NetworkLab {
 public:
  // Namespaces cmap<tag>p<i> with addresses 10.200.<tag>.<i + 1>/24 for
  // i < peers, on bridge cmbr<tag>. tag in 0..250, peers in 1..200.
  static StatusOr<std::unique_ptr<NetworkLab>> Create(int tag, int peers);
  ~NetworkLab();
  NetworkLab(const NetworkLab&) = delete;
  NetworkLab& operator=(const NetworkLab&) = delete;

  int size() const { return static_cast<int>(names_.size()); }
  const std::string& Namespace(int i) const { return names_.at(static_cast<std::size_t>(i)); }
  const std::string& Address(int i) const { return addresses_.at(static_cast<std::size_t>(i)); }
  // The argv prefix that runs a program inside peer i's namespace. `ip
  // netns exec` execs the program in place, so the pid is the program's.
  std::vector<std::string> ExecPrefix(int i) const;

  // Random loss of `percent` (0..100) of the packets every peer receives;
  // 0 removes it.
  Status SetLoss(int percent);
  // Peers (by index) in different groups no longer hear each other; a peer
  // in no group hears everyone. Empty heals.
  Status SetPartition(const std::vector<std::vector<int>>& groups);
  // Multicast dropped on every peer's send side: discovery then needs
  // initial peers (unicast).
  Status SetMulticastBlocked(bool blocked);

 private:
  NetworkLab(int tag, std::string scratch) : tag_(tag), scratch_(std::move(scratch)) {}
  Status AddPeer(int i);
  Status ApplyRules();
  void TearDown();

  int tag_ = 0;
  std::string scratch_;  // the nft scripts' folder (mkdtemp)
  std::string bridge_;
  std::vector<std::string> names_;
  std::vector<std::string> addresses_;
  int loss_percent_ = 0;
  std::vector<std::vector<int>> groups_;
  bool multicast_blocked_ = false;
};

// Whether this process can make a NetworkLab (root, ip and nft present, a
// namespace can be added); the reason when not.
Status CheckNetworkLabSupport();

}  // namespace cmap::peers
