// What consensus agents say to each other: plain value types with an explicit
// wire size, so the in-process bus and the DDS layer carry the same content
// and byte counts mean the same thing on both.
//
// Every message carries a Header: who sent it, which incarnation of that
// robot (a restarted peer gets a new one and the others drop what they held
// of the old), which consensus round, which phase and which sweep. Estimate
// messages are idempotent full snapshots (the latest values of the sender's
// vertices that the receiver needs), so duplicates and reordering are
// harmless: a receiver keeps, per sender, the newest by (round, phase, sweep).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <variant>
#include <vector>

#include "geometry/pose3.h"
#include "graph/key.h"

namespace cmap::consensus {

// The stages of one round, in order. kDone: the sender has finished the round.
enum class Phase : std::uint8_t { kRotation = 1, kPose = 2, kRefine = 3, kDone = 4 };
const char* PhaseName(Phase phase);

struct Header {
  RobotId sender = 0;
  std::uint32_t incarnation = 0;
  std::uint32_t round = 0;
  Phase phase = Phase::kRotation;
  std::uint32_t sweep = 0;  // 1-based within the phase; 0 = nothing solved yet
};

// Stage 1: the relaxed (not yet orthogonal) rotation of each vertex, as the
// 3x3 matrix the chordal relaxation estimates. 9 values per vertex.
struct RotationEstimates {
  Header header;
  std::vector<std::pair<Key, Eigen::Matrix3d>> values;
};

// Stage 2: the Gauss-Newton correction [translation; rotation] of each vertex
// about its stage-1 rotation and zero translation. 6 values per vertex.
struct PoseUpdates {
  Header header;
  std::vector<std::pair<Key, Vector6d>> values;
};

// Stage 3: the current nonlinear estimate T_world_vertex. 7 values per vertex.
struct PoseEstimates {
  Header header;
  std::vector<std::pair<Key, Pose3>> values;
};

// What every agent publishes after each sweep and on change, to everyone:
// the basis of the ordering rule and of decentralised termination.
struct PeerStatus {
  Header header;
  double change = 0.0;       // relative change of the sender's estimate in this sweep
  double cost = 0.0;         // sender's share of the team cost (see Agent)
  bool converged = false;    // sender's own view: its change is below tolerance
  // The sender's estimate is the refined outcome of an earlier round and it
  // has no neighbour robot it did not have then: a round in which every live
  // agent is warm starts at stage 3 (AgentOptions::warm_start_rounds).
  bool warm = false;
  // The sender's graph has absolute constraints or fixed vertices: its
  // connected part of the team needs no gauge vertex (one anchor per
  // connected team, as SolvePoseGraph anchors a graph).
  bool anchored = false;
  std::uint32_t num_poses = 0;
  std::uint32_t num_separators = 0;
  // Separator counts to each neighbour robot, so every agent can compute the
  // same ordering without seeing anyone's graph.
  std::vector<std::pair<RobotId, std::uint32_t>> neighbours;
};

// Stage 3, coarse sweeps only: the sender's share of the Gauss-Newton system
// of one rigid motion per chunk of vertices (consensus/coarse.h), broadcast,
// so every agent sums the same shares and solves the same small system. A
// coarse variable is named by the key of its chunk's first possible vertex.
struct CoarseContribution {
  Header header;
  std::vector<Key> pinned;  // variables holding fixed vertices: their motion is zero
  // H blocks d2(cost)/d(delta_row)d(delta_col), row <= col; the block
  // (col, row) is the transpose. Off-diagonal blocks involve the sender.
  struct Block {
    Key row = 0;
    Key col = 0;
    Matrix6d H = Matrix6d::Zero();
  };
  std::vector<Block> hessian;
  std::vector<std::pair<Key, Vector6d>> gradient;  // d(cost)/d(delta_variable)
};

using Message = std::variant<RotationEstimates, PoseUpdates, PoseEstimates, PeerStatus, CoarseContribution>;

enum class MessageType : int {
  kRotationEstimates = 0,
  kPoseUpdates,
  kPoseEstimates,
  kPeerStatus,
  kCoarseContribution,
};
inline constexpr int kNumMessageTypes = 5;
MessageType TypeOf(const Message& m);
const char* MessageTypeName(MessageType type);
const Header& HeaderOf(const Message& m);

// Bytes this message takes on the wire: header, 8 bytes per key, 8 per
// double, as serialised by the DDS types in idl/.
std::size_t WireBytes(const Message& m);

}  // namespace cmap::consensus
