#include "simulation/detections.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "io/trajectory_interpolation.h"

namespace cmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kStampTolerance_s = 1e-3;
constexpr float kTargetRadius_m = 0.3;  // a hit this close to the target is the target itself

// The index of the pose within kStampTolerance_s of `stamp`, or -1.
int IndexAt(const Trajectory& t, double stamp) {
  auto it = std::lower_bound(t.begin(), t.end(), stamp - kStampTolerance_s,
                             [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (it == t.end() || std::abs(it->stamp_s - stamp) > kStampTolerance_s) return -1;
  return int(it - t.begin());
}

// The target's true pose at `stamp`, read between its samples when it has none there (the
// robots' samples need not line up when they start at different times); nullopt outside its
// recording. Ground truth has no gaps, so no gap is too long.
std::optional<Pose3> TargetPoseAt(const DetectableRobot& target, double stamp) {
  auto pose = PoseAt(*target.groundtruth, stamp, std::numeric_limits<double>::infinity());
  if (!pose.ok()) return std::nullopt;
  return *pose;
}

Matrix6d DetectionCovariance(const DetectorOptions& d, double range) {
  const double s_t = d.translation_noise_m + d.translation_noise_per_m * range;
  const double s_r = d.rotation_noise_rad;
  Matrix6d covariance = Matrix6d::Zero();
  covariance.diagonal() << s_t * s_t, s_t * s_t, s_t * s_t, s_r * s_r, s_r * s_r, s_r * s_r;
  return covariance;
}

// A plausible measured pose of a robot in the observer's body frame.
Pose3 PlausibleTarget(const DetectorOptions& d, const Pose3& T_body_sensor, Rng& rng) {
  const double range = rng.Uniform(2.0, std::max(2.0, 0.8 * d.max_range_m));
  const double azimuth = rng.Uniform(-0.5, 0.5) * d.horizontal_fov_deg * kDegToRad;
  const Eigen::Vector3d centre =
      T_body_sensor.translation + range * Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()));
  return Pose3(yaw, centre - Eigen::Vector3d(0, 0, d.target_height_m));
}

}  // namespace

bool DetectorOptions::IsValid(std::string* error) const {
  const bool ok = rate_hz > 0 && rate_hz <= 100 && max_range_m > 0 && horizontal_fov_deg > 0 &&
                  horizontal_fov_deg <= 360 && vertical_fov_deg > 0 && vertical_fov_deg <= 180 &&
                  target_height_m >= 0 && translation_noise_m >= 0 &&
                  translation_noise_per_m >= 0 && rotation_noise_rad >= 0 && rotation_noise_rad < 1;
  if (!ok && error) {
    *error =
        "detector: rate_hz in (0, 100], max_range_m > 0, horizontal_fov_deg in (0, 360], "
        "vertical_fov_deg in (0, 180], noises non-negative (rotation < 1 rad)";
  }
  return ok;
}

bool InFieldOfView(const DetectorOptions& d, const Eigen::Vector3d& sensor_in_body,
                   const Eigen::Vector3d& target_in_body) {
  const Eigen::Vector3d v = target_in_body - sensor_in_body;
  const double range = v.norm();
  if (range > d.max_range_m || range < 1e-6) return false;
  const double azimuth = std::atan2(v.y(), v.x());
  const double elevation = std::atan2(v.z(), v.head<2>().norm());
  return std::abs(azimuth) <= 0.5 * d.horizontal_fov_deg * kDegToRad &&
         std::abs(elevation) <= 0.5 * d.vertical_fov_deg * kDegToRad;
}

std::vector<RobotDetection> SimulateDetections(const Scene& scene, const DetectableRobot& observer,
                                               const std::vector<DetectableRobot>& robots,
                                               Rng& rng) {
  std::vector<RobotDetection> out;
  const DetectorOptions& d = observer.detector;
  const Trajectory& own = *observer.groundtruth;
  if (!d.enabled || own.empty()) return out;
  const double period = 1.0 / d.rate_hz, first = observer.first_look_s;
  for (int m = 0; first + m * period <= own.back().stamp_s + kStampTolerance_s; ++m) {
    const int k = IndexAt(own, first + m * period);
    if (k < 0) continue;
    const Pose3& T_world_observer = own[k].T_world_body;
    const Eigen::Vector3d sensor_in_world = T_world_observer * observer.T_body_sensor.translation;
    for (const DetectableRobot& target : robots) {
      if (target.name == observer.name) continue;
      const std::optional<Pose3> at = TargetPoseAt(target, own[k].stamp_s);
      if (!at) continue;
      const Pose3& T_world_target = *at;
      const Eigen::Vector3d centre = T_world_target * Eigen::Vector3d(0, 0, d.target_height_m);
      const Pose3 T_observer_world = T_world_observer.Inverse();
      if (!InFieldOfView(d, observer.T_body_sensor.translation, T_observer_world * centre))
        continue;
      const Eigen::Vector3f a = sensor_in_world.cast<float>(), b = centre.cast<float>();
      const float length = (b - a).norm();
      RayHit hit;
      if (scene.CastRay(a, (b - a) / length, length - kTargetRadius_m, &hit)) continue;  // occluded
      const double range = (centre - sensor_in_world).norm();
      const double s_t = d.translation_noise_m + d.translation_noise_per_m * range;
      Vector6d xi;
      for (int q = 0; q < 3; ++q)
        xi[q] = rng.Normal(s_t), xi[q + 3] = rng.Normal(d.rotation_noise_rad);
      RobotDetection det;
      det.stamp_s = own[k].stamp_s;
      det.observer = observer.name;
      det.target = target.name;
      det.T_observer_target = (T_observer_world * T_world_target) * ExpSE3(xi);
      det.covariance = DetectionCovariance(d, range);
      out.push_back(det);
    }
  }
  return out;
}

std::vector<RobotDetection> SimulateFalseDetections(const DetectableRobot& observer,
                                                    const std::vector<DetectableRobot>& robots,
                                                    int count, Rng& rng) {
  std::vector<RobotDetection> out;
  const Trajectory& own = *observer.groundtruth;
  std::vector<const DetectableRobot*> targets;
  for (const DetectableRobot& r : robots)
    if (r.name != observer.name && !r.groundtruth->empty()) targets.push_back(&r);
  if (own.empty() || targets.empty()) return out;
  const DetectorOptions& d = observer.detector;
  for (int tries = 0; static_cast<int>(out.size()) < count && tries < 100 * std::max(count, 1); ++tries) {
    const auto k = static_cast<std::size_t>(rng.Uniform() * static_cast<double>(own.size()));
    const DetectableRobot& target = *targets[static_cast<std::size_t>(rng.Uniform() * targets.size())];
    const std::optional<Pose3> at = TargetPoseAt(target, own[k].stamp_s);
    if (!at) continue;
    const double apart = (at->translation - own[k].T_world_body.translation).norm();
    if (apart <= 2.0 * d.max_range_m) continue;
    const bool taken = std::any_of(out.begin(), out.end(), [&](const RobotDetection& o) {
      return o.target == target.name && std::abs(o.stamp_s - own[k].stamp_s) < kStampTolerance_s;
    });
    if (taken) continue;  // one detection per target and stamp, as true ones
    RobotDetection det;
    det.stamp_s = own[k].stamp_s;
    det.observer = observer.name;
    det.target = target.name;
    det.T_observer_target = PlausibleTarget(d, observer.T_body_sensor, rng);
    const Eigen::Vector3d centre = det.T_observer_target * Eigen::Vector3d(0, 0, d.target_height_m);
    det.covariance = DetectionCovariance(d, (centre - observer.T_body_sensor.translation).norm());
    out.push_back(det);
  }
  std::sort(out.begin(), out.end(), [](const RobotDetection& a, const RobotDetection& b) { return a.stamp_s < b.stamp_s; });
  return out;
}

}  // namespace cmap::sim
