// Step 5c of the pipeline: point-to-plane ICP refinement (Chen and Medioni
// 1992), Gauss-Newton on SE(3).
//
// Written here rather than taken from pcl::IterativeClosestPointWithNormals
// because step 6 needs the Gauss-Newton Hessian J^T J at the solution, which
// PCL does not expose, and because a failure must come back as a value with
// its counts (PCL's align() returns void).
//
// Residual of source point p paired with target point q, normal n:
//   r = n . (T * p - q),  T <- T * ExpSE3(delta),  delta = [rho; phi]
// so J = n^T [R, -R [p]x]: the Hessian is in the [translation; rotation]
// tangent of pose3.h, perturbed on the right (in the source frame).
// Correspondences are nearest neighbours within a distance that starts at
// max_correspondence_distance_m and is halved at each convergence down to
// final_correspondence_distance_m; residuals carry Cauchy weights
// (iteratively reweighted least squares).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "geometry/pose3.h"
#include "matching/nearest_neighbors.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::matching {

// A target surface (points with unit normals) with its nearest-neighbour
// index, built once per keyframe and shared read-only between matches.
class IcpTarget {
 public:
  explicit IcpTarget(SurfaceCloud surface);
  const SurfaceCloud& surface() const { return surface_; }
  const NearestNeighborIndex& index() const { return index_; }

 private:
  SurfaceCloud surface_;
  NearestNeighborIndex index_;
};

enum class IcpTermination {
  kConverged,              // the update fell below both convergence thresholds
  kMaxIterations,          // budget spent; the pose is the last iterate
  kTooFewCorrespondences,  // fewer than 6 pairs: the update is not determined
  kInvalidInput,           // empty source or target, or a non-finite pose
};
const char* IcpTerminationName(IcpTermination termination);

struct IcpResult {
  IcpTermination termination = IcpTermination::kInvalidInput;
  Pose3 T_target_source;
  int iterations = 0;
  int num_source_points = 0;
  int num_inliers = 0;                  // pairs within final_correspondence_distance_m
  double overlap = 0.0;                 // num_inliers / num_source_points
  double fitness_rmse_m = 0.0;          // RMS point-to-plane residual of the inliers
  Matrix6d hessian = Matrix6d::Zero();  // sum J^T J over the inliers, unit weights
};

// One point per occupied voxel of edge voxel_size_m (the first in input
// order, so points stay on the measured surface): ICP's cost then follows
// the covered volume, not the sensor's density. voxel_size_m must be > 0.
std::vector<Eigen::Vector3f> ThinToVoxels(const std::vector<Eigen::Vector3f>& points,
                                          double voxel_size_m);

// Aligns source_points (metres, source frame) to `target` from T_init
// (T_target_source). Never throws or aborts; see IcpTermination.
IcpResult AlignPointToPlane(const std::vector<Eigen::Vector3f>& source_points,
                            const IcpTarget& target, const Pose3& T_init,
                            const IcpOptions& options);

}  // namespace cmap::matching
