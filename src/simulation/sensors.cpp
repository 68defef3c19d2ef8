#include "simulation/sensors.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cmap::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr float kAmbient = 0.1f;  // earthshine and light scattered off nearby slopes
const Eigen::Vector3f kRegolithTint(1.0f, 0.95f, 0.88f);

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

}  // namespace

bool IsValid(const LidarIntrinsics& l, std::string* error) {
  if (l.num_beams < 1 || l.num_beams > 256 || l.columns < 1 || l.columns > 100000)
    return Fail(error, "lidar: num_beams in [1, 256] and columns in [1, 100000]");
  if (!(l.vertical_min_deg >= -90 && l.vertical_min_deg <= l.vertical_max_deg &&
        l.vertical_max_deg <= 90))
    return Fail(error, "lidar: -90 <= vertical_min_deg <= vertical_max_deg <= 90");
  if (!(l.min_range_m >= 0 && l.min_range_m < l.max_range_m) || !(l.range_noise_stddev_m >= 0))
    return Fail(error, "lidar: 0 <= min_range_m < max_range_m and range_noise_stddev_m >= 0");
  return true;
}

bool IsValid(const StereoIntrinsics& s, std::string* error) {
  if (s.width_px < 1 || s.height_px < 1 || s.width_px * s.height_px > 4000000)
    return Fail(error, "stereo: width_px, height_px >= 1 and at most 4e6 pixels");
  if (!(s.fx_px > 0 && s.fy_px > 0) || !(s.baseline_m > 0))
    return Fail(error, "stereo: fx_px, fy_px and baseline_m must be positive");
  if (!(s.min_range_m > 0 && s.min_range_m < s.max_range_m) || !(s.depth_noise_coeff_per_m >= 0))
    return Fail(error, "stereo: 0 < min_range_m < max_range_m and depth_noise_coeff_per_m >= 0");
  return true;
}

LidarModel::LidarModel(const LidarIntrinsics& intrinsics) : intrinsics_(intrinsics) {
  const auto& l = intrinsics_;
  rays_in_sensor_.reserve(size_t(l.num_beams) * l.columns);
  for (int b = 0; b < l.num_beams; ++b) {
    const double step =
        l.num_beams > 1 ? (l.vertical_max_deg - l.vertical_min_deg) / (l.num_beams - 1) : 0;
    const double elevation = (l.vertical_min_deg + b * step) * kDegToRad;
    for (int c = 0; c < l.columns; ++c) {
      const double azimuth = 2.0 * M_PI * c / l.columns;
      rays_in_sensor_.emplace_back(float(std::cos(elevation) * std::cos(azimuth)),
                                   float(std::cos(elevation) * std::sin(azimuth)),
                                   float(std::sin(elevation)));
    }
  }
}

ScanCloud LidarModel::Scan(const Scene& scene, const Pose3& T_world_sensor, Rng& rng) const {
  const Eigen::Matrix3f R = T_world_sensor.R().cast<float>();
  const Eigen::Vector3f origin = T_world_sensor.translation.cast<float>();
  const auto& l = intrinsics_;
  std::vector<Eigen::Vector3f> points;
  points.reserve(rays_in_sensor_.size());
  for (const Eigen::Vector3f& ray : rays_in_sensor_) {
    RayHit hit;
    if (!scene.CastRay(origin, R * ray, float(l.max_range_m), &hit)) continue;
    const double range = hit.range_m + rng.Normal(l.range_noise_stddev_m);
    if (range < l.min_range_m || range > l.max_range_m) continue;
    points.push_back(float(range) * ray);
  }
  ScanCloud cloud;
  cloud.xyz.resize(3, Eigen::Index(points.size()));
  for (size_t k = 0; k < points.size(); ++k) cloud.xyz.col(Eigen::Index(k)) = points[k];
  return cloud;
}

StereoModel::StereoModel(const StereoIntrinsics& intrinsics, const Eigen::Vector3d& sun_in_world,
                         float exposure_gain)
    : intrinsics_(intrinsics),
      sun_in_world_(sun_in_world.normalized().cast<float>()),
      exposure_gain_(exposure_gain) {
  const auto& s = intrinsics_;
  rays_in_sensor_.reserve(size_t(s.width_px) * s.height_px);
  for (int v = 0; v < s.height_px; ++v)
    for (int u = 0; u < s.width_px; ++u)
      rays_in_sensor_.emplace_back(float((u + 0.5 - s.cx_px) / s.fx_px),
                                   float((v + 0.5 - s.cy_px) / s.fy_px), 1.0f);
}

float StereoModel::ExposureFor(double albedo, double sun_elevation_deg) {
  const double radiance = albedo * (kAmbient + std::sin(sun_elevation_deg * kDegToRad));
  return float(90.0 / radiance);
}

ScanCloud StereoModel::Scan(const Scene& scene, const Pose3& T_world_sensor, Rng& rng) const {
  const Eigen::Matrix3f R = T_world_sensor.R().cast<float>();
  const Eigen::Vector3f origin = T_world_sensor.translation.cast<float>();
  const auto& s = intrinsics_;
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colours;
  points.reserve(rays_in_sensor_.size());
  colours.reserve(rays_in_sensor_.size());
  for (const Eigen::Vector3f& ray : rays_in_sensor_) {
    const float norm = ray.norm();
    RayHit hit;
    // Depth z = range / |ray| since the ray has unit z.
    if (!scene.CastRay(origin, R * (ray / norm), float(s.max_range_m) * norm, &hit)) continue;
    const double depth = hit.range_m / norm;
    const double noisy = depth + rng.Normal(s.depth_noise_coeff_per_m * depth * depth);
    if (noisy < s.min_range_m || noisy > s.max_range_m) continue;
    points.push_back(float(noisy) * ray);
    const float lit = kAmbient + std::max(0.0f, hit.normal.dot(sun_in_world_));
    const Eigen::Vector3f rgb =
        (exposure_gain_ * hit.albedo * lit * kRegolithTint).cwiseMin(255.0f);
    colours.push_back(rgb.array().round().cast<uint8_t>());
  }
  ScanCloud cloud;
  cloud.xyz.resize(3, Eigen::Index(points.size()));
  cloud.rgb.resize(3, Eigen::Index(points.size()));
  for (size_t k = 0; k < points.size(); ++k) {
    cloud.xyz.col(Eigen::Index(k)) = points[k];
    cloud.rgb.col(Eigen::Index(k)) = colours[k];
  }
  return cloud;
}

}  // namespace cmap::sim
