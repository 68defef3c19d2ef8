#include "consensus/local_problem.h"

#include <Eigen/SparseCholesky>
#include <unordered_map>

#include "geometry/so3.h"
#include "graph/chi2.h"

namespace cmap::consensus {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;
using Matrix9x3 = Eigen::Matrix<double, 9, 3>;
using Matrix12x6 = Eigen::Matrix<double, 12, 6>;
using Vector12d = Eigen::Matrix<double, 12, 1>;

// Regularisation toward the current estimate, relative to the largest
// weight: small enough not to move a well-posed solution, large enough to
// keep a vertex that nothing anchors from making the system singular.
constexpr double kRegularisation = 1e-9;

double Weight(const Matrix6d& information, int block, ChordalWeights weights) {
  if (weights == ChordalWeights::kUnit) return 1.0;
  return information.block<3, 3>(3 * block, 3 * block).trace() / 3.0;
}

template <int N>
void AddBlock(Triplets* t, int row, int col, const Eigen::Matrix<double, N, N>& m) {
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      if (m(r, c) != 0.0) t->emplace_back(N * row + r, N * col + c, m(r, c));
}

std::unordered_map<Key, int> FreeIndex(const RobotSubgraph& problem, const LocalAnchors& anchors) {
  std::unordered_map<Key, int> index;
  for (const auto& [key, pose] : problem.inner.poses()) {
    if (!anchors.fixed.count(key)) index.emplace(key, static_cast<int>(index.size()));
  }
  return index;
}

// Every constraint the agent can use now: inner ones, and separators whose
// far end is in `known`.
template <typename KnownMap, typename Visit>
void ForEachUsableConstraint(const RobotSubgraph& problem, const KnownMap& known, Visit visit) {
  for (const auto& c : problem.inner.constraints()) visit(c);
  for (const auto& c : problem.separators) {
    const Key far = problem.inner.HasPose(c.from) ? c.to : c.from;
    if (known.count(far)) visit(c);
  }
}

Matrix9x3 RotationJacobian(const Eigen::Matrix3d& left, const Eigen::Matrix3d& right) {
  // Column k: vec(left * G_k * right), G_k the k-th so(3) generator.
  Matrix9x3 J;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d m = left * Hat(Eigen::Vector3d::Unit(k)) * right;
    J.col(k) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(m.data());
  }
  return J;
}

// Stage 2's share of the attitude priors of free own vertices, linearised at
// R: up_estimated(dw) = (R Exp(dw))^T z ~ v0 + [v0]x dw with v0 = R^T z, so
// e = u x up_estimated ~ [u]x v0 + [u]x [v0]x dw.
template <typename RotationOf>
void AddAttitudePriorTerms(const RobotSubgraph& problem, const std::unordered_map<Key, int>& index,
                           const RotationOf& rotation, ChordalWeights weights, Triplets* triplets,
                           Eigen::VectorXd* g) {
  for (const AttitudePrior& prior : problem.inner.attitude_priors()) {
    const auto it = index.find(prior.pose);
    if (it == index.end()) continue;
    const Eigen::Vector3d v0 = rotation(prior.pose).transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d J = Hat(prior.up_in_pose) * Hat(v0);
    const Eigen::Vector3d e0 = prior.up_in_pose.cross(v0);
    const double w = weights == ChordalWeights::kUnit ? 1.0 : prior.information;
    Matrix6d H = Matrix6d::Zero();
    H.block<3, 3>(3, 3) = w * J.transpose() * J;
    AddBlock<6>(triplets, it->second, it->second, H);
    g->segment<3>(6 * it->second + 3) -= w * J.transpose() * e0;
  }
}

}  // namespace

StatusOr<std::map<Key, Eigen::Matrix3d>> SolveLocalRotations(
    const RobotSubgraph& problem, const LocalAnchors& anchors, ChordalWeights weights,
    const std::map<Key, Eigen::Matrix3d>& current,
    const std::map<Key, Eigen::Matrix3d>& neighbours) {
  const auto index = FreeIndex(problem, anchors);
  const int n = static_cast<int>(index.size());
  auto value = [&](Key k) -> Eigen::Matrix3d {
    if (k == kEnuBaseKey) return Eigen::Matrix3d::Identity();
    if (auto it = current.find(k); it != current.end()) return it->second;
    return neighbours.at(k);
  };
  Triplets triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(3 * n, 3);
  double max_weight = 1e-300;
  ForEachUsableConstraint(problem, neighbours, [&](const PoseConstraint& c) {
    const double w = Weight(c.information, 1, weights);
    max_weight = std::max(max_weight, w);
    const Eigen::Matrix3d Rij = c.T_from_to.R();
    const auto fi = index.find(c.from), fj = index.find(c.to);
    const bool free_i = fi != index.end(), free_j = fj != index.end();
    if (free_i) AddBlock<3>(&triplets, fi->second, fi->second, w * Rij * Rij.transpose());
    if (free_j) AddBlock<3>(&triplets, fj->second, fj->second, w * Eigen::Matrix3d::Identity());
    if (free_i && free_j) {
      AddBlock<3>(&triplets, fi->second, fj->second, -w * Rij);
      AddBlock<3>(&triplets, fj->second, fi->second, Eigen::Matrix3d(-w * Rij.transpose()));
    } else if (free_j) {
      rhs.block<3, 3>(3 * fj->second, 0) += w * Rij.transpose() * value(c.from).transpose();
    } else if (free_i) {
      rhs.block<3, 3>(3 * fi->second, 0) += w * Rij * value(c.to).transpose();
    }
  });
  const double eps = kRegularisation * std::max(max_weight, 1.0);
  for (const auto& [key, i] : index) {
    AddBlock<3>(&triplets, i, i, Eigen::Matrix3d(eps * Eigen::Matrix3d::Identity()));
    rhs.block<3, 3>(3 * i, 0) += eps * current.at(key).transpose();
  }
  Eigen::SparseMatrix<double> H(3 * n, 3 * n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) return Internal("local rotation system is singular");
  const Eigen::MatrixXd x = solver.solve(rhs);
  std::map<Key, Eigen::Matrix3d> out;
  for (const auto& [key, pose] : problem.inner.poses()) {
    const auto it = index.find(key);
    out[key] = it == index.end() ? current.at(key)
                                 : Eigen::Matrix3d(x.block<3, 3>(3 * it->second, 0).transpose());
    if (!out[key].allFinite()) return Internal("local rotation solve produced NaN");
  }
  return out;
}

Pose3 RetractUpdate(const Eigen::Matrix3d& R, const Vector6d& update) {
  return Pose3(Eigen::Matrix3d(R * ExpSO3(update.tail<3>())), Eigen::Vector3d(update.head<3>()))
      .Normalized();
}

StatusOr<std::map<Key, Vector6d>> SolveLocalPoseUpdates(
    const RobotSubgraph& problem, const LocalAnchors& anchors, ChordalWeights weights,
    const std::map<Key, Eigen::Matrix3d>& R, const std::map<Key, Pose3>& fixed_poses,
    const std::map<Key, Vector6d>& neighbour_updates) {
  const auto index = FreeIndex(problem, anchors);
  const int n = static_cast<int>(index.size());
  auto rotation = [&](Key k) -> Eigen::Matrix3d {
    return k == kEnuBaseKey ? Eigen::Matrix3d::Identity() : R.at(k);
  };
  auto known_update = [&](Key k) -> Vector6d {
    if (k == kEnuBaseKey) return Vector6d::Zero();
    if (auto it = fixed_poses.find(k); it != fixed_poses.end()) {
      Vector6d d = Vector6d::Zero();
      d.head<3>() = it->second.translation;
      return d;
    }
    return neighbour_updates.at(k);
  };
  Triplets triplets;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(6 * n);
  double max_weight = 1e-300;
  ForEachUsableConstraint(problem, neighbour_updates, [&](const PoseConstraint& c) {
    const double wR = Weight(c.information, 1, weights), wt = Weight(c.information, 0, weights);
    max_weight = std::max({max_weight, wR, wt});
    const Eigen::Matrix3d Ri = rotation(c.from), Rj = rotation(c.to), Rij = c.T_from_to.R();
    const Eigen::Vector3d tij = c.T_from_to.translation;
    // r = c0 + A_i d_i + A_j d_j, linearised at (R, t = 0).
    Vector12d c0;
    const Eigen::Matrix3d eR = Ri * Rij - Rj;
    c0.head<9>() = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(eR.data());
    c0.tail<3>() = -Ri * tij;
    Matrix12x6 Ai = Matrix12x6::Zero(), Aj = Matrix12x6::Zero();
    Ai.block<9, 3>(0, 3) = RotationJacobian(Ri, Rij);
    Ai.block<3, 3>(9, 0) = -Eigen::Matrix3d::Identity();
    Ai.block<3, 3>(9, 3) = Ri * Hat(tij);  // -Ri [dw]x tij = Ri [tij]x dw
    Aj.block<9, 3>(0, 3) = -RotationJacobian(Rj, Eigen::Matrix3d::Identity());
    Aj.block<3, 3>(9, 0) = Eigen::Matrix3d::Identity();
    Vector12d w;
    w << Eigen::Matrix<double, 9, 1>::Constant(wR), Eigen::Vector3d::Constant(wt);
    const auto fi = index.find(c.from), fj = index.find(c.to);
    const bool free_i = fi != index.end(), free_j = fj != index.end();
    Vector12d r0 = c0;
    if (!free_i) r0 += Ai * known_update(c.from);
    if (!free_j) r0 += Aj * known_update(c.to);
    if (free_i) {
      AddBlock<6>(&triplets, fi->second, fi->second, Matrix6d(Ai.transpose() * w.asDiagonal() * Ai));
      g.segment<6>(6 * fi->second) -= Ai.transpose() * w.cwiseProduct(r0);
    }
    if (free_j) {
      AddBlock<6>(&triplets, fj->second, fj->second, Matrix6d(Aj.transpose() * w.asDiagonal() * Aj));
      g.segment<6>(6 * fj->second) -= Aj.transpose() * w.cwiseProduct(r0);
    }
    if (free_i && free_j) {
      const Matrix6d off = Ai.transpose() * w.asDiagonal() * Aj;
      AddBlock<6>(&triplets, fi->second, fj->second, off);
      AddBlock<6>(&triplets, fj->second, fi->second, Matrix6d(off.transpose()));
    }
  });
  AddAttitudePriorTerms(problem, index, rotation, weights, &triplets, &g);
  const double eps = kRegularisation * std::max(max_weight, 1.0);
  for (int i = 0; i < 6 * n; ++i) triplets.emplace_back(i, i, eps);
  Eigen::SparseMatrix<double> H(6 * n, 6 * n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) return Internal("local pose system is singular");
  const Eigen::VectorXd d = solver.solve(g);
  std::map<Key, Vector6d> out;
  for (const auto& [key, pose] : problem.inner.poses()) {
    const auto it = index.find(key);
    out[key] = it == index.end() ? known_update(key) : Vector6d(d.segment<6>(6 * it->second));
    if (!out[key].allFinite()) return Internal("local pose solve produced NaN");
  }
  return out;
}

StatusOr<LocalRefineResult> SolveLocalRefinement(const RobotSubgraph& problem,
                                                 const LocalAnchors& anchors,
                                                 const SolverOptions& options,
                                                 const std::map<Key, Pose3>& current,
                                                 const std::map<Key, Pose3>& neighbours) {
  PoseGraph local;
  for (const auto& [key, pose] : current) CMAP_RETURN_IF_ERROR(local.AddPose(key, pose));
  for (Key key : anchors.fixed)
    CMAP_RETURN_IF_ERROR(anchors.gauge.count(key) ? local.SetGaugeAnchor(key) : local.SetFixed(key));
  for (const auto& c : problem.inner.constraints()) CMAP_RETURN_IF_ERROR(local.AddConstraint(c));
  for (const AttitudePrior& prior : problem.inner.attitude_priors())
    CMAP_RETURN_IF_ERROR(local.AddAttitudePrior(prior));
  for (const auto& c : problem.separators) {
    const Key far = current.count(c.from) ? c.to : c.from;
    const auto it = neighbours.find(far);
    if (it == neighbours.end()) continue;
    if (!local.HasPose(far)) {
      CMAP_RETURN_IF_ERROR(local.AddPose(far, it->second));
      CMAP_RETURN_IF_ERROR(local.SetFixed(far));
    }
    CMAP_RETURN_IF_ERROR(local.AddConstraint(c));
  }
  SolverOptions o = options;
  o.initial_guess = InitialGuess::kFile;
  o.graduate = false;  // the agent graduates GNC across sweeps
  const SolverSummary summary = SolvePoseGraph(o, &local);
  if (!summary.ok()) return Internal("local refinement: " + summary.message);
  LocalRefineResult result;
  result.iterations = summary.iterations;
  for (const auto& [key, pose] : current) {
    result.poses[key] = local.pose(key);
    result.max_step_m = std::max(result.max_step_m, TranslationDistance(pose, local.pose(key)));
  }
  return result;
}

double LocalCost(const RobotSubgraph& problem, const std::map<Key, Pose3>& own,
                 const std::map<Key, Pose3>& neighbours) {
  const Pose3 identity;
  auto pose = [&](Key k) -> const Pose3& {
    if (k == kEnuBaseKey) return identity;
    if (auto it = own.find(k); it != own.end()) return it->second;
    return neighbours.at(k);
  };
  double cost = 0.0;
  for (const auto& c : problem.inner.constraints()) cost += ConstraintChi2(c, pose(c.from), pose(c.to));
  for (const AttitudePrior& prior : problem.inner.attitude_priors())
    cost += AttitudePriorChi2(prior, pose(prior.pose));
  for (const auto& c : problem.separators) {
    const Key far = own.count(c.from) ? c.to : c.from;
    if (neighbours.count(far)) cost += 0.5 * ConstraintChi2(c, pose(c.from), pose(c.to));
  }
  return cost;
}

namespace {
double ChordalResidual(const PoseConstraint& c, const Pose3& Ti, const Pose3& Tj) {
  const Eigen::Matrix3d Ri = Ti.R();
  return (Ri * c.T_from_to.R() - Tj.R()).squaredNorm() +
         (Tj.translation - Ti.translation - Ri * c.T_from_to.translation).squaredNorm();
}
}  // namespace

double LocalChordalCost(const RobotSubgraph& problem, const std::map<Key, Pose3>& own,
                        const std::map<Key, Pose3>& neighbours) {
  const Pose3 identity;
  auto pose = [&](Key k) -> const Pose3& {
    if (k == kEnuBaseKey) return identity;
    if (auto it = own.find(k); it != own.end()) return it->second;
    return neighbours.at(k);
  };
  double cost = 0.0;
  for (const auto& c : problem.inner.constraints()) cost += 0.5 * ChordalResidual(c, pose(c.from), pose(c.to));
  for (const auto& c : problem.separators) {
    const Key far = own.count(c.from) ? c.to : c.from;
    if (neighbours.count(far)) cost += 0.25 * ChordalResidual(c, pose(c.from), pose(c.to));
  }
  return cost;
}

double ChordalCost(const PoseGraph& graph) {
  const Pose3 identity;
  double cost = 0.0;
  for (const auto& c : graph.constraints()) {
    cost += 0.5 * ChordalResidual(c, c.from == kEnuBaseKey ? identity : graph.pose(c.from),
                                  graph.pose(c.to));
  }
  return cost;
}

}  // namespace cmap::consensus
