// Pairwise consistency maximisation (PCM; Mangelson, Dominic, Eustice and
// Vasudevan, "Pairwise Consistent Measurement Set Maximization for Robust
// Multi-robot Map Merging", ICRA 2018) for the measurements between one
// pair of trajectories: the separators between robots a and b, or the loop
// closures of one robot (a == b).
//
// Method:
//  1. Canonical form: every measurement is oriented from robot a to robot b
//     (a < b; for loop closures from the lower key to the higher), inverted
//     with its covariance when given the other way, and the list is sorted
//     by (from, to, translation, quaternion). The result therefore does not
//     depend on the input order or on which of the two robots computes it.
//  2. Each measurement is validated (both vertices in their robot's
//     odometry chain, a finite pose with a unit quaternion, information
//     positive definite); a failed one is rejected
//     with a named reason and takes no part in the rest.
//  3. Consistency graph: measurements p < q are joined when their cycle
//     (consistency.h) has e^T Sigma^-1 e < Chi2Quantile(probability, 6).
//  4. The maximum clique of that graph (max_clique.h: exact up to
//     CliqueOptions::exact_max_vertices measurements and
//     max_branch_nodes expansions, greedy above) is kept; the rest is
//     rejected as inconsistent.
//
// A pair's computation is a pure function of the two robots' inner graphs
// (their odometry chains and, with SegmentPoses::kEstimate, their
// estimates) and the measurements: the peers will exchange those and each
// compute the same set. Identical inputs give bit-identical results.
//
// Failures: only invalid options (as INVALID_ARGUMENT). Bad measurements
// are verdicts, never errors. Thread-safe; the chains are only read.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"
#include "outliers/max_clique.h"
#include "outliers/segments.h"

namespace cmap::outliers {

struct PcmOptions {
  // Probability of the chi-square quantile (6 degrees of freedom) that a
  // consistent pair's squared Mahalanobis distance must stay below:
  // 0.90 -> 10.645, 0.95 -> 12.592, 0.99 -> 16.812. A pair of true inliers
  // fails with probability 1 - p, and each failure can cost the maximum
  // clique one inlier, so the share of inliers lost grows with the number
  // of inliers per pair: raise p for pairs with many separators.
  double probability = 0.95;
  SegmentPoses segment_poses = SegmentPoses::kOdometry;
  CliqueOptions clique;
  // OK, or INVALID_ARGUMENT naming the bad field.
  Status Validate() const;
};

enum class Verdict {
  kKept,
  kInconsistent,       // valid, but not in the maximum consistent set
  kInvalidCovariance,  // information not finite, symmetric, positive definite
  kInvalidPose,        // a non-finite number or a non-unit quaternion
  kUnknownVertex,      // an endpoint is not a pose of its robot's graph
  kNoSegment,          // no odometry path to the other measurements' vertices
  kWrongRobots,        // does not join the two robots of this pair
};
const char* VerdictName(Verdict verdict);

struct MeasurementVerdict {
  PoseConstraint measurement;  // exactly as given (its own direction)
  Verdict verdict = Verdict::kKept;
  // How many other valid measurements it is consistent with (its PCM
  // score); 0 for the invalid.
  int consistent_with = 0;
  std::string detail;  // why, for the invalid ones
};

struct PcmResult {
  RobotId robot_a = 0;
  RobotId robot_b = 0;
  double threshold = 0.0;        // the chi-square quantile used
  std::vector<MeasurementVerdict> verdicts;  // canonical order (step 1)
  int kept = 0;
  int inconsistent = 0;
  int invalid = 0;               // every other verdict
  std::int64_t pairs_tested = 0;
  std::int64_t pairs_consistent = 0;
  bool exact = false;            // the clique is proven maximum
  std::int64_t branch_nodes = 0;

  std::vector<PoseConstraint> Kept() const;
  std::vector<const MeasurementVerdict*> Rejected() const;
};

// PCM on the separators between robots `a` and `b` (their inner graphs'
// odometry chains, built by the caller; options.segment_poses is not
// consulted here). Separators that do not join a and b are rejected as
// kWrongRobots. Either robot may be passed first: the pair is ordered.
StatusOr<PcmResult> SeparatorConsistency(RobotId robot_a, const OdometryChain& a, RobotId robot_b,
                                         const OdometryChain& b,
                                         const std::vector<PoseConstraint>& separators,
                                         const PcmOptions& options);

// PCM on the loop-closure constraints of one robot's inner graph against its
// own odometry chain.
StatusOr<PcmResult> LoopClosureConsistency(RobotId robot, const PoseGraph& inner,
                                           const PcmOptions& options);

// `inner` without those of its constraints that `result` rejected (matched
// by vertices and pose, exactly); everything else (poses, landmarks, fixed
// vertices, attitude priors) as it was.
PoseGraph WithoutRejected(const PoseGraph& inner, const PcmResult& result);

// Whether `a` and `b` are the same measurement: the same directed vertex
// pair, exactly the same relative pose and information.
bool SameMeasurement(const PoseConstraint& a, const PoseConstraint& b);

// Whether `result` rejected `c` (SameMeasurement as one of its rejections).
bool IsRejected(const PcmResult& result, const PoseConstraint& c);

}  // namespace cmap::outliers
