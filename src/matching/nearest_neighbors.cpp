// PCL translation unit (k-d tree only), compiled with PCL_NO_PRECOMPILE: see
// src/matching/CMakeLists.txt for why this copy of KdTreeFLANN exists.
#include "matching/nearest_neighbors.h"

#include <pcl/kdtree/kdtree_flann.h>

#include "matching/internal/pcl_conversions.h"

// Every member, so that radius searches elsewhere (normals, Harris, FPFH) use
// this single-threaded instantiation too.
template class pcl::KdTreeFLANN<pcl::PointXYZ>;

namespace cmap::matching {

struct NearestNeighborIndex::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  int size = 0;
};

NearestNeighborIndex::NearestNeighborIndex(const std::vector<Eigen::Vector3f>& points)
    : impl_(std::make_unique<Impl>()) {
  impl_->size = static_cast<int>(points.size());
  // FLANN rejects an empty cloud; an empty index simply finds nothing.
  if (!points.empty()) impl_->tree.setInputCloud(internal::ToPclXyz(points));
}

NearestNeighborIndex::~NearestNeighborIndex() = default;
NearestNeighborIndex::NearestNeighborIndex(NearestNeighborIndex&&) noexcept = default;
NearestNeighborIndex& NearestNeighborIndex::operator=(NearestNeighborIndex&&) noexcept = default;

int NearestNeighborIndex::Nearest(const Eigen::Vector3f& query, float max_distance_m,
                                  float* distance2) const {
  if (impl_->size == 0 || !query.allFinite()) return -1;
  pcl::PointXYZ point;
  point.getVector3fMap() = query;
  pcl::Indices index(1);
  std::vector<float> d2(1);
  if (impl_->tree.nearestKSearch(point, 1, index, d2) != 1) return -1;
  if (d2[0] > max_distance_m * max_distance_m) return -1;
  *distance2 = d2[0];
  return index[0];
}

int NearestNeighborIndex::size() const { return impl_->size; }

}  // namespace cmap::matching
