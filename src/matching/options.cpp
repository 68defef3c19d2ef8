#include "matching/options.h"

#include <cmath>
#include <sstream>

namespace cmap::matching {
namespace {

// Collects the first violated condition into `why`; later checks are skipped.
class Validator {
 public:
  Validator(const char* section, std::string* why) : section_(section), why_(why) {}

  Validator& Positive(const char* field, double value) {
    return Require(std::isfinite(value) && value > 0.0, field, value, "must be > 0");
  }
  Validator& NonNegative(const char* field, double value) {
    return Require(std::isfinite(value) && value >= 0.0, field, value, "must be >= 0");
  }
  Validator& InRange(const char* field, double value, double lo, double hi) {
    std::ostringstream rule;
    rule << "must be in [" << lo << ", " << hi << "]";
    return Require(std::isfinite(value) && value >= lo && value <= hi, field, value,
                   rule.str().c_str());
  }
  Validator& AtLeast(const char* field, double value, double lo) {
    std::ostringstream rule;
    rule << "must be >= " << lo;
    return Require(std::isfinite(value) && value >= lo, field, value, rule.str().c_str());
  }
  Validator& Relation(bool ok, const std::string& message) {
    if (ok_ && !ok) Fail(message);
    return *this;
  }
  bool ok() const { return ok_; }

 private:
  Validator& Require(bool ok, const char* field, double value, const char* rule) {
    if (ok_ && !ok) {
      std::ostringstream message;
      message << section_ << "." << field << " " << rule << ", got " << value;
      Fail(message.str());
    }
    return *this;
  }
  void Fail(const std::string& message) {
    ok_ = false;
    if (why_ != nullptr) *why_ = message;
  }

  const char* section_;
  std::string* why_;
  bool ok_ = true;
};

}  // namespace

const char* KeypointDetectorName(KeypointDetector detector) {
  switch (detector) {
    case KeypointDetector::kHarris3d:
      return "harris3d";
    case KeypointDetector::kIss3d:
      return "iss3d";
  }
  return "unknown";
}

bool PreprocessOptions::IsValid(std::string* why) const {
  return Validator("preprocess", why)
      .NonNegative("min_range_m", min_range_m)
      .Positive("max_range_m", max_range_m)
      .Relation(max_range_m > min_range_m, "preprocess.max_range_m must exceed min_range_m")
      .Positive("voxel_size_m", voxel_size_m)
      .Positive("normal_radius_m", normal_radius_m)
      .AtLeast("min_normal_neighbors", min_normal_neighbors, 3)
      .InRange("min_normal_planarity", min_normal_planarity, 0.0, 1.0)
      .AtLeast("min_points", min_points, 3)
      .ok();
}

bool KeypointOptions::IsValid(std::string* why) const {
  return Validator("keypoints", why)
      .Positive("harris_radius_m", harris_radius_m)
      .NonNegative("harris_threshold", harris_threshold)
      .Positive("iss_salient_radius_m", iss_salient_radius_m)
      .Positive("iss_non_max_radius_m", iss_non_max_radius_m)
      .InRange("iss_gamma_21", iss_gamma_21, 0.0, 1.0)
      .InRange("iss_gamma_32", iss_gamma_32, 0.0, 1.0)
      .AtLeast("iss_min_neighbors", iss_min_neighbors, 3)
      .AtLeast("min_keypoints", min_keypoints, 3)
      .Relation(max_keypoints >= min_keypoints,
                "keypoints.max_keypoints must be >= keypoints.min_keypoints")
      .ok();
}

bool DescriptorOptions::IsValid(std::string* why) const {
  return Validator("descriptors", why)
      .Positive("fpfh_radius_m", fpfh_radius_m)
      .Positive("shot_radius_m", shot_radius_m)
      .ok();
}

bool LandmarkStoreOptions::IsValid(std::string* why) const {
  return Validator("landmarks", why)
      .NonNegative("dedup_radius_m", dedup_radius_m)
      .InRange("dedup_max_descriptor_distance", dedup_max_descriptor_distance, 0.0, 2.0)
      .Positive("index_cell_size_m", index_cell_size_m)
      .ok();
}

bool CorrespondenceOptions::IsValid(std::string* why) const {
  return Validator("correspondences", why)
      .Positive("window_radius_m", window_radius_m)
      .NonNegative("prior_radius_m", prior_radius_m)
      .InRange("max_descriptor_distance", max_descriptor_distance, 0.0, 2.0)
      .AtLeast("min_correspondences", min_correspondences, 3)
      .ok();
}

bool RansacOptions::IsValid(std::string* why) const {
  return Validator("ransac", why)
      .AtLeast("max_iterations", max_iterations, 1)
      .Positive("inlier_threshold_m", inlier_threshold_m)
      .InRange("edge_length_tolerance", edge_length_tolerance, 0.0, 1.0)
      .InRange("confidence", confidence, 0.0, 1.0)
      .AtLeast("min_inliers", min_inliers, 3)
      .ok();
}

bool IcpOptions::IsValid(std::string* why) const {
  return Validator("icp", why)
      .Positive("source_voxel_size_m", source_voxel_size_m)
      .Positive("max_correspondence_distance_m", max_correspondence_distance_m)
      .Positive("final_correspondence_distance_m", final_correspondence_distance_m)
      .Relation(final_correspondence_distance_m <= max_correspondence_distance_m,
                "icp.final_correspondence_distance_m must be <= "
                "icp.max_correspondence_distance_m")
      .Positive("cauchy_scale_m", cauchy_scale_m)
      .AtLeast("max_iterations", max_iterations, 1)
      .Positive("convergence_translation_m", convergence_translation_m)
      .Positive("convergence_rotation_rad", convergence_rotation_rad)
      .ok();
}

bool ConstraintOptions::IsValid(std::string* why) const {
  return Validator("constraint", why)
      .AtLeast("min_icp_inliers", min_icp_inliers, 6)
      .InRange("min_overlap", min_overlap, 0.0, 1.0)
      .Positive("max_fitness_rmse_m", max_fitness_rmse_m)
      .Positive("min_sigma_m", min_sigma_m)
      .Positive("information_scale", information_scale)
      .InRange("min_eigenvalue_ratio", min_eigenvalue_ratio, 0.0, 1.0)
      .AtLeast("min_keypoint_inliers", min_keypoint_inliers, 3)
      .Positive("max_keypoint_rmse_m", max_keypoint_rmse_m)
      .ok();
}

bool MatchingOptions::IsValid(std::string* why) const {
  if (!preprocess.IsValid(why) || !keypoints.IsValid(why) || !descriptors.IsValid(why) ||
      !landmarks.IsValid(why) || !correspondences.IsValid(why) || !ransac.IsValid(why) ||
      !icp.IsValid(why) || !constraint.IsValid(why)) {
    return false;
  }
  // A radius below the voxel size finds no neighbours after downsampling.
  const double voxel = preprocess.voxel_size_m;
  return Validator("matching", why)
      .Relation(preprocess.normal_radius_m >= voxel,
                "preprocess.normal_radius_m must be >= preprocess.voxel_size_m")
      .Relation(keypoints.harris_radius_m >= voxel,
                "keypoints.harris_radius_m must be >= preprocess.voxel_size_m")
      .Relation(descriptors.fpfh_radius_m >= voxel && descriptors.shot_radius_m >= voxel,
                "descriptor radii must be >= preprocess.voxel_size_m")
      .Relation(icp.source_voxel_size_m >= voxel,
                "icp.source_voxel_size_m must be >= preprocess.voxel_size_m")
      .ok();
}

MatchingOptions ScaleLengths(const MatchingOptions& options, double factor) {
  MatchingOptions s = options;
  s.preprocess.min_range_m *= factor;
  s.preprocess.max_range_m *= factor;
  s.preprocess.voxel_size_m *= factor;
  s.preprocess.normal_radius_m *= factor;
  s.keypoints.harris_radius_m *= factor;
  s.keypoints.iss_salient_radius_m *= factor;
  s.keypoints.iss_non_max_radius_m *= factor;
  s.descriptors.fpfh_radius_m *= factor;
  s.descriptors.shot_radius_m *= factor;
  s.landmarks.dedup_radius_m *= factor;
  s.landmarks.index_cell_size_m *= factor;
  s.correspondences.window_radius_m *= factor;
  s.correspondences.prior_radius_m *= factor;
  s.ransac.inlier_threshold_m *= factor;
  s.icp.source_voxel_size_m *= factor;
  s.icp.max_correspondence_distance_m *= factor;
  s.icp.final_correspondence_distance_m *= factor;
  s.icp.cauchy_scale_m *= factor;
  s.icp.convergence_translation_m *= factor;
  s.constraint.max_fitness_rmse_m *= factor;
  s.constraint.min_sigma_m *= factor;
  s.constraint.max_keypoint_rmse_m *= factor;
  return s;
}

}  // namespace cmap::matching
