#include "simulation/solids.h"

#include <cmath>

namespace cmap::sim {
namespace {

// Ray vs unit sphere after scaling the ellipsoid to it; t is unchanged by the affine map.
bool IntersectEllipsoid(const Solid& s, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                        float t_min, float t_max, float* t, Eigen::Vector3f* normal) {
  const Eigen::Vector3f inv_axes = s.half_extent_m.cwiseInverse();
  const Eigen::Vector3f os = o.cwiseProduct(inv_axes), ds = d.cwiseProduct(inv_axes);
  const float a = ds.squaredNorm(), b = os.dot(ds), c = os.squaredNorm() - 1.0f;
  if (c < 0.0f) return false;  // origin inside
  const float disc = b * b - a * c;
  if (disc < 0.0f) return false;
  const float hit = (-b - std::sqrt(disc)) / a;
  if (hit < t_min || hit > t_max) return false;
  *t = hit;
  // The gradient of x^T diag(1/a^2) x, i.e. the local normal before rotating back.
  *normal = (os + hit * ds).cwiseProduct(inv_axes);
  return true;
}

// Slab test in the box frame.
bool IntersectBox(const Solid& s, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                  float t_max, float* t, Eigen::Vector3f* normal) {
  float t_near = -INFINITY, t_far = INFINITY;
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    const float h = s.half_extent_m[k];
    if (std::abs(d[k]) < 1e-12f) {
      if (o[k] < -h || o[k] > h) return false;
      continue;
    }
    float t0 = (-h - o[k]) / d[k], t1 = (h - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      axis = k;
    }
    t_far = std::min(t_far, t1);
  }
  if (axis < 0 || t_near > t_far || t_near < 0.0f) return false;  // parallel inside, miss, inside
  if (t_near < t_min || t_near > t_max) return false;
  *t = t_near;
  *normal = Eigen::Vector3f::Zero();
  (*normal)[axis] = d[axis] > 0.0f ? -1.0f : 1.0f;
  return true;
}

}  // namespace

Eigen::AlignedBox3f Solid::Bounds() const {
  // Extent along each world axis: for a box sum of |R| * h; for an ellipsoid the norm of the
  // rows of R * diag(h) (the exact support function).
  Eigen::Vector3f extent;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3f row = R_world_solid.row(k).transpose().cwiseProduct(half_extent_m);
    extent[k] = shape == SolidShape::kBox ? row.cwiseAbs().sum() : row.norm();
  }
  return {center_m - extent, center_m + extent};
}

bool Solid::Intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t_min,
                      float t_max, float* t, Eigen::Vector3f* normal) const {
  const Eigen::Vector3f o = R_world_solid.transpose() * (origin - center_m);
  const Eigen::Vector3f d = R_world_solid.transpose() * dir;
  Eigen::Vector3f n_local;
  const bool hit = shape == SolidShape::kBox
                       ? IntersectBox(*this, o, d, t_min, t_max, t, &n_local)
                       : IntersectEllipsoid(*this, o, d, t_min, t_max, t, &n_local);
  if (hit) *normal = (R_world_solid * n_local).normalized();
  return hit;
}

bool Solid::Contains(const Eigen::Vector3f& point) const {
  const Eigen::Vector3f p = R_world_solid.transpose() * (point - center_m);
  if (shape == SolidShape::kBox) return (p.cwiseAbs() - half_extent_m).maxCoeff() <= 0.0f;
  return p.cwiseQuotient(half_extent_m).squaredNorm() <= 1.0f;
}

}  // namespace cmap::sim
