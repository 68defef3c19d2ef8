// Trajectory accuracy against ground truth: ATE, rotation error, per-axis MAE
// and MSE, distance travelled, final drift and RPE per distance segment.
//
// Frames and units: ground-truth poses T_gtworld_body, estimated poses
// T_estworld_body (see alignment.h), stamps in seconds, positions in metres,
// angles in degrees in every result. For matched pose k, with the estimate
// already aligned (T_gtworld_estworld * T_estworld_body):
//   translation error  e_k = p_est_k - p_gt_k, in the ground-truth world frame;
//   rotation error     R_err_k = R_gt_k^T R_est_k, in the ground-truth body
//                      frame; its angle is |LogSO3(R_err_k)| in [0, 180] deg;
//   roll/pitch/yaw     of R_err_k by the ZYX convention
//                      R_err = Rz(yaw) Ry(pitch) Rx(roll), roll and yaw in
//                      (-180, 180], pitch in [-90, 90] (see RollPitchYaw).
// All functions are pure and thread-safe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/status.h"
#include "evaluation/alignment.h"
#include "evaluation/relative_pose_error.h"
#include "geometry/pose3.h"
#include "io/trajectory_io.h"

namespace cmap {

// All settings of the evaluation module; defaults live here only.
struct EvaluationOptions {
  AlignmentMode alignment = AlignmentMode::kNone;
  // Association tolerance |t_est - t_gt| (s); evo's default --t_max_diff.
  double max_time_diff_s = 0.01;
  // RPE segment lengths (m). Rover traverses run from tens of metres to a few
  // kilometres, so short segments show local odometry quality and long ones
  // the drift that loop closures and peers must remove.
  std::vector<double> rpe_segment_lengths_m = {1.0, 10.0, 50.0, 100.0};

  // kInvalidArgument naming the first bad field: max_time_diff_s negative or
  // not finite, or a segment length that is not finite and positive.
  Status Validate() const;
};

// The error of one matched pose.
struct PoseError {
  double stamp_s = 0.0;     // ground-truth stamp
  double distance_m = 0.0;  // along ground truth since the first matched pose
  Eigen::Vector3d translation_error_m = Eigen::Vector3d::Zero();  // e_k, x y z
  double rotation_error_deg = 0.0;                               // angle of R_err_k
  Eigen::Vector3d rpy_error_deg = Eigen::Vector3d::Zero();       // roll pitch yaw of R_err_k
};

struct TrajectoryErrors {
  AlignmentMode alignment = AlignmentMode::kNone;
  Pose3 T_gtworld_estworld;  // identity for AlignmentMode::kNone
  std::vector<PoseError> poses;  // one per matched pair, in time order

  double ate_rmse_m = 0.0;    // sqrt(mean |e_k|^2)
  double rot_rmse_deg = 0.0;  // sqrt(mean angle_k^2)
  Eigen::Vector3d mae_xyz_m = Eigen::Vector3d::Zero();     // mean |e_k| per axis
  Eigen::Vector3d mse_xyz_m2 = Eigen::Vector3d::Zero();    // mean e_k^2 per axis
  Eigen::Vector3d mae_rpy_deg = Eigen::Vector3d::Zero();   // mean |roll|, |pitch|, |yaw|
  Eigen::Vector3d mse_rpy_deg2 = Eigen::Vector3d::Zero();  // mean roll^2, pitch^2, yaw^2
  // Path length of the ground truth between the first and last matched poses,
  // over every ground-truth pose in between (not only the matched ones, which
  // would cut corners when the estimate is sparser).
  double distance_m = 0.0;
  double final_error_m = 0.0;  // |e| of the last matched pose
  // final_error_m / distance_m * 100; NaN when distance_m is 0 (no motion).
  double drift_percent = 0.0;
  std::vector<SegmentError> rpe;  // one per options.rpe_segment_lengths_m
};

// Evaluates `est` against `gt`:
//   1. validate the options,
//   2. associate stamps (association.h),
//   3. align the estimate (alignment.h) if options.alignment is kSE3,
//   4. per-pose errors, then their statistics and the RPE.
// Fails with kInvalidArgument for bad options, an empty trajectory, decreasing
// stamps or no associated stamps, and with kFailedPrecondition when se3
// alignment has fewer than 2 matched poses.
StatusOr<TrajectoryErrors> EvaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                              const EvaluationOptions& options);

// Roll, pitch, yaw (rad) of R = Rz(yaw) Ry(pitch) Rx(roll). At pitch = +-90 deg
// only roll -+ yaw is defined; the split returned there is arbitrary.
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R);

// Cumulative path length (m) along `trajectory`: element i is the sum of
// |p_k - p_(k-1)| for k = 1..i; element 0 is 0. Empty for an empty input.
std::vector<double> CumulativeDistances(const Trajectory& trajectory);

// The error-against-distance table (the seed paper's main plot) as CSV: a
// header row, then one row per matched pose:
//   stamp_s,distance_m,error_m,error_x_m,error_y_m,error_z_m,
//   rotation_error_deg,roll_error_deg,pitch_error_deg,yaw_error_deg
std::string ErrorsToCsv(const TrajectoryErrors& errors);

}  // namespace cmap
