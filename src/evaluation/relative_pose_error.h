// Relative pose error (RPE) over travelled-distance segments, as in the KITTI
// odometry benchmark and evo's `rpe --delta D --delta_unit m`.
//
// For a segment length L and every matched pose i (KITTI steps 10 frames; here
// every pose is a start), j is the first later pose whose ground-truth distance
// is at least distance_m[i] + L. The error of that segment is
//   E = (T_gt_i^-1 T_gt_j)^-1 (T_est_i^-1 T_est_j),
// the estimated motion seen from the true one, in body frame i. It does not
// depend on a global alignment of the estimate.
#pragma once

#include <vector>

#include "geometry/pose3.h"

namespace cmap {

// RPE statistics for one segment length. With pairs == 0 (the evaluated path
// is shorter than length_m) every statistic is NaN.
struct SegmentError {
  double length_m = 0.0;
  int pairs = 0;
  double translation_rmse_m = 0.0;        // sqrt(mean |t(E)|^2)
  double translation_mean_percent = 0.0;  // mean |t(E)| / length_m * 100 (KITTI's t_err)
  double rotation_rmse_deg = 0.0;         // sqrt(mean angle(E)^2)
};

// One SegmentError per entry of `lengths_m`, in that order. T_gt, T_est and
// distance_m are indexed by matched pose and have equal length; distance_m is
// the ground-truth distance travelled (m), non-decreasing. Lengths must be
// positive (EvaluationOptions::Validate checks this); violating the
// preconditions is a programmer error.
std::vector<SegmentError> RelativePoseErrors(const std::vector<Pose3>& T_gt,
                                             const std::vector<Pose3>& T_est,
                                             const std::vector<double>& distance_m,
                                             const std::vector<double>& lengths_m);

}  // namespace cmap
