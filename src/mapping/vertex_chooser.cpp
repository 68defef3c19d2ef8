#include "mapping/vertex_chooser.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/trajectory_interpolation.h"

namespace cmap::mapping {

VertexChooser::VertexChooser(const VertexRule& rule, Trajectory odometry)
    : rule_(rule), odometry_(std::move(odometry)) {
  path_m_.reserve(odometry_.size());
  for (std::size_t i = 0; i < odometry_.size(); ++i) {
    path_m_.push_back(i == 0 ? 0.0
                             : path_m_[i - 1] + (odometry_[i].T_world_body.translation -
                                                 odometry_[i - 1].T_world_body.translation).norm());
  }
}

Status VertexChooser::AppendOdometry(const StampedPose& sample) {
  const Pose3& T = sample.T_world_body;
  if (!std::isfinite(sample.stamp_s) || !T.translation.allFinite() || !T.rotation.coeffs().allFinite() ||
      std::abs(T.rotation.norm() - 1.0) > 1e-3) {
    return InvalidArgument(fmt::format("odometry at {:.6f} s: non-finite stamp or pose, or no unit quaternion",
                                       sample.stamp_s));
  }
  if (!odometry_.empty() && sample.stamp_s <= odometry_.back().stamp_s) {
    return InvalidArgument(fmt::format("odometry at {:.6f} s is not after the last sample ({:.6f} s)",
                                       sample.stamp_s, odometry_.back().stamp_s));
  }
  const double step = odometry_.empty() ? 0.0 : (T.translation - odometry_.back().T_world_body.translation).norm();
  path_m_.push_back(path_m_.empty() ? 0.0 : path_m_.back() + step);
  odometry_.push_back(sample);
  odometry_.back().T_world_body.rotation.normalize();
  return Status::Ok();
}

double VertexChooser::newest_odometry_stamp_s() const {
  return odometry_.empty() ? -std::numeric_limits<double>::infinity() : odometry_.back().stamp_s;
}

StatusOr<double> VertexChooser::PathAt(double stamp_s) const {
  if (odometry_.empty() || !(stamp_s >= odometry_.front().stamp_s && stamp_s <= odometry_.back().stamp_s)) {
    return InvalidArgument(fmt::format("stamp {:.6f} is outside the odometry", stamp_s));
  }
  const auto after = std::lower_bound(odometry_.begin(), odometry_.end(), stamp_s,
                                      [](const StampedPose& p, double t) { return p.stamp_s < t; });
  const auto i = static_cast<std::size_t>(after - odometry_.begin());
  if (i == 0 || after->stamp_s == stamp_s) return path_m_[i];
  const double alpha = (stamp_s - odometry_[i - 1].stamp_s) / (odometry_[i].stamp_s - odometry_[i - 1].stamp_s);
  return path_m_[i - 1] + alpha * (path_m_[i] - path_m_[i - 1]);
}

StatusOr<VertexChooser::Verdict> VertexChooser::Judge(double stamp_s, VertexChoice* choice) const {
  auto path = PathAt(stamp_s);
  if (!path.ok()) return Verdict::kOutsideOdometry;
  auto pose = PoseAt(odometry_, stamp_s, rule_.odometry_max_gap_s);
  if (!pose.ok()) return pose.status();
  if (last_ && stamp_s - last_->stamp_s < rule_.period_s - rule_.slack_s &&
      *path - last_->path_m < rule_.distance_m &&
      RotationAngle(last_->T_odom_body, *pose) < rule_.angle_deg * M_PI / 180.0) {
    return Verdict::kNotDue;
  }
  *choice = {stamp_s, *path, *pose};
  return Verdict::kChosen;
}

}  // namespace cmap::mapping
