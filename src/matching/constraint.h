// Step 6 of the pipeline: the match as a pose-graph constraint.
//
// A MatchConstraint is a plain value (CMAP's Pose3 and Matrix6d, no PCL) that
// the wiring turns into a PoseConstraint: to a landmark of another robot's
// keyframe it is a separator between T_enu_keyframe and the scan's pose, to
// an own older keyframe an intra-robot loop closure, and T_enu_scan alone an
// absolute constraint from the ENU base node (the paper's alternative).
//
// Information: the Gauss-Newton Hessian of the final alignment divided by the
// squared residual scale, information = J^T J / sigma^2 * information_scale
// with sigma = max(fitness_rmse_m, min_sigma_m), in the [translation;
// rotation] tangent of pose3.h, perturbed on the right:
// T_keyframe_scan_true = T_keyframe_scan * ExpSE3(delta). The same matrix
// applies to T_enu_scan (a right perturbation does not see the left factor).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/pose3.h"
#include "matching/icp.h"
#include "matching/landmark_store.h"
#include "matching/options.h"

namespace cmap::matching {

enum class MatchTermination {
  kAccepted,
  kInvalidInput,           // empty or inconsistent scan features, invalid pose guess
  kNoLandmarksInWindow,    // fewer than min_correspondences landmarks in the window
  kTooFewCorrespondences,  // fewer than min_correspondences mutual descriptor pairs
  kRansacFailed,           // no hypothesis with ransac.min_inliers
  kIcpFailed,              // ICP lost its correspondences or ran out of iterations
  kTooFewInliers,          // below constraint.min_icp_inliers or min_overlap
  kFitnessTooHigh,         // residual RMS above constraint.max_fitness_rmse_m
  kDegenerate,             // J^T J nearly singular (a plane, a corridor)
};
const char* MatchTerminationName(MatchTermination termination);

// How the final transform was obtained.
enum class Refinement {
  kNone,             // the match failed before a transform was estimated
  kIcpPointToPlane,  // ICP against the matched keyframe's dense surface (own keyframes)
  kKeypointsOnly,    // the keyframe came as a summary (no cloud): RANSAC on keypoints
};
const char* RefinementName(Refinement refinement);

struct MatchConstraint {
  MatchTermination termination = MatchTermination::kInvalidInput;
  std::string message;  // why it was rejected, empty when accepted
  Refinement refinement = Refinement::kNone;
  KeyframeId matched_keyframe;              // the keyframe holding most RANSAC inliers
  Pose3 T_enu_scan;                         // the scan's pose in ENU
  Pose3 T_keyframe_scan;                    // the scan relative to matched_keyframe
  Pose3 T_keyframe_scan_ransac;             // the RANSAC first guess ICP started from
  Matrix6d information = Matrix6d::Zero();  // zero unless accepted
  double score_rmse_m = 0.0;                // final residual RMS (point-to-plane, or keypoint)
  double overlap = 0.0;                     // ICP overlap; RANSAC inlier ratio for kKeypointsOnly
  int num_window_landmarks = 0;
  int num_correspondences = 0;  // mutual descriptor pairs
  int num_ransac_inliers = 0;
  int num_icp_inliers = 0;
  int icp_iterations = 0;

  bool accepted() const { return termination == MatchTermination::kAccepted; }
};

// J^T J / sigma^2 * information_scale, symmetrised. Positive definite whenever
// `hessian` is; sigma grows with fitness_rmse_m, so a worse fit gives a
// smaller information (in the Loewner order).
Matrix6d InformationFromHessian(const Matrix6d& hessian, double fitness_rmse_m,
                                const ConstraintOptions& options);

// Sum of J^T J of the point-to-point residuals T * source[i] - target[i]
// over `inliers` (right perturbation, as icp.h): the Hessian of a
// keypoints-only alignment.
Matrix6d PointToPointHessian(const Pose3& T_target_source,
                             const std::vector<Eigen::Vector3d>& source,
                             const std::vector<int>& inliers);

// kAccepted when the alignment passes every gate of `options` for its
// refinement (ICP: min_icp_inliers, min_overlap, max_fitness_rmse_m;
// keypoints only: min_keypoint_inliers, max_keypoint_rmse_m; both: the
// conditioning of `hessian`); otherwise the failed gate, with a message
// naming the numbers. `message` may be null.
MatchTermination ApplyGates(Refinement refinement, int inliers, double overlap,
                            double fitness_rmse_m, const Matrix6d& hessian,
                            const ConstraintOptions& options, std::string* message);

}  // namespace cmap::matching
