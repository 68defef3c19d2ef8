// Options of the submap-matching pipeline: one struct per stage, every default
// in this file and nowhere else, units in the field names.
//
// The defaults suit a rover's spinning lidar (tens of metres of range, scans
// of 30k-100k points) and follow the seed paper's choices: Harris 3D
// keypoints, FPFH / colour SHOT descriptors, mutual best matches, a robust
// SVD first guess refined by ICP. configs/matching/default.yaml holds the same
// values (a test keeps the two equal). For clouds of another scale, such as a
// tabletop object, ScaleLengths() rescales every length together.
//
// IsValid(why) returns false and writes a message naming the field when a
// value is out of range; it never aborts. `why` may be null.
#pragma once

#include <cstdint>
#include <string>

namespace cmap::matching {

// Step 1: filter NaN and range, voxel-downsample, estimate normals.
struct PreprocessOptions {
  double min_range_m = 0.5;   // drops returns from the robot's own body
  double max_range_m = 80.0;  // far returns are too sparse for normals
  double voxel_size_m = 0.5;  // voxel-grid leaf (centroid per voxel)
  double normal_radius_m = 1.0;
  int min_normal_neighbors = 5;  // fewer neighbours: no reliable normal, point dropped
  // A neighbourhood whose middle scatter eigenvalue is below this fraction of
  // the largest is a line (one lidar ring far away), not a surface: dropped.
  double min_normal_planarity = 0.05;
  int min_points = 30;  // fewer surface points: the scan is rejected

  bool IsValid(std::string* why) const;
};

enum class KeypointDetector { kHarris3d, kIss3d };
const char* KeypointDetectorName(KeypointDetector detector);

// Step 2: keypoints on the surface cloud.
struct KeypointOptions {
  KeypointDetector detector = KeypointDetector::kHarris3d;
  double harris_radius_m = 0.75;  // normal-covariance and non-maximum-suppression radius
  // For unit normals PCL's Harris response is the determinant of the normals'
  // covariance: 0 on planes and edges, up to 1/27 where three orientations
  // meet. 0 keeps every local maximum, strongest first up to max_keypoints: on
  // smooth lunar terrain true corners are rare and weak maxima are what there
  // is (a simulated 16-beam submap matches 8 times in 10 with 0, never with 1e-5).
  double harris_threshold = 0.0;
  double iss_salient_radius_m = 1.5;
  double iss_non_max_radius_m = 1.0;
  double iss_gamma_21 = 0.975;  // ISS eigenvalue-ratio bounds (Zhong 2009)
  double iss_gamma_32 = 0.975;
  int iss_min_neighbors = 5;
  int max_keypoints = 800;  // the strongest responses are kept
  int min_keypoints = 3;    // fewer: the scan cannot be matched

  bool IsValid(std::string* why) const;
};

// Step 3: descriptors at the keypoints (FPFH for XYZ, colour SHOT for XYZRGB).
struct DescriptorOptions {
  double fpfh_radius_m = 2.5;
  double shot_radius_m = 2.5;

  bool IsValid(std::string* why) const;
};

// Step 4: the landmark store in ENU.
struct LandmarkStoreOptions {
  // A new landmark is skipped when an existing one of the same descriptor
  // kind lies within dedup_radius_m and its unit-norm descriptor is within
  // dedup_max_descriptor_distance (bounded growth on revisits).
  double dedup_radius_m = 0.5;
  double dedup_max_descriptor_distance = 0.15;
  double index_cell_size_m = 10.0;  // voxel-hash cell of the spatial index

  bool IsValid(std::string* why) const;
};

// Step 5a: descriptor correspondences within the search window.
struct CorrespondenceOptions {
  double window_radius_m = 80.0;         // around the scan's estimated position
  // Guided matching: when > 0, a keypoint may pair only with landmarks within
  // this distance of where the pose guess puts it (the guess's uncertainty:
  // odometry drift for loop closures, the team estimate's error for other
  // robots' keyframes). On terrain whose descriptors are barely distinctive,
  // the nearest descriptor among a few neighbours is far likelier right than
  // among a whole window. 0: no prior, every landmark in the window competes.
  double prior_radius_m = 0.0;
  bool mutual_check = true;              // keep a pair only if each is the other's best
  double max_descriptor_distance = 0.6;  // unit-norm descriptors, in [0, 2]
  int min_correspondences = 3;

  bool IsValid(std::string* why) const;
};

// Step 5b: the robust SVD first guess (RANSAC over triplets).
struct RansacOptions {
  int max_iterations = 20000;
  double inlier_threshold_m = 0.6;
  // A sampled triplet is rejected before any SVD unless each of its three
  // edge lengths agrees between scan and map within this fraction.
  double edge_length_tolerance = 0.1;
  double confidence = 0.9999;  // adaptive stop once an all-inlier sample is this likely
  int min_inliers = 5;

  bool IsValid(std::string* why) const;
};

// Step 5c: point-to-plane ICP refinement.
struct IcpOptions {
  double source_voxel_size_m = 0.5;              // the scan is thinned further for ICP
  double max_correspondence_distance_m = 2.0;    // first iterations
  double final_correspondence_distance_m = 0.3;  // reached by halving after convergence
  // Cauchy weights w = 1 / (1 + (r / c)^2) on the point-to-plane residual r
  // keep the parts of the scan that the target does not see from pulling.
  double cauchy_scale_m = 0.1;
  int max_iterations = 50;
  double convergence_translation_m = 1e-3;
  double convergence_rotation_rad = 1e-4;

  bool IsValid(std::string* why) const;
};

// Step 6: acceptance gates and the information matrix.
struct ConstraintOptions {
  int min_icp_inliers = 100;
  double min_overlap = 0.3;          // fraction of ICP source points with a correspondence
  double max_fitness_rmse_m = 0.15;  // RMS point-to-plane residual of the inliers
  // sigma = max(fitness_rmse, min_sigma_m); information = J^T J / sigma^2 * information_scale.
  double min_sigma_m = 0.01;
  double information_scale = 1.0;
  // Rejects geometrically degenerate matches (a plane, a corridor):
  // smallest / largest eigenvalue of J^T J.
  double min_eigenvalue_ratio = 1e-6;
  // Gates of a keypoints-only match (the keyframe came as a summary, no
  // cloud to run ICP against): RANSAC inliers and their RMS distance.
  int min_keypoint_inliers = 8;
  double max_keypoint_rmse_m = 0.3;

  bool IsValid(std::string* why) const;
};

struct MatchingOptions {
  PreprocessOptions preprocess;
  KeypointOptions keypoints;
  DescriptorOptions descriptors;
  LandmarkStoreOptions landmarks;
  CorrespondenceOptions correspondences;
  RansacOptions ransac;
  IcpOptions icp;
  ConstraintOptions constraint;
  std::uint64_t random_seed = 42;  // seeds RANSAC, with each match's sizes

  // Every stage valid, plus the cross-stage relations (radii not below the
  // voxel size).
  bool IsValid(std::string* why) const;
};

// The options with every length (fields ending in _m) multiplied by `factor`;
// dimensionless values and counts are unchanged. `factor` must be > 0.
MatchingOptions ScaleLengths(const MatchingOptions& options, double factor);

}  // namespace cmap::matching
