// Synthetic inputs with known answers for the map tests: ground patches of a
// known height function, chunks, poses.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/dataset.h"
#include "map/map_chunk.h"

namespace cmap::map::testing {

using HeightFunction = std::function<double(double x, double y)>;

inline Pose3 PoseXyzYaw(double x, double y, double z, double yaw_rad) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(x, y, z));
}

// Points on a regular grid of `spacing_m` over the square of half width
// `half_width_m` around (cx, cy), at height z(x, y) plus Gaussian noise.
inline Eigen::Matrix3Xf GroundPatch(double cx, double cy, double half_width_m, double spacing_m,
                                    const HeightFunction& z, double noise_m = 0.0,
                                    std::mt19937* rng = nullptr) {
  const int n = static_cast<int>(std::floor(2 * half_width_m / spacing_m)) + 1;
  Eigen::Matrix3Xf points(3, n * n);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = cx - half_width_m + i * spacing_m;
      const double y = cy - half_width_m + j * spacing_m;
      const double dz = (noise_m > 0 && rng) ? noise_m * noise(*rng) : 0.0;
      points.col(i * n + j) = Eigen::Vector3f(x, y, z(x, y) + dz);
    }
  }
  return points;
}

// Points given in the world frame, expressed in the frame of T_world_keyframe.
inline Eigen::Matrix3Xf InFrame(const Pose3& T_world_keyframe, const Eigen::Matrix3Xf& in_world) {
  const Pose3 T_keyframe_world = T_world_keyframe.Inverse();
  Eigen::Matrix3Xf out(3, in_world.cols());
  for (Eigen::Index i = 0; i < in_world.cols(); ++i)
    out.col(i) = (T_keyframe_world * in_world.col(i).cast<double>()).cast<float>();
  return out;
}

inline MapChunk MakeChunk(RobotId robot, int index, Eigen::Matrix3Xf points_in_keyframe,
                          double voxel_size_m = 0.1) {
  MapChunk chunk;
  chunk.robot = robot;
  chunk.keyframe = MakeKey(robot, index);
  chunk.stamp_s = index;
  chunk.voxel_size_m = voxel_size_m;
  chunk.points_in_keyframe = std::move(points_in_keyframe);
  return chunk;
}

}  // namespace cmap::map::testing
