// Step 5b of the pipeline: the rigid transform from point correspondences.
//
// EstimateRigidTransform is the closed-form least-squares solution (Arun,
// Huang and Blostein 1987 / Umeyama 1991, no scale) via the SVD of the
// cross-covariance. EstimateRigidTransformRansac wraps it in RANSAC over
// triplets: descriptor matches between lidar scans are mostly wrong (often
// > 90 %), and a triplet sample is the smallest that fixes a 3D rigid
// transform, so the number of samples needed stays in the thousands. A
// triplet is rejected before any SVD unless its three edge lengths agree
// between the two clouds (a rigid transform preserves them), which discards
// most outlier samples for the cost of three distances; each hypothesis is
// scored by its inlier count, the best refitted on all its inliers.
//
// Why not PCL's CorrespondenceRejectorSampleConsensus: it draws from a hidden
// global generator, so results could not be reproduced from a seed, and it
// lacks the edge-length pre-rejection that keeps this within a few ms.
// Not a max-clique (TEASER) solver: with the mutual check there are only
// tens to hundreds of pairs and the inlier counts observed on the lidar pairs
// make RANSAC's adaptive stop fast.
//
// Thread-safe given distinct generators.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "matching/options.h"

namespace cmap::matching {

// T_target_source minimising sum |T * source[i] - target[i]|^2. INVALID_ARGUMENT
// when the sizes differ, fewer than 3 pairs are given, or the points are
// (nearly) collinear so the rotation is not determined.
StatusOr<Pose3> EstimateRigidTransform(const std::vector<Eigen::Vector3d>& source,
                                       const std::vector<Eigen::Vector3d>& target);

enum class RansacTermination {
  kConverged,      // an adaptive stop or the iteration budget, with enough inliers
  kTooFewPairs,    // fewer than 3 pairs given
  kTooFewInliers,  // the best hypothesis has fewer than min_inliers
};
const char* RansacTerminationName(RansacTermination termination);

struct RansacResult {
  RansacTermination termination = RansacTermination::kTooFewPairs;
  Pose3 T_target_source;     // meaningful only when kConverged
  std::vector<int> inliers;  // indices into the pair list, ascending
  int iterations = 0;        // samples drawn
  int hypotheses = 0;        // samples that survived the edge-length test
  double inlier_rmse_m = 0.0;
};

// source[i] <-> target[i] are the candidate pairs. `rng` is the caller's
// generator (no hidden global state), advanced by the call.
RansacResult EstimateRigidTransformRansac(const std::vector<Eigen::Vector3d>& source,
                                          const std::vector<Eigen::Vector3d>& target,
                                          const RansacOptions& options, std::mt19937_64& rng);

}  // namespace cmap::matching
