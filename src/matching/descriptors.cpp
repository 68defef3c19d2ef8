// PCL translation unit: FPFH and colour SHOT estimation.
#include "matching/descriptors.h"

#include <pcl/console/print.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/shot.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <mutex>

#include "matching/internal/pcl_conversions.h"

namespace cmap::matching {
namespace {

// Appends one descriptor row unless it is unusable; returns whether it did.
bool AppendUnitRow(const float* values, int dim, std::vector<float>* rows) {
  double norm2 = 0.0;
  for (int i = 0; i < dim; ++i) {
    if (!std::isfinite(values[i])) return false;
    norm2 += static_cast<double>(values[i]) * values[i];
  }
  if (norm2 <= 1e-12) return false;
  const float scale = static_cast<float>(1.0 / std::sqrt(norm2));
  for (int i = 0; i < dim; ++i) rows->push_back(values[i] * scale);
  return true;
}

template <typename Signature>
FeatureSet Collect(const pcl::PointCloud<Signature>& signatures, const SurfaceCloud& surface,
                   const std::vector<int>& keypoint_indices, DescriptorKind kind,
                   const float* (*values)(const Signature&)) {
  FeatureSet features;
  features.kind = kind;
  const int dim = DescriptorDimension(kind);
  for (std::size_t i = 0; i < signatures.size(); ++i) {
    if (AppendUnitRow(values(signatures[i]), dim, &features.descriptors)) {
      features.keypoints.push_back(surface.points[static_cast<std::size_t>(keypoint_indices[i])]);
    }
  }
  return features;
}

FeatureSet Fpfh(const SurfaceCloud& surface, const std::vector<int>& keypoint_indices,
                const DescriptorOptions& options) {
  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(internal::ToPclXyz(surface.points));
  fpfh.setInputNormals(internal::ToPclNormals(surface.normals));
  fpfh.setIndices(pcl::make_shared<pcl::Indices>(keypoint_indices.begin(), keypoint_indices.end()));
  fpfh.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  fpfh.setRadiusSearch(options.fpfh_radius_m);
  pcl::PointCloud<pcl::FPFHSignature33> signatures;
  fpfh.compute(signatures);
  return Collect<pcl::FPFHSignature33>(
      signatures, surface, keypoint_indices, DescriptorKind::kFpfh33,
      [](const pcl::FPFHSignature33& s) -> const float* { return s.histogram; });
}

FeatureSet ShotColor(const SurfaceCloud& surface, const std::vector<int>& keypoint_indices,
                     const DescriptorOptions& options) {
  pcl::SHOTColorEstimation<pcl::PointXYZRGB, pcl::Normal, pcl::SHOT1344> shot;
  shot.setInputCloud(internal::ToPclXyzRgb(surface.points, surface.colors));
  shot.setInputNormals(internal::ToPclNormals(surface.normals));
  shot.setIndices(pcl::make_shared<pcl::Indices>(keypoint_indices.begin(), keypoint_indices.end()));
  shot.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>());
  shot.setRadiusSearch(options.shot_radius_m);
  pcl::PointCloud<pcl::SHOT1344> signatures;
  {
    // SHOT logs an error for every keypoint whose local reference frame is
    // degenerate (on flat regolith, thousands per run, drowning the peers'
    // logs) and gives it NaN values, which Collect drops. PCL's verbosity is
    // process-wide, hence the lock: concurrent callers must not restore it
    // out of order.
    static std::mutex console_mutex;
    std::lock_guard lock(console_mutex);
    const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    shot.compute(signatures);
    pcl::console::setVerbosityLevel(level);
  }
  return Collect<pcl::SHOT1344>(
      signatures, surface, keypoint_indices, DescriptorKind::kShotColor1344,
      [](const pcl::SHOT1344& s) -> const float* { return s.descriptor; });
}

}  // namespace

StatusOr<FeatureSet> ComputeDescriptors(const SurfaceCloud& surface,
                                        const std::vector<int>& keypoint_indices,
                                        const DescriptorOptions& options) {
  if (surface.normals.size() != surface.points.size() ||
      (surface.has_color() && surface.colors.size() != surface.points.size())) {
    return InvalidArgument("surface normals or colours do not match its points");
  }
  for (int index : keypoint_indices) {
    if (index < 0 || static_cast<std::size_t>(index) >= surface.size()) {
      return InvalidArgument("keypoint index " + std::to_string(index) + " outside a surface of " +
                             std::to_string(surface.size()) + " points");
    }
  }
  if (keypoint_indices.empty()) {
    FeatureSet empty;
    empty.kind = surface.has_color() ? DescriptorKind::kShotColor1344 : DescriptorKind::kFpfh33;
    return empty;
  }
  return surface.has_color() ? ShotColor(surface, keypoint_indices, options)
                             : Fpfh(surface, keypoint_indices, options);
}

}  // namespace cmap::matching
