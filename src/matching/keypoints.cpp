// PCL translation unit: Harris 3D and ISS 3D keypoint detectors (header-only
// templates in PCL 1.13, hence their own file).
#include "matching/keypoints.h"

#include <pcl/common/centroid.h>
#include <pcl/keypoints/harris_3d.h>
#include <pcl/keypoints/iss_3d.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>

#include "matching/internal/pcl_conversions.h"

namespace cmap::matching {
namespace {

using CloudPtr = pcl::PointCloud<pcl::PointXYZ>::Ptr;
using NormalsPtr = pcl::PointCloud<pcl::Normal>::Ptr;

struct Scored {
  int index;
  float score;
};

std::vector<Scored> Harris(const CloudPtr& cloud, const NormalsPtr& normals,
                           const KeypointOptions& options) {
  pcl::HarrisKeypoint3D<pcl::PointXYZ, pcl::PointXYZI, pcl::Normal> harris(
      pcl::HarrisKeypoint3D<pcl::PointXYZ, pcl::PointXYZI, pcl::Normal>::HARRIS,
      static_cast<float>(options.harris_radius_m), static_cast<float>(options.harris_threshold));
  harris.setInputCloud(cloud);
  harris.setNormals(normals);
  harris.setNonMaxSupression(true);
  harris.setRefine(false);  // keep keypoints on surface points
  harris.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  pcl::PointCloud<pcl::PointXYZI> responses;
  harris.compute(responses);
  const pcl::PointIndicesConstPtr indices = harris.getKeypointsIndices();
  std::vector<Scored> scored;
  for (std::size_t i = 0; i < responses.size() && i < indices->indices.size(); ++i) {
    scored.push_back({indices->indices[i], responses[i].intensity});
  }
  return scored;
}

// ISS exposes no saliency, so rank by the smallest scatter eigenvalue it uses.
float IssSaliency(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                  pcl::search::KdTree<pcl::PointXYZ>& tree, int index, double radius_m) {
  pcl::Indices neighbors;
  std::vector<float> distances2;
  tree.radiusSearch(cloud[index], radius_m, neighbors, distances2);
  Eigen::Matrix3f covariance;
  Eigen::Vector4f centroid;
  if (pcl::computeMeanAndCovarianceMatrix(cloud, neighbors, covariance, centroid) == 0) return 0.0f;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(covariance, Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}

std::vector<Scored> Iss(const CloudPtr& cloud, const NormalsPtr& normals,
                        const KeypointOptions& options) {
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  pcl::ISSKeypoint3D<pcl::PointXYZ, pcl::PointXYZ, pcl::Normal> iss;
  iss.setInputCloud(cloud);
  iss.setNormals(normals);
  iss.setSearchMethod(tree);
  iss.setSalientRadius(options.iss_salient_radius_m);
  iss.setNonMaxRadius(options.iss_non_max_radius_m);
  iss.setThreshold21(options.iss_gamma_21);
  iss.setThreshold32(options.iss_gamma_32);
  iss.setMinNeighbors(options.iss_min_neighbors);
  iss.setNumberOfThreads(1);
  pcl::PointCloud<pcl::PointXYZ> keypoints;
  iss.compute(keypoints);
  std::vector<Scored> scored;
  for (int index : iss.getKeypointsIndices()->indices) {
    scored.push_back({index, IssSaliency(*cloud, *tree, index, options.iss_salient_radius_m)});
  }
  return scored;
}

}  // namespace

StatusOr<std::vector<int>> DetectKeypoints(const SurfaceCloud& surface,
                                           const KeypointOptions& options) {
  if (surface.normals.size() != surface.points.size()) {
    return InvalidArgument("surface has " + std::to_string(surface.normals.size()) +
                           " normals for " + std::to_string(surface.points.size()) + " points");
  }
  std::vector<Scored> scored;
  if (!surface.points.empty()) {
    const CloudPtr cloud = internal::ToPclXyz(surface.points);
    const NormalsPtr normals = internal::ToPclNormals(surface.normals);
    scored = options.detector == KeypointDetector::kHarris3d ? Harris(cloud, normals, options)
                                                             : Iss(cloud, normals, options);
  }
  // Stable order for equal scores keeps the result deterministic.
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& a, const Scored& b) { return a.score > b.score; });
  if (scored.size() > static_cast<std::size_t>(options.max_keypoints)) {
    scored.resize(static_cast<std::size_t>(options.max_keypoints));
  }
  if (scored.size() < static_cast<std::size_t>(options.min_keypoints)) {
    return FailedPrecondition(std::string(KeypointDetectorName(options.detector)) + " found " +
                              std::to_string(scored.size()) + " keypoints, fewer than " +
                              std::to_string(options.min_keypoints));
  }
  std::vector<int> indices(scored.size());
  std::transform(scored.begin(), scored.end(), indices.begin(),
                 [](const Scored& s) { return s.index; });
  return indices;
}

}  // namespace cmap::matching
