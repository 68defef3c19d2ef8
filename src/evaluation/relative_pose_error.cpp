#include "evaluation/relative_pose_error.h"

#include <cassert>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>

namespace cmap {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

SegmentError SegmentErrorFor(const std::vector<Pose3>& T_gt, const std::vector<Pose3>& T_est,
                             const std::vector<double>& distance_m, double length_m) {
  SegmentError result;
  result.length_m = length_m;
  double sum_t2 = 0.0, sum_t = 0.0, sum_r2 = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < T_gt.size(); ++i) {
    // distance_m is non-decreasing, so the segment end only moves forward.
    if (j < i) j = i;
    while (j < T_gt.size() && distance_m[j] < distance_m[i] + length_m) ++j;
    if (j == T_gt.size()) break;
    const Pose3 E = (T_gt[i].Inverse() * T_gt[j]).Inverse() * (T_est[i].Inverse() * T_est[j]);
    const double t = E.translation.norm();
    const double r = RotationAngle(Pose3::Identity(), E);
    sum_t2 += t * t;
    sum_t += t;
    sum_r2 += r * r;
    ++result.pairs;
  }
  if (result.pairs == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    result.translation_rmse_m = result.translation_mean_percent = result.rotation_rmse_deg = nan;
    return result;
  }
  const double n = result.pairs;
  result.translation_rmse_m = std::sqrt(sum_t2 / n);
  result.translation_mean_percent = sum_t / n / length_m * 100.0;
  result.rotation_rmse_deg = std::sqrt(sum_r2 / n) * kRadToDeg;
  return result;
}

}  // namespace

std::vector<SegmentError> RelativePoseErrors(const std::vector<Pose3>& T_gt,
                                             const std::vector<Pose3>& T_est,
                                             const std::vector<double>& distance_m,
                                             const std::vector<double>& lengths_m) {
  assert(T_gt.size() == T_est.size() && T_gt.size() == distance_m.size());
  std::vector<SegmentError> out;
  out.reserve(lengths_m.size());
  for (double length_m : lengths_m) {
    assert(length_m > 0.0);
    out.push_back(SegmentErrorFor(T_gt, T_est, distance_m, length_m));
  }
  return out;
}

}  // namespace cmap
