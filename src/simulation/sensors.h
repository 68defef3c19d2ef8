// Sensor models: a rotating multi-beam lidar and a stereo depth camera, ray cast into a Scene.
//
// Both produce a ScanCloud (io/dataset.h) in the sensor frame at one instant (no motion
// distortion within a revolution or exposure):
//  - LidarModel: frame x forward, y left, z up; a return for every beam/azimuth whose ray hits
//    within [min_range_m, max_range_m]; range noise N(0, range_noise_stddev_m) along the ray.
//  - StereoModel: optical frame z forward, x right, y down; one point per pixel whose depth
//    is within [min_range_m, max_range_m]; depth noise N(0, depth_noise_coeff_per_m * z^2)
//    along the pixel ray, the error of stereo triangulation; colour from the hit's albedo
//    under Lambertian sun lighting with a fixed exposure.
// The models precompute their ray tables; Scan() is const and thread-safe given a distinct Rng.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/pose3.h"
#include "io/dataset.h"
#include "simulation/random.h"
#include "simulation/scene.h"

namespace cmap::sim {

// False with a message for parameters the model cannot simulate.
bool IsValid(const LidarIntrinsics& lidar, std::string* error);
bool IsValid(const StereoIntrinsics& stereo, std::string* error);

class LidarModel {
 public:
  explicit LidarModel(const LidarIntrinsics& intrinsics);
  ScanCloud Scan(const Scene& scene, const Pose3& T_world_sensor, Rng& rng) const;
  const LidarIntrinsics& intrinsics() const { return intrinsics_; }
  int num_rays() const { return static_cast<int>(rays_in_sensor_.size()); }

 private:
  LidarIntrinsics intrinsics_;
  std::vector<Eigen::Vector3f> rays_in_sensor_;  // unit directions, beam-major
};

class StereoModel {
 public:
  // `sun_in_world`: unit vector towards the sun; `exposure_gain`: pixel value / radiance, as
  // from ExposureFor().
  StereoModel(const StereoIntrinsics& intrinsics, const Eigen::Vector3d& sun_in_world,
              float exposure_gain);
  ScanCloud Scan(const Scene& scene, const Pose3& T_world_sensor, Rng& rng) const;
  const StereoIntrinsics& intrinsics() const { return intrinsics_; }

  // The gain that renders flat ground of `albedo` lit by a sun at `sun_elevation_deg` at a
  // mid-grey (about 90 of 255), like a camera's auto exposure settled on the scene.
  static float ExposureFor(double albedo, double sun_elevation_deg);

 private:
  StereoIntrinsics intrinsics_;
  Eigen::Vector3f sun_in_world_;
  float exposure_gain_;
  std::vector<Eigen::Vector3f> rays_in_sensor_;  // per pixel, z component 1 (depth units)
};

}  // namespace cmap::sim
