#include "evaluation/trajectory_metrics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "evaluation/association.h"
#include "geometry/so3.h"

namespace cmap {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// The matched poses, indexed by pair, with the ground-truth distance travelled
// since the first pair.
struct MatchedPoses {
  std::vector<double> stamp_s;
  std::vector<double> distance_m;
  std::vector<Pose3> T_gt;
  std::vector<Pose3> T_est;
};

MatchedPoses Gather(const Trajectory& gt, const Trajectory& est, const Association& association) {
  const std::vector<double> cumulative_m = CumulativeDistances(gt);
  const double origin_m = cumulative_m[association.pairs.front().gt_index];
  MatchedPoses matched;
  for (const AssociatedPair& pair : association.pairs) {
    matched.stamp_s.push_back(gt[pair.gt_index].stamp_s);
    matched.distance_m.push_back(cumulative_m[pair.gt_index] - origin_m);
    matched.T_gt.push_back(gt[pair.gt_index].T_world_body);
    matched.T_est.push_back(est[pair.est_index].T_world_body);
  }
  return matched;
}

StatusOr<Pose3> Alignment(const MatchedPoses& matched, AlignmentMode mode) {
  if (mode == AlignmentMode::kNone) return Pose3::Identity();
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (std::size_t k = 0; k < matched.T_gt.size(); ++k) {
    p_gt.push_back(matched.T_gt[k].translation);
    p_est.push_back(matched.T_est[k].translation);
  }
  return AlignSE3(p_gt, p_est);
}

PoseError ErrorOf(const Pose3& T_gtworld_gt, const Pose3& T_gtworld_est) {
  PoseError error;
  error.translation_error_m = T_gtworld_est.translation - T_gtworld_gt.translation;
  const Eigen::Matrix3d R_err = T_gtworld_gt.R().transpose() * T_gtworld_est.R();
  error.rotation_error_deg = LogSO3(R_err).norm() * kRadToDeg;
  error.rpy_error_deg = RollPitchYaw(R_err) * kRadToDeg;
  return error;
}

// Fills the summary statistics of `errors` from errors->poses (non-empty).
void Summarise(TrajectoryErrors* errors) {
  double sum_t2 = 0.0, sum_r2 = 0.0;
  for (const PoseError& p : errors->poses) {
    sum_t2 += p.translation_error_m.squaredNorm();
    sum_r2 += p.rotation_error_deg * p.rotation_error_deg;
    errors->mae_xyz_m += p.translation_error_m.cwiseAbs();
    errors->mse_xyz_m2 += p.translation_error_m.cwiseAbs2();
    errors->mae_rpy_deg += p.rpy_error_deg.cwiseAbs();
    errors->mse_rpy_deg2 += p.rpy_error_deg.cwiseAbs2();
  }
  const double n = static_cast<double>(errors->poses.size());
  errors->ate_rmse_m = std::sqrt(sum_t2 / n);
  errors->rot_rmse_deg = std::sqrt(sum_r2 / n);
  errors->mae_xyz_m /= n;
  errors->mse_xyz_m2 /= n;
  errors->mae_rpy_deg /= n;
  errors->mse_rpy_deg2 /= n;
  errors->distance_m = errors->poses.back().distance_m;
  errors->final_error_m = errors->poses.back().translation_error_m.norm();
  errors->drift_percent = errors->distance_m > 0.0
                              ? errors->final_error_m / errors->distance_m * 100.0
                              : std::numeric_limits<double>::quiet_NaN();
}

// atan2 returns -pi for a -0 numerator; the header promises (-pi, pi]. Adding
// 0.0 also turns -0 into 0, which the CSV would otherwise print as "-0".
double HalfOpenAngle(double angle_rad) {
  return angle_rad <= -std::numbers::pi ? std::numbers::pi : angle_rad + 0.0;
}

}  // namespace

Status EvaluationOptions::Validate() const {
  if (!std::isfinite(max_time_diff_s) || max_time_diff_s < 0.0) {
    return InvalidArgument(
        fmt::format("max_time_diff_s = {} must be finite and >= 0", max_time_diff_s));
  }
  for (double length_m : rpe_segment_lengths_m) {
    if (!std::isfinite(length_m) || length_m <= 0.0) {
      return InvalidArgument(
          fmt::format("rpe_segment_lengths_m holds {}; every length must be finite and > 0",
                      length_m));
    }
  }
  return Status::Ok();
}

StatusOr<TrajectoryErrors> EvaluateTrajectory(const Trajectory& gt, const Trajectory& est,
                                              const EvaluationOptions& options) {
  CMAP_RETURN_IF_ERROR(options.Validate());
  // 1. Pair poses by stamp.
  const StatusOr<Association> association = Associate(gt, est, options.max_time_diff_s);
  if (!association.ok()) return association.status();
  MatchedPoses matched = Gather(gt, est, *association);

  // 2. Bring the estimate into the ground-truth world frame.
  const StatusOr<Pose3> T_gtworld_estworld = Alignment(matched, options.alignment);
  if (!T_gtworld_estworld.ok()) return T_gtworld_estworld.status();
  for (Pose3& T : matched.T_est) T = *T_gtworld_estworld * T;

  // 3. Per-pose errors, then their statistics.
  TrajectoryErrors errors;
  errors.alignment = options.alignment;
  errors.T_gtworld_estworld = *T_gtworld_estworld;
  for (std::size_t k = 0; k < matched.T_gt.size(); ++k) {
    PoseError error = ErrorOf(matched.T_gt[k], matched.T_est[k]);
    error.stamp_s = matched.stamp_s[k];
    error.distance_m = matched.distance_m[k];
    errors.poses.push_back(error);
  }
  Summarise(&errors);

  // 4. Relative errors over distance segments.
  errors.rpe = RelativePoseErrors(matched.T_gt, matched.T_est, matched.distance_m,
                                  options.rpe_segment_lengths_m);
  return errors;
}

Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R) {
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {HalfOpenAngle(roll), HalfOpenAngle(pitch), HalfOpenAngle(yaw)};
}

std::vector<double> CumulativeDistances(const Trajectory& trajectory) {
  std::vector<double> cumulative_m;
  if (trajectory.empty()) return cumulative_m;
  cumulative_m.reserve(trajectory.size());
  cumulative_m.push_back(0.0);
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    cumulative_m.push_back(cumulative_m.back() + TranslationDistance(trajectory[i].T_world_body,
                                                                     trajectory[i - 1].T_world_body));
  }
  return cumulative_m;
}

std::string ErrorsToCsv(const TrajectoryErrors& errors) {
  std::string out =
      "stamp_s,distance_m,error_m,error_x_m,error_y_m,error_z_m,"
      "rotation_error_deg,roll_error_deg,pitch_error_deg,yaw_error_deg\n";
  for (const PoseError& p : errors.poses) {
    const Eigen::Vector3d& e = p.translation_error_m;
    const Eigen::Vector3d& rpy = p.rpy_error_deg;
    out += fmt::format("{:.9f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                       p.stamp_s, p.distance_m, e.norm(), e.x(), e.y(), e.z(),
                       p.rotation_error_deg, rpy.x(), rpy.y(), rpy.z());
  }
  return out;
}

}  // namespace cmap
