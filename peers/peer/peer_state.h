// What a peer persists so that a killed peer, restarted with the same
// configuration, resumes where it was: its subgraph (own poses at the last
// estimate, inner constraints, fixed vertices, every separator including
// those received from others), its incarnation, and in online mode how far
// it had played its recording.
//
// One JSON file, written atomically (temporary file + rename), so a kill
// at any moment leaves either the previous or the new state, never a mix.
// Numbers are written with round-trip precision.
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include "common/status.h"
#include "graph/robot_subgraph.h"

namespace cmap::peers {

struct PeerState {
  std::uint32_t incarnation = 0;  // the incarnation that wrote this state
  std::string source;             // what the graph was built from (DataFingerprint); "" if unrecorded
  RobotSubgraph problem;          // inner poses hold the last estimate
  int received_separators = 0;    // how many of problem.separators came over DDS
  std::set<RobotId> team;         // the robots whose samples this peer accepts
  // Online mode: recording time the front end had played to, so a
  // restarted peer plays on from there; < 0 offline or without a recording.
  double played_until_s = -1.0;
};

Status SavePeerState(const std::string& path, const PeerState& state);
// NotFound when `path` does not exist; InvalidArgument naming the file for
// a malformed or inconsistent state (nothing half-read is returned).
StatusOr<PeerState> LoadPeerState(const std::string& path);

}  // namespace cmap::peers
