// PCL translation unit: voxel grid and normal estimation.
#include "matching/preprocess.h"

#include <pcl/common/centroid.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "matching/internal/pcl_conversions.h"

namespace cmap::matching {
namespace {

PointCloud RangeFiltered(const PointCloud& cloud, const PreprocessOptions& options) {
  PointCloud kept;
  kept.sensor_origin = cloud.sensor_origin;
  const float min2 = static_cast<float>(options.min_range_m * options.min_range_m);
  const float max2 = static_cast<float>(options.max_range_m * options.max_range_m);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) continue;
    const float range2 = (p - cloud.sensor_origin).squaredNorm();
    if (range2 < min2 || range2 > max2) continue;
    kept.points.push_back(p);
    if (cloud.has_color()) kept.colors.push_back(cloud.colors[i]);
  }
  return kept;
}

// PCL's VoxelGrid indexes voxels with int32 and returns its input unchanged
// (after a console warning) when they would overflow; detect that up front.
Status CheckVoxelIndexFits(const std::vector<Eigen::Vector3f>& points, double voxel_size_m) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Array3d cells = ((hi - lo).cast<double>().array() / voxel_size_m).floor() + 1.0;
  if (cells.prod() > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    return InvalidArgument("voxel_size_m " + std::to_string(voxel_size_m) +
                           " is too small for a cloud this large; crop it (max_range_m)");
  }
  return Status::Ok();
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr VoxelDownsample(
    const typename pcl::PointCloud<PointT>::Ptr& in, double voxel_size_m) {
  pcl::VoxelGrid<PointT> grid;
  const float leaf = static_cast<float>(voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(in);
  auto out = pcl::make_shared<pcl::PointCloud<PointT>>();
  grid.filter(*out);
  return out;
}

// The PCA normal of a neighbourhood, unless the neighbourhood is a line (one
// lidar ring seen from afar): its normal would be any direction across it.
bool PlaneNormal(const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::Indices& neighbors,
                 const PreprocessOptions& options, Eigen::Vector3f* normal) {
  Eigen::Matrix3f covariance;
  Eigen::Vector4f centroid;
  if (pcl::computeMeanAndCovarianceMatrix(cloud, neighbors, covariance, centroid) < 3) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(covariance);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Vector3f lambda = eig.eigenvalues();  // ascending
  if (!(lambda(2) > 0.0f) || lambda(1) < options.min_normal_planarity * lambda(2)) return false;
  *normal = eig.eigenvectors().col(0);
  return normal->allFinite();
}

Status CheckEnoughPoints(std::size_t count, const PreprocessOptions& options, const char* what) {
  if (count >= static_cast<std::size_t>(options.min_points)) return Status::Ok();
  return FailedPrecondition(std::to_string(count) + " " + what + ", fewer than min_points " +
                            std::to_string(options.min_points));
}

}  // namespace

StatusOr<PointCloud> FilterAndDownsample(const PointCloud& cloud,
                                         const PreprocessOptions& options) {
  if (cloud.has_color() && cloud.colors.size() != cloud.points.size()) {
    return InvalidArgument("cloud has " + std::to_string(cloud.colors.size()) + " colours for " +
                           std::to_string(cloud.points.size()) + " points");
  }
  const PointCloud kept = RangeFiltered(cloud, options);
  CMAP_RETURN_IF_ERROR(CheckEnoughPoints(kept.size(), options, "finite points in range"));
  CMAP_RETURN_IF_ERROR(CheckVoxelIndexFits(kept.points, options.voxel_size_m));

  PointCloud out;
  out.sensor_origin = cloud.sensor_origin;
  if (kept.has_color()) {
    const auto grid = VoxelDownsample<pcl::PointXYZRGB>(
        internal::ToPclXyzRgb(kept.points, kept.colors), options.voxel_size_m);
    for (const pcl::PointXYZRGB& p : *grid) {
      out.points.push_back(p.getVector3fMap());
      out.colors.push_back({p.r, p.g, p.b});
    }
  } else {
    const auto grid =
        VoxelDownsample<pcl::PointXYZ>(internal::ToPclXyz(kept.points), options.voxel_size_m);
    for (const pcl::PointXYZ& p : *grid) out.points.push_back(p.getVector3fMap());
  }
  CMAP_RETURN_IF_ERROR(CheckEnoughPoints(out.size(), options, "voxels"));
  return out;
}

StatusOr<SurfaceCloud> EstimateNormals(const PointCloud& cloud, const PreprocessOptions& options) {
  if (cloud.has_color() && cloud.colors.size() != cloud.points.size()) {
    return InvalidArgument("cloud colours do not match its points");
  }
  CMAP_RETURN_IF_ERROR(CheckEnoughPoints(cloud.size(), options, "points"));
  const auto pcl_cloud = internal::ToPclXyz(cloud.points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(pcl_cloud);

  SurfaceCloud surface;
  const Eigen::Vector3f& origin = cloud.sensor_origin;
  pcl::Indices neighbors;
  std::vector<float> distances2;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int found =
        tree.radiusSearch((*pcl_cloud)[i], options.normal_radius_m, neighbors, distances2);
    if (found < options.min_normal_neighbors) continue;
    Eigen::Vector3f normal;
    if (!PlaneNormal(*pcl_cloud, neighbors, options, &normal)) continue;
    if (normal.dot(origin - cloud.points[i]) < 0.0f) normal = -normal;
    surface.points.push_back(cloud.points[i]);
    surface.normals.push_back(normal.normalized());
    if (cloud.has_color()) surface.colors.push_back(cloud.colors[i]);
  }
  CMAP_RETURN_IF_ERROR(CheckEnoughPoints(surface.size(), options, "points with a normal"));
  return surface;
}

}  // namespace cmap::matching
