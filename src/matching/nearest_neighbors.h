// NearestNeighborIndex: exact nearest-neighbour queries over a fixed set of
// 3D points (a k-d tree; PCL's KdTreeFLANN behind a pimpl so that callers,
// such as ICP, stay free of PCL headers).
//
// Immutable after construction; concurrent queries are safe.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace cmap::matching {

class NearestNeighborIndex {
 public:
  // Copies `points` (metres, any frame; queries use the same frame).
  explicit NearestNeighborIndex(const std::vector<Eigen::Vector3f>& points);
  ~NearestNeighborIndex();
  NearestNeighborIndex(NearestNeighborIndex&&) noexcept;
  NearestNeighborIndex& operator=(NearestNeighborIndex&&) noexcept;

  // The index of the point nearest to `query` if it lies within
  // max_distance_m, else -1. *distance2 receives its squared distance.
  int Nearest(const Eigen::Vector3f& query, float max_distance_m, float* distance2) const;
  int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmap::matching
