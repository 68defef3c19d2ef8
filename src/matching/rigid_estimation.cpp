#include "matching/rigid_estimation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cmap::matching {
namespace {

// The transform of three pairs, or nothing when their edges disagree (a
// rigid transform preserves lengths) or the triangle is degenerate.
bool EdgesAgree(const std::vector<Eigen::Vector3d>& source,
                const std::vector<Eigen::Vector3d>& target, const int (&sample)[3],
                const RansacOptions& options) {
  static constexpr int kEdges[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& edge : kEdges) {
    const int a = sample[edge[0]];
    const int b = sample[edge[1]];
    const double ds = (source[a] - source[b]).norm();
    const double dt = (target[a] - target[b]).norm();
    const double longer = std::max(ds, dt);
    if (longer < 2.0 * options.inlier_threshold_m) return false;  // too short to fix a rotation
    if (std::abs(ds - dt) > options.edge_length_tolerance * longer) return false;
  }
  return true;
}

// MSAC cost (Torr and Zisserman 2000): truncated squared residuals, so that
// among hypotheses with as many inliers the tighter one wins.
double MsacCost(const Pose3& T, const std::vector<Eigen::Vector3d>& source,
                const std::vector<Eigen::Vector3d>& target, double threshold2, int* inliers) {
  const Eigen::Matrix3d R = T.R();
  double cost = 0.0;
  *inliers = 0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double e2 = (R * source[i] + T.translation - target[i]).squaredNorm();
    if (e2 < threshold2) ++*inliers;
    cost += std::min(e2, threshold2);
  }
  return cost;
}

std::vector<int> InliersOf(const Pose3& T, const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target, double threshold2,
                           double* rmse) {
  std::vector<int> inliers;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const double e2 = (T * source[i] - target[i]).squaredNorm();
    if (e2 < threshold2) {
      inliers.push_back(static_cast<int>(i));
      sum2 += e2;
    }
  }
  *rmse = inliers.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(inliers.size()));
  return inliers;
}

// Samples needed so that an all-inlier triplet has been drawn with `confidence`.
double RequiredSamples(int inliers, std::size_t pairs, double confidence) {
  const double w = static_cast<double>(inliers) / static_cast<double>(pairs);
  const double all_inlier = w * w * w;
  if (all_inlier >= 1.0) return 1.0;
  if (all_inlier <= 0.0) return std::numeric_limits<double>::infinity();
  return std::log(1.0 - confidence) / std::log(1.0 - all_inlier);
}

// Least-squares refits on the current inlier set until it stops changing.
void RefineOnInliers(const std::vector<Eigen::Vector3d>& source,
                     const std::vector<Eigen::Vector3d>& target, double threshold2,
                     RansacResult* result) {
  result->inliers =
      InliersOf(result->T_target_source, source, target, threshold2, &result->inlier_rmse_m);
  for (int round = 0; round < 5 && result->inliers.size() >= 3; ++round) {
    std::vector<Eigen::Vector3d> s, t;
    for (int i : result->inliers) {
      s.push_back(source[static_cast<std::size_t>(i)]);
      t.push_back(target[static_cast<std::size_t>(i)]);
    }
    const StatusOr<Pose3> refit = EstimateRigidTransform(s, t);
    if (!refit.ok()) return;
    double rmse = 0.0;
    std::vector<int> inliers = InliersOf(*refit, source, target, threshold2, &rmse);
    if (inliers.size() < result->inliers.size()) return;
    const bool unchanged = inliers == result->inliers;
    result->T_target_source = *refit;
    result->inliers = std::move(inliers);
    result->inlier_rmse_m = rmse;
    if (unchanged) return;
  }
}

}  // namespace

const char* RansacTerminationName(RansacTermination termination) {
  switch (termination) {
    case RansacTermination::kConverged:
      return "converged";
    case RansacTermination::kTooFewPairs:
      return "too_few_pairs";
    case RansacTermination::kTooFewInliers:
      return "too_few_inliers";
  }
  return "unknown";
}

StatusOr<Pose3> EstimateRigidTransform(const std::vector<Eigen::Vector3d>& source,
                                       const std::vector<Eigen::Vector3d>& target) {
  if (source.size() != target.size()) return InvalidArgument("source and target sizes differ");
  if (source.size() < 3) return InvalidArgument("a rigid transform needs at least 3 pairs");
  Eigen::Vector3d source_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    source_mean += source[i];
    target_mean += target[i];
  }
  source_mean /= static_cast<double>(source.size());
  target_mean /= static_cast<double>(source.size());
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    cross += (source[i] - source_mean) * (target[i] - target_mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sigma = svd.singularValues();
  if (!(sigma(0) > 0.0) || sigma(1) <= 1e-9 * sigma(0)) {
    return InvalidArgument("the points are collinear: the rotation is not determined");
  }
  // Reflection guard (Umeyama): flip the weakest axis if det < 0.
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  return Pose3(R, Eigen::Vector3d(target_mean - R * source_mean)).Normalized();
}

RansacResult EstimateRigidTransformRansac(const std::vector<Eigen::Vector3d>& source,
                                          const std::vector<Eigen::Vector3d>& target,
                                          const RansacOptions& options, std::mt19937_64& rng) {
  RansacResult result;
  if (source.size() != target.size() || source.size() < 3) return result;
  const double threshold2 = options.inlier_threshold_m * options.inlier_threshold_m;
  std::uniform_int_distribution<int> pick(0, static_cast<int>(source.size()) - 1);
  double best_cost = std::numeric_limits<double>::infinity();
  int best_inliers = 0;
  double required = std::numeric_limits<double>::infinity();
  while (result.iterations < options.max_iterations && result.iterations < required) {
    ++result.iterations;
    int sample[3] = {pick(rng), pick(rng), pick(rng)};
    if (sample[0] == sample[1] || sample[0] == sample[2] || sample[1] == sample[2]) continue;
    if (!EdgesAgree(source, target, sample, options)) continue;
    const StatusOr<Pose3> T =
        EstimateRigidTransform({source[sample[0]], source[sample[1]], source[sample[2]]},
                               {target[sample[0]], target[sample[1]], target[sample[2]]});
    if (!T.ok()) continue;
    ++result.hypotheses;
    int inliers = 0;
    const double cost = MsacCost(*T, source, target, threshold2, &inliers);
    if (cost >= best_cost) continue;
    best_cost = cost;
    result.T_target_source = *T;
    if (inliers > best_inliers) {
      best_inliers = inliers;
      required = RequiredSamples(inliers, source.size(), options.confidence);
    }
  }
  if (result.hypotheses == 0) {
    result.termination = RansacTermination::kTooFewInliers;
    return result;
  }
  RefineOnInliers(source, target, threshold2, &result);
  result.termination = static_cast<int>(result.inliers.size()) >= options.min_inliers
                           ? RansacTermination::kConverged
                           : RansacTermination::kTooFewInliers;
  return result;
}

}  // namespace cmap::matching
