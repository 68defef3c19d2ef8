// Simulated lidar scans of a small lunar world (src/simulation) as the
// matching module's clouds, for the matching benchmarks: the input the front
// end gives the matcher, without a dataset on disk.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "geometry/pose3.h"
#include "matching/preprocess.h"
#include "matching/types.h"
#include "simulation/random.h"
#include "simulation/sensors.h"
#include "simulation/world.h"

namespace cmap::benchmarks {

// A 120 m world with the default terrain, craters and rocks; big rocks are
// kept off the benchmark's path, x in [-10, 10] along y = 0.
inline const sim::World& BenchmarkWorld() {
  static const sim::World world = [] {
    sim::WorldOptions options;
    options.size_m = 120.0;
    return sim::GenerateWorld(options, 7, {sim::Corridor{{{-12.0, 0.0}, {12.0, 0.0}}, 2.0}});
  }();
  return world;
}

// A 16-beam lidar 1.2 m above the ground at (x_m, 0), heading yaw_rad.
inline Pose3 SensorPose(float x_m, double yaw_rad) {
  const float z_m = BenchmarkWorld().scene.HeightAt(x_m, 0.0f) + 1.2f;
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(x_m, 0, z_m));
}

// One revolution at T_world_sensor, in the sensor frame.
inline matching::PointCloud SimulatedScan(const Pose3& T_world_sensor, std::uint64_t seed) {
  const sim::LidarModel lidar{LidarIntrinsics{}};
  sim::Rng rng(seed);
  const ScanCloud scan = lidar.Scan(BenchmarkWorld().scene, T_world_sensor, rng);
  matching::PointCloud cloud;
  for (int i = 0; i < scan.xyz.cols(); ++i) cloud.points.push_back(scan.xyz.col(i));
  return cloud;
}

// Scans every 2 m over [-4, 4] m merged into the frame of the one at x = 0,
// as a 10 m submap (one revolution of regolith is too little to describe).
inline matching::PointCloud SimulatedSubmap() {
  const Pose3 T_sensor0_world = SensorPose(0.0f, 0.0).Inverse();
  matching::PointCloud submap;
  for (int k = -2; k <= 2; ++k) {
    const Pose3 T_world_sensor = SensorPose(2.0f * k, 0.0);
    const Pose3 T_sensor0_sensor = T_sensor0_world * T_world_sensor;
    for (const Eigen::Vector3f& p : SimulatedScan(T_world_sensor, 100 + k).points) {
      submap.points.push_back((T_sensor0_sensor * p.cast<double>()).cast<float>());
    }
  }
  return submap;
}

// The matcher's step 1 on `cloud`: filtered, downsampled, with normals.
inline StatusOr<matching::SurfaceCloud> Surface(const matching::PointCloud& cloud,
                                                const matching::PreprocessOptions& options) {
  auto filtered = matching::FilterAndDownsample(cloud, options);
  if (!filtered.ok()) return filtered.status();
  return matching::EstimateNormals(*filtered, options);
}

}  // namespace cmap::benchmarks
