// What a peer persists so that a killed peer, restarted with the same
// configuration, resumes where it was: its subgraph (own poses at the last
// estimate, inner constraints, fixed vertices, every separator including
// those received from others), its incarnation, and in online mode how far
// it had played its recording.
//
// One JSON file, written atomically (temporary file + rename), so a kill
// at any moment leaves either the previous or the new state, never a mix.
// Numbers are written with round-trip precision. Format 1 (a count of
// received separators, taken as the tail of the list) still loads.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "common/status.h"
#include "graph/robot_subgraph.h"
#include "peers/dds/samples.h"

namespace cmap::peers {

// Who published a separator and how it was found: a restarted peer
// republishes exactly its own, under their origin.
struct SeparatorProvenance {
  RobotId publisher = 0;
  SeparatorOrigin origin = SeparatorOrigin::kGiven;
};

struct PeerState {
  std::uint32_t incarnation = 0;  // the incarnation that wrote this state
  std::string source;             // what the graph was built from (DataFingerprint); "" if unrecorded
  RobotSubgraph problem;          // inner poses hold the last estimate
  // By directed vertex pair, as the agent identifies separators. A separator
  // of problem.separators without an entry is this robot's, from its data.
  // Saved (and loaded) for problem.separators only; kept in memory for
  // every candidate the peer has seen.
  std::map<std::pair<Key, Key>, SeparatorProvenance> provenance;
  std::set<RobotId> team;         // the robots whose samples this peer accepts
  // Online mode: recording time the front end had played to, so a
  // restarted peer plays on from there; < 0 offline or without a recording.
  double played_until_s = -1.0;
};

// The provenance of `separator`: its entry, else this robot's own, given.
SeparatorProvenance ProvenanceOf(const PeerState& state, const PoseConstraint& separator);
// Separators seen that another robot published.
int NumReceivedSeparators(const PeerState& state);

Status SavePeerState(const std::string& path, const PeerState& state);
// NotFound when `path` does not exist; InvalidArgument naming the file for
// a malformed or inconsistent state (nothing half-read is returned).
StatusOr<PeerState> LoadPeerState(const std::string& path);

}  // namespace cmap::peers
