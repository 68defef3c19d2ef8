// Solids: the rocks and the reference box of the simulated world, as exact analytic shapes.
//
// A Solid is an ellipsoid (rocks) or an oriented box (the reference box) in the world frame
// (metres, z up). Ray intersection is exact; rays are in the world frame with unit direction,
// so the returned `t` is the range in metres. Pure value types, thread-safe to read.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cmap::sim {

enum class SolidShape { kEllipsoid, kBox };

struct Solid {
  SolidShape shape = SolidShape::kEllipsoid;
  Eigen::Vector3f center_m = Eigen::Vector3f::Zero();
  Eigen::Matrix3f R_world_solid = Eigen::Matrix3f::Identity();
  Eigen::Vector3f half_extent_m = Eigen::Vector3f::Ones();  // ellipsoid semi-axes / box half sizes
  float albedo = 0.3f;                                      // diffuse reflectance in [0, 1]

  // Axis-aligned bounds in the world frame.
  Eigen::AlignedBox3f Bounds() const;
  // Nearest intersection with t in [t_min, t_max] of the ray origin + t * dir (|dir| = 1);
  // fills t and the outward unit normal (world frame). False when the ray misses or the
  // origin is inside the solid (sensors never sit inside rocks).
  bool Intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_min,
                 float t_max, float* t, Eigen::Vector3f* normal) const;
  // True when the world point lies inside or on the solid.
  bool Contains(const Eigen::Vector3f& point) const;
};

}  // namespace cmap::sim
