#include "matching/icp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "geometry/so3.h"

namespace cmap::matching {
namespace {

constexpr int kMinPairs = 6;

// The Gauss-Newton system of one iteration at pose T.
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  int pairs = 0;
  double sum_r2 = 0.0;
};

// cauchy_scale_m <= 0: unit weights (the Hessian reported for step 6).
NormalEquations Linearise(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                          const Pose3& T, double max_distance_m, double cauchy_scale_m) {
  NormalEquations eq;
  const Eigen::Matrix3d R = T.R();
  const float max_distance = static_cast<float>(max_distance_m);
  for (const Eigen::Vector3f& p_f : source) {
    const Eigen::Vector3d p = p_f.cast<double>();
    const Eigen::Vector3d p_target = R * p + T.translation;
    float d2 = 0.0f;
    const int j = target.index().Nearest(p_target.cast<float>(), max_distance, &d2);
    if (j < 0) continue;
    const Eigen::Vector3d q = target.surface().points[static_cast<std::size_t>(j)].cast<double>();
    const Eigen::Vector3d n = target.surface().normals[static_cast<std::size_t>(j)].cast<double>();
    const double r = n.dot(p_target - q);
    Eigen::Matrix<double, 1, 6> J;
    J.head<3>() = n.transpose() * R;
    J.tail<3>() = -n.transpose() * R * Hat(p);
    const double w =
        cauchy_scale_m > 0.0 ? 1.0 / (1.0 + (r / cauchy_scale_m) * (r / cauchy_scale_m)) : 1.0;
    eq.H += w * J.transpose() * J;
    eq.g += w * J.transpose() * r;
    eq.sum_r2 += r * r;
    ++eq.pairs;
  }
  return eq;
}

bool ValidInput(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                const Pose3& T_init) {
  return !source.empty() && target.surface().size() > 0 && T_init.IsValid(1e-3);
}

void Finish(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
            const IcpOptions& options, IcpResult* result) {
  const NormalEquations eq = Linearise(source, target, result->T_target_source,
                                       options.final_correspondence_distance_m, 0.0);
  result->num_inliers = eq.pairs;
  result->overlap = static_cast<double>(eq.pairs) / static_cast<double>(source.size());
  result->fitness_rmse_m = eq.pairs > 0 ? std::sqrt(eq.sum_r2 / eq.pairs) : 0.0;
  result->hessian = 0.5 * (eq.H + eq.H.transpose());
  if (eq.pairs < kMinPairs) result->termination = IcpTermination::kTooFewCorrespondences;
}

}  // namespace

IcpTarget::IcpTarget(SurfaceCloud surface)
    : surface_(std::move(surface)), index_(surface_.points) {}

const char* IcpTerminationName(IcpTermination termination) {
  switch (termination) {
    case IcpTermination::kConverged:
      return "converged";
    case IcpTermination::kMaxIterations:
      return "max_iterations";
    case IcpTermination::kTooFewCorrespondences:
      return "too_few_correspondences";
    case IcpTermination::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

std::vector<Eigen::Vector3f> ThinToVoxels(const std::vector<Eigen::Vector3f>& points,
                                          double voxel_size_m) {
  struct Hash {
    std::size_t operator()(const Eigen::Vector3i& c) const {
      return (static_cast<std::size_t>(c.x()) * 73856093u) ^
             (static_cast<std::size_t>(c.y()) * 19349663u) ^
             (static_cast<std::size_t>(c.z()) * 83492791u);
    }
  };
  std::unordered_set<Eigen::Vector3i, Hash> occupied;
  std::vector<Eigen::Vector3f> thinned;
  const double inverse = 1.0 / voxel_size_m;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3i cell = (p.cast<double>() * inverse).array().floor().cast<int>();
    if (occupied.insert(cell).second) thinned.push_back(p);
  }
  return thinned;
}

IcpResult AlignPointToPlane(const std::vector<Eigen::Vector3f>& source_points,
                            const IcpTarget& target, const Pose3& T_init,
                            const IcpOptions& options) {
  IcpResult result;
  result.num_source_points = static_cast<int>(source_points.size());
  result.T_target_source = T_init.Normalized();
  if (!ValidInput(source_points, target, T_init)) return result;

  double max_distance = options.max_correspondence_distance_m;
  result.termination = IcpTermination::kMaxIterations;
  while (result.iterations < options.max_iterations) {
    ++result.iterations;
    const NormalEquations eq = Linearise(source_points, target, result.T_target_source,
                                         max_distance, options.cauchy_scale_m);
    if (eq.pairs < kMinPairs) {
      result.termination = IcpTermination::kTooFewCorrespondences;
      return result;
    }
    const Vector6d delta = eq.H.ldlt().solve(-eq.g);
    if (!delta.allFinite()) {
      result.termination = IcpTermination::kTooFewCorrespondences;
      return result;
    }
    result.T_target_source = (result.T_target_source * ExpSE3(delta)).Normalized();
    const bool small = delta.head<3>().norm() < options.convergence_translation_m &&
                       delta.tail<3>().norm() < options.convergence_rotation_rad;
    if (!small) continue;
    if (max_distance <= options.final_correspondence_distance_m) {
      result.termination = IcpTermination::kConverged;
      break;
    }
    max_distance = std::max(options.final_correspondence_distance_m, 0.5 * max_distance);
  }
  Finish(source_points, target, options, &result);
  return result;
}

}  // namespace cmap::matching
