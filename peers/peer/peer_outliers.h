// PeerOutliers: one peer's defence against false separators and loop
// closures (issue 15), between what arrives (its own matches and
// detections, its neighbours' separators and odometry chains) and the
// consensus agent.
//
//  - Loop closures: PCM against the robot's own odometry
//    (outliers::LoopClosureConsistency) before the agent is made; the
//    rejected ones never enter the graph.
//  - Separators: every candidate goes into an outliers::SeparatorFilter; the
//    agent holds exactly what the filter keeps for each robot pair, which the
//    pair's other robot computes identically from the same chains and
//    separators (no third party). A candidate waits until the other robot's
//    odometry chain has arrived.
//  - With PCM off, a candidate is admitted once the other robot's chain
//    lists the vertex it names there. A separator to a vertex that robot
//    does not have (one a robot gone wrong publishes, or one a g2o file
//    lists that the other robot's file lacks) would otherwise enter the
//    graph and stall the consensus, which waits for that vertex's
//    estimates; with PCM on, the filter rejects it (unknown_vertex).
//
// Values fed in must be in their wire form (DdsTransport::AsReceived), so
// both robots of a pair compute on bit-identical numbers.
//
// Not thread-safe; the peer's loop thread owns it.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"
#include "graph/pose_graph_solver.h"
#include "outliers/pcm.h"
#include "outliers/separator_filter.h"
#include "peers/dds/samples.h"

namespace cmap::peers {

// The peer config's `outliers:` section.
struct PeerOutlierOptions {
  bool pcm_enabled = true;
  // PcmOptions::probability: the chi-square quantile (6 dof) a consistent
  // pair's squared Mahalanobis distance stays below.
  double pcm_probability = 0.95;
  bool pcm_loop_closures = true;  // also test the robot's own loop closures
  // Also test what a multi-robot g2o folder gives (its separators and loop
  // closures). Off by default: such sets' information matrices are often
  // not calibrated to their noise, and PCM trusts them (on distributed-
  // mapper's blocks_world it rejects 28 of 32 true separators and 72 of 80
  // loop closures). The outlier benchmark sets need it on.
  bool pcm_data = false;
  // Stage 3's kernel on separators and loop closures (odometry stays least
  // squares). Absent: the consensus section's `loss`, else none.
  std::optional<RobustLoss> robust;

  bool IsValid(std::string* why) const;
};

// What the status reports of the loop closures' test.
struct LoopClosureReport {
  int tested = 0;
  int kept = 0;
  std::vector<outliers::MeasurementVerdict> rejected;
  // Handed to the agent in an earlier epoch, outside the consistent set of a
  // later one (online): they stay in the graph, which cannot lose inner
  // constraints.
  int rejected_after_admission = 0;
};

class PeerOutliers {
 public:
  static StatusOr<PeerOutliers> Create(RobotId self, const PeerOutlierOptions& options);

  // `inner` without the loop closures PCM rejects (unchanged with PCM or
  // pcm_loop_closures off, or when the odometry chain cannot be built:
  // logged, and the graph kept whole).
  PoseGraph FilterLoopClosures(const PoseGraph& inner);
  // Online: of `added` (what the front end made since the last call, already
  // in `inner`), what the agent may take: all but the loop closures that
  // PCM over every loop closure of `inner` rejects, plus any loop closure
  // refused in an earlier call that the new consistent set takes in.
  // Unchanged when FilterLoopClosures would keep the graph whole.
  // `held`: the agent's own graph, what it took so far.
  std::vector<PoseConstraint> FilterNewLoopClosures(const PoseGraph& inner, const PoseGraph& held,
                                                    std::vector<PoseConstraint> added);

  // This robot's chain for publication, in wire form, and set in the filter.
  // Call again when the graph grew; the publication number goes up.
  OdometryChainSample OwnChain(const PoseGraph& inner, std::uint32_t incarnation);

  // A neighbour's chain. Older publications than one held, and this robot's
  // own, are ignored; a chain the filter refuses is logged and counted.
  void TakeChain(const OdometryChainSample& sample);

  // A separator touching this robot. False when it is one already held.
  StatusOr<bool> AddCandidate(const PoseConstraint& separator);

  // What the agent must add and take out now.
  outliers::SeparatorFilter::Decision Update();

  bool pcm_enabled() const { return options_.pcm_enabled; }
  // Candidates waiting for a neighbour's chain (with PCM off, those naming a
  // vertex the other robot's chain lacks so far).
  int num_waiting() const;
  std::vector<outliers::PairState> pairs() const { return filter_.Pairs(); }
  const LoopClosureReport& loop_closures() const { return loop_closures_; }
  int chains_refused() const { return chains_refused_; }

 private:
  PeerOutliers(RobotId self, PeerOutlierOptions options, outliers::SeparatorFilter filter)
      : self_(self), options_(std::move(options)), filter_(std::move(filter)) {}

  RobotId self_ = 0;
  PeerOutlierOptions options_;
  outliers::SeparatorFilter filter_;
  std::map<RobotId, OdometryChainSample> newest_;  // the neighbours' chains held
  std::vector<PoseConstraint> unconfirmed_;        // PCM off: the other robot's vertex not seen yet
  std::set<RobotId> warned_missing_;               // robots whose chain lacked a vertex, logged once
  std::uint32_t publication_ = 0;
  // PCM over `inner`'s loop closures, the report updated (a rejected one
  // that `held`, if given, holds counts as rejected after admission); none
  // when off or untestable (logged).
  std::optional<outliers::PcmResult> TestLoopClosures(const PoseGraph& inner, const PoseGraph* held);
  // True when the newest chain held of `key`'s robot lists `key`.
  bool InNeighbourChain(Key key) const;
  // The vertex of `separator` that is another robot's.
  Key FarVertex(const PoseConstraint& separator) const;

  LoopClosureReport loop_closures_;
  std::set<std::pair<Key, Key>> warned_after_admission_;  // logged once each
  int chains_refused_ = 0;
};

}  // namespace cmap::peers
