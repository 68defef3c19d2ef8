// Synthetic point clouds with known geometry for the matching tests.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "matching/types.h"

namespace cmap::matching::testing {

// Points on a regular grid of `spacing_m` over the rectangle spanned by `u`
// and `v` (full edge vectors) from `corner`.
inline void AddGridPatch(const Eigen::Vector3f& corner, const Eigen::Vector3f& u,
                         const Eigen::Vector3f& v, float spacing_m, PointCloud* cloud) {
  const int nu = static_cast<int>(u.norm() / spacing_m);
  const int nv = static_cast<int>(v.norm() / spacing_m);
  for (int i = 0; i <= nu; ++i) {
    for (int j = 0; j <= nv; ++j) {
      cloud->points.push_back(corner + u * (static_cast<float>(i) / nu) +
                              v * (static_cast<float>(j) / nv));
    }
  }
}

// A room-like scene: a floor, two walls and three boxes standing on the floor,
// sampled every `spacing_m`; the sensor sits at (0, 0, 1.5).
inline PointCloud MakeBoxScene(float spacing_m = 0.1f) {
  PointCloud cloud;
  AddGridPatch({-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, spacing_m, &cloud);  // floor
  AddGridPatch({-10, 10, 0}, {20, 0, 0}, {0, 0, 4}, spacing_m, &cloud);    // north wall
  AddGridPatch({10, -10, 0}, {0, 20, 0}, {0, 0, 4}, spacing_m, &cloud);    // east wall
  const Eigen::Vector3f boxes[3][2] = {
      {{2, 3, 0}, {1.5f, 1, 2}}, {{-4, 2, 0}, {1, 2.5f, 1}}, {{-2, -6, 0}, {2, 1, 1.5f}}};
  for (const auto& box : boxes) {
    const Eigen::Vector3f& o = box[0];
    const Eigen::Vector3f& s = box[1];
    const Eigen::Vector3f x(s.x(), 0, 0), y(0, s.y(), 0), z(0, 0, s.z());
    AddGridPatch(o, x, z, spacing_m, &cloud);
    AddGridPatch(o + y, x, z, spacing_m, &cloud);
    AddGridPatch(o, y, z, spacing_m, &cloud);
    AddGridPatch(o + x, y, z, spacing_m, &cloud);
    AddGridPatch(o + z, x, y, spacing_m, &cloud);
  }
  cloud.sensor_origin = Eigen::Vector3f(0, 0, 1.5f);
  return cloud;
}

// A unit-norm random descriptor row of `dim` values.
inline std::vector<float> RandomDescriptor(int dim, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> d(static_cast<std::size_t>(dim));
  float norm2 = 0.0f;
  for (float& x : d) {
    x = u(rng);
    norm2 += x * x;
  }
  for (float& x : d) x /= std::sqrt(norm2);
  return d;
}

}  // namespace cmap::matching::testing
