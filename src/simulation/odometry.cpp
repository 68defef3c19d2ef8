#include "simulation/odometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cmap::sim {
namespace {

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

Eigen::Matrix3d ZYX(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Pitch and roll of the ZYX decomposition.
void TiltOf(const Eigen::Matrix3d& R, double* pitch, double* roll) {
  *pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  *roll = std::atan2(R(2, 1), R(2, 2));
}

}  // namespace

double YawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

bool OdometryNoiseOptions::IsValid(std::string* error) const {
  const bool ok = std::abs(scale_error) < 0.5 && std::abs(yaw_bias_rad_per_m) < 0.1 &&
                  yaw_noise_rad_per_sqrt_m >= 0 && yaw_noise_rad_per_sqrt_m < 0.5 &&
                  translation_noise_m_per_sqrt_m >= 0 && translation_noise_m_per_sqrt_m < 1 &&
                  tilt_noise_rad >= 0 && tilt_noise_rad < 0.5;
  if (!ok && error) {
    *error =
        "odometry: |scale_error| < 0.5, |yaw_bias_rad_per_m| < 0.1, noises non-negative "
        "(yaw < 0.5, translation < 1, tilt < 0.5)";
  }
  return ok;
}

OdometryResult SimulateOdometry(const Trajectory& gt, const OdometryNoiseOptions& n, Rng& rng) {
  OdometryResult out;
  const Pose3& first = gt.front().T_world_body;
  const double yaw0 = YawOf(first.rotation);
  out.T_world_odom = Pose3(ZYX(yaw0, 0, 0), first.translation);
  double yaw = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < gt.size(); ++k) {
    const Pose3& T = gt[k].T_world_body;
    if (k > 0) {
      const Pose3& prev = gt[k - 1].T_world_body;
      const Eigen::Vector3d dp = prev.R().transpose() * (T.translation - prev.translation);
      const double ds = dp.norm();
      const double dyaw = WrapAngle(YawOf(T.rotation) - YawOf(prev.rotation));
      const Eigen::Vector3d noise(rng.Normal(), rng.Normal(), rng.Normal());
      // Translation uses the attitude at the start of the step (the previous odometry pose).
      p += out.odometry.back().T_world_body.R() *
           ((1.0 + n.scale_error) * dp + n.translation_noise_m_per_sqrt_m * std::sqrt(ds) * noise);
      yaw +=
          dyaw + n.yaw_bias_rad_per_m * ds + rng.Normal(n.yaw_noise_rad_per_sqrt_m * std::sqrt(ds));
    }
    double pitch, roll;
    TiltOf(T.R(), &pitch, &roll);
    const Eigen::Matrix3d R =
        ZYX(yaw, pitch + rng.Normal(n.tilt_noise_rad), roll + rng.Normal(n.tilt_noise_rad));
    out.odometry.push_back({gt[k].stamp_s, Pose3(Eigen::Quaterniond(R).normalized(), p)});
  }
  return out;
}

double PathLength(const Trajectory& t) {
  double length = 0.0;
  for (size_t k = 1; k < t.size(); ++k)
    length += (t[k].T_world_body.translation - t[k - 1].T_world_body.translation).norm();
  return length;
}

double RelativeDriftPercent(const Trajectory& gt, const Trajectory& est,
                            const std::vector<double>& segment_lengths_m) {
  std::vector<double> distance(gt.size(), 0.0);
  for (size_t k = 1; k < gt.size(); ++k)
    distance[k] = distance[k - 1] +
                  (gt[k].T_world_body.translation - gt[k - 1].T_world_body.translation).norm();
  double sum = 0.0;
  int count = 0;
  const size_t step = std::max<size_t>(1, gt.size() / 200);  // ~200 starts, as KITTI's 10 frames
  for (size_t i = 0; i < gt.size(); i += step) {
    size_t j = i;
    for (double length : segment_lengths_m) {
      while (j < gt.size() && distance[j] - distance[i] < length) ++j;
      if (j >= gt.size()) break;
      const Pose3 rel_gt = gt[i].T_world_body.Inverse() * gt[j].T_world_body;
      const Pose3 rel_est = est[i].T_world_body.Inverse() * est[j].T_world_body;
      sum += (rel_est.Inverse() * rel_gt).translation.norm() / length;
      ++count;
    }
  }
  return count > 0 ? 100.0 * sum / count : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace cmap::sim
