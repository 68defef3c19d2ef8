// One robot's outlier filter for the separators it shares with its
// neighbours: PCM per robot pair (pcm.h), as DOOR-SLAM runs it, decided by
// each of the pair's two robots on its own from the same data.
//
// What the two robots of a pair exchange is each one's odometry chain
// (TrajectoryChain: its vertex keys and the odometry steps between
// consecutive ones, with their information). Each then runs
// SeparatorConsistency on both chains and every separator either of them
// found between the two, and so arrives at the same maximum consistent set
// with no third party: PCM's result is a pure function of the chains and
// the separators, independent of their order and of which robot computes it.
//
// Of several measurements from the same vertex to the same vertex (both
// robots' copies of a separator in a g2o folder, a match found twice) only
// one takes part: the first in PCM's canonical order, whichever arrived
// first; the rest are duplicates, never admitted. Measurements in opposite
// directions (each robot detected the other) are two, as the agent holds
// them (its separators are identified by their directed vertex pair).
//
// Rejected separators stay in the filter: a later run (a new separator, a
// longer chain) can readmit them. Update() says what the consensus agent
// must add and take out so that it holds exactly the kept sets.
//
// Not thread-safe; one owner (the peer) calls every method.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"
#include "outliers/pcm.h"

namespace cmap::outliers {

// A robot's odometry chain as it is shared: its pose vertices in key order
// and the odometry constraints between consecutive ones (where the graph has
// one; a gap splits the chain). Information matrices are symmetric, taken
// from their upper triangles, exactly as the wire carries them.
struct TrajectoryChain {
  RobotId robot = 0;
  std::vector<Key> keys;
  std::vector<PoseConstraint> steps;
};

// The chain of `robot`'s vertices in `inner` (other robots' vertices and
// non-odometry constraints are left out).
TrajectoryChain ExtractChain(RobotId robot, const PoseGraph& inner);

// The OdometryChain (segments.h) of a shared chain. Fails (INVALID_ARGUMENT,
// naming the defect) on keys that are not the robot's or not increasing, a
// step that does not join two consecutive keys, a non-finite pose or an
// information matrix that is not positive definite.
StatusOr<OdometryChain> BuildChain(const TrajectoryChain& chain);

// What the filter decided about one robot pair, for the status and the log.
struct PairState {
  RobotId self = 0;
  RobotId other = 0;
  bool chain_known = false;   // the other robot's chain has arrived
  int candidates = 0;         // distinct directed vertex pairs
  int duplicates = 0;         // further measurements of a vertex pair, never used
  int kept = 0;
  std::vector<MeasurementVerdict> rejected;  // with their PCM scores
  bool exact = false;         // the clique was proven maximum
  int runs = 0;               // PCM runs so far
};

class SeparatorFilter {
 public:
  // Fails on invalid options.
  static StatusOr<SeparatorFilter> Create(RobotId self, const PcmOptions& options);

  // Sets (or replaces, when it grew) a robot's chain: this robot's own or a
  // neighbour's. The pairs it belongs to are rerun by the next Update().
  // Fails, leaving the filter unchanged, on a chain BuildChain refuses.
  Status SetChain(const TrajectoryChain& chain);

  // A separator between this robot and another. Returns true when it is
  // new (not the same measurement, bit for bit, as one held). Fails on a separator that
  // does not join one of this robot's vertices to another robot's.
  StatusOr<bool> AddCandidate(const PoseConstraint& separator);

  // What changed in the agent's separators since the last Update().
  struct Decision {
    std::vector<PoseConstraint> admit;
    std::vector<PoseConstraint> withdraw;
  };
  // Reruns PCM on every pair whose chains or separators changed and whose
  // two chains are known. Candidates of a pair whose other chain has not
  // arrived wait (neither admitted nor rejected).
  Decision Update();

  std::vector<PairState> Pairs() const;
  int num_waiting() const;  // candidates of pairs without the other chain

 private:
  struct Pair {
    std::map<std::pair<Key, Key>, std::vector<PoseConstraint>> by_vertices;  // (from, to) as given
    std::map<std::pair<Key, Key>, PoseConstraint> admitted;
    PairState state;
    bool dirty = false;
  };
  SeparatorFilter(RobotId self, const PcmOptions& options) : self_(self), options_(options) {}
  void Run(RobotId other, Pair* pair, Decision* decision);

  RobotId self_ = 0;
  PcmOptions options_;
  std::map<RobotId, OdometryChain> chains_;
  std::map<RobotId, Pair> pairs_;
};

}  // namespace cmap::outliers
