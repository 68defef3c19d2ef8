#include "consensus/coarse.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "geometry/so3.h"
#include "graph/chi2.h"

namespace cmap::consensus {
namespace {

// Ridge on the coarse system, as a fraction of each chunk's own 6 x 6
// diagonal block (its stiffness against its neighbours held still). It keeps
// a group of chunks that nothing ties to a pinned one from making the system
// singular, and is invisible unless a mode of the team is over 1e9 times
// softer than its chunks are on their own. A ridge relative to the largest
// diagonal of the whole system, as before, was not: rotations of chunks far
// from the world origin carry its lever arm squared, and it damped the soft
// deformations of large graphs to a sliver of the Gauss-Newton step per
// coarse sweep (docs/BENCHMARKS.md, "The coarse ridge").
constexpr double kRidge = 1e-9;

using BlockKey = std::pair<Key, Key>;

struct CoarseSums {
  std::map<BlockKey, Matrix6d> H;  // row <= col
  std::map<Key, Vector6d> g;
};

void AddBlock(CoarseSums* sums, Key a, Key b, const Matrix6d& H) {
  auto [it, inserted] = sums->H.try_emplace(a <= b ? BlockKey{a, b} : BlockKey{b, a}, Matrix6d::Zero());
  it->second += a <= b ? H : Matrix6d(H.transpose());
}

void AddGradient(CoarseSums* sums, Key r, const Vector6d& g) {
  auto [it, inserted] = sums->g.try_emplace(r, Vector6d::Zero());
  it->second += g;
}

// One constraint's weighted Gauss-Newton terms between the variables of its
// ends. `from_var` is kEnuBaseKey for an absolute constraint (the base does
// not move).
void AddConstraint(const PoseConstraint& c, Key from_var, Key to_var, const Pose3& Ti,
                   const Pose3& Tj, double share, const RobustLoss& loss, CoarseSums* sums) {
  const Vector6d e = ConstraintError(c, Ti, Tj);
  const double w = share * RobustWeight(loss, e.dot(c.information * e));
  const Matrix6d J = CoarseJacobian(c, Ti, Tj);
  const Matrix6d JtWJ = w * J.transpose() * c.information * J;
  const Vector6d JtWe = w * J.transpose() * c.information * e;
  // e moves by J (delta_to - delta_from).
  AddBlock(sums, to_var, to_var, JtWJ);
  AddGradient(sums, to_var, JtWe);
  if (from_var == kEnuBaseKey) return;
  AddBlock(sums, from_var, from_var, JtWJ);
  AddBlock(sums, from_var, to_var, -JtWJ);
  AddGradient(sums, from_var, -JtWe);
}

// An attitude prior's Gauss-Newton terms on its vertex's chunk. Under
// R <- Exp(phi) R the estimated up R^T z moves by R^T [z]x phi to first
// order, so e = u x R^T z moves by [u]x R^T [z]x phi; translation is free.
void AddAttitudePrior(const AttitudePrior& prior, Key var, const Pose3& T, CoarseSums* sums) {
  const Eigen::Vector3d e = AttitudePriorError(prior, T);
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  J.rightCols<3>() = Hat(prior.up_in_pose) * T.R().transpose() * Hat(Eigen::Vector3d::UnitZ());
  AddBlock(sums, var, var, Matrix6d(prior.information * J.transpose() * J));
  AddGradient(sums, var, Vector6d(prior.information * J.transpose() * e));
}

}  // namespace

Matrix6d CoarseJacobian(const PoseConstraint& c, const Pose3& T_world_from, const Pose3& T_world_to) {
  // T_from^-1 Exp(-xi_from) Exp(xi_to) T_to = (T_from^-1 T_to) Exp(Ad(T_to^-1) (xi_to - xi_from))
  // to first order, so delta = Z^-1 T_from^-1 T_to moves by right-multiplying
  // Exp(Ad(T_to^-1) d). The g2o error [t(delta); vec(q(delta))] then moves by
  // R(delta) rho in translation and by 1/2 (w I + [v]x) phi in the vector part
  // of the quaternion (sign-flipped with it when w < 0, as g2o normalises).
  const Pose3 from = c.from == kEnuBaseKey ? Pose3::Identity() : T_world_from;
  const Pose3 delta = c.T_from_to.Inverse() * (from.Inverse() * T_world_to);
  const Eigen::Quaterniond& q = delta.rotation;
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  Matrix6d De = Matrix6d::Zero();
  De.topLeftCorner<3, 3>() = delta.R();
  De.bottomRightCorner<3, 3>() = 0.5 * sign * (q.w() * Eigen::Matrix3d::Identity() + Hat(q.vec()));
  return De * Adjoint(T_world_to.Inverse());
}

Key CoarseVariable(Key key, std::uint64_t chunk_poses) {
  if (chunk_poses == 0) return MakeKey(*KeyRobot(key), 0);
  return key - KeyIndex(key) % chunk_poses;
}

CoarseContribution ComputeCoarseContribution(const RobotSubgraph& problem,
                                             const std::set<Key>& fixed, std::uint64_t chunk_poses,
                                             const SolverOptions& losses,
                                             const std::map<Key, Pose3>& own,
                                             const std::map<Key, Pose3>& neighbours,
                                             const std::set<RobotId>& silent) {
  auto var = [&](Key k) { return k == kEnuBaseKey ? kEnuBaseKey : CoarseVariable(k, chunk_poses); };
  CoarseSums sums;
  for (const auto& [key, pose] : own) {  // so every chunk has a row
    AddBlock(&sums, var(key), var(key), Matrix6d::Zero());
    AddGradient(&sums, var(key), Vector6d::Zero());
  }
  const Pose3 identity;
  for (const auto& c : problem.inner.constraints()) {
    if (var(c.from) == var(c.to)) continue;  // a rigid motion of a chunk leaves it alone
    const Pose3& Ti = c.from == kEnuBaseKey ? identity : own.at(c.from);
    AddConstraint(c, var(c.from), var(c.to), Ti, own.at(c.to), 1.0, losses.LossFor(c.kind), &sums);
  }
  for (const AttitudePrior& prior : problem.inner.attitude_priors())
    AddAttitudePrior(prior, var(prior.pose), own.at(prior.pose), &sums);
  for (const auto& c : problem.separators) {
    const bool from_own = own.count(c.from) > 0;
    const auto it = neighbours.find(from_own ? c.to : c.from);
    if (it == neighbours.end()) continue;
    const Pose3& Ti = from_own ? own.at(c.from) : it->second;
    const Pose3& Tj = from_own ? it->second : own.at(c.to);
    const auto far_robot = KeyRobot(it->first);
    const double share = far_robot && silent.count(*far_robot) ? 1.0 : 0.5;
    AddConstraint(c, var(c.from), var(c.to), Ti, Tj, share, losses.LossFor(c.kind), &sums);
  }
  CoarseContribution out;
  for (Key k : fixed) out.pinned.push_back(var(k));
  std::sort(out.pinned.begin(), out.pinned.end());
  out.pinned.erase(std::unique(out.pinned.begin(), out.pinned.end()), out.pinned.end());
  for (const auto& [rc, H] : sums.H) out.hessian.push_back({rc.first, rc.second, H});
  for (const auto& [r, g] : sums.g) out.gradient.emplace_back(r, g);
  return out;
}

StatusOr<std::map<Key, Vector6d>> SolveCoarse(
    const std::map<RobotId, CoarseContribution>& contributions, const std::set<RobotId>& live) {
  std::set<Key> pinned;
  for (const auto& [sender, c] : contributions)
    if (live.count(sender)) pinned.insert(c.pinned.begin(), c.pinned.end());
  std::map<Key, int> index;  // free variables of live robots, in key order
  for (const auto& [sender, c] : contributions) {
    if (!live.count(sender)) continue;
    for (const auto& b : c.hessian)
      for (Key v : {b.row, b.col})
        if (live.count(*KeyRobot(v)) && !pinned.count(v)) index.emplace(v, 0);
  }
  int next = 0;
  for (auto& [v, i] : index) i = 6 * next++;
  const int n = 6 * next;
  // Sparse: a chunk couples only to the chunks its constraints reach.
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::map<int, Matrix6d> diagonal;  // by variable offset
  for (const auto& [sender, c] : contributions) {
    if (!live.count(sender)) continue;
    for (const auto& b : c.hessian) {
      const auto i = index.find(b.row), j = index.find(b.col);
      if (i == index.end() || j == index.end()) continue;  // pinned, dead or silent: delta 0
      for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k) {
          triplets.emplace_back(i->second + r, j->second + k, b.H(r, k));
          if (b.row != b.col) triplets.emplace_back(j->second + k, i->second + r, b.H(r, k));
        }
      if (b.row == b.col) diagonal.try_emplace(i->second, Matrix6d::Zero()).first->second += b.H;
    }
    for (const auto& [v, gv] : c.gradient) {
      const auto i = index.find(v);
      if (i != index.end()) g.segment<6>(i->second) += gv;
    }
  }
  if (n == 0) return std::map<Key, Vector6d>{};
  for (const auto& [v, i] : index) {
    // A chunk no constraint reaches across its border has no gradient
    // either: any ridge leaves it at zero.
    const auto it = diagonal.find(i);
    const bool reached = it != diagonal.end() && it->second.trace() > 0.0;
    const Matrix6d ridge = reached ? Matrix6d(kRidge * it->second) : Matrix6d::Identity();
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k)
        if (ridge(r, k) != 0.0) triplets.emplace_back(i + r, i + k, ridge(r, k));
  }
  Eigen::SparseMatrix<double> H(n, n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) return Internal("coarse system factorisation failed");
  const Eigen::VectorXd d = solver.solve(-g);
  if (!d.allFinite()) return Internal("coarse system solve is not finite");
  std::map<Key, Vector6d> out;
  for (const auto& [v, i] : index) out[v] = d.segment<6>(i);
  return out;
}

void ApplyCoarseCorrection(const std::map<Key, Vector6d>& delta, std::uint64_t chunk_poses,
                           std::map<Key, Pose3>* poses) {
  for (auto& [key, pose] : *poses) {
    const auto d = delta.find(CoarseVariable(key, chunk_poses));
    if (d != delta.end()) pose = (ExpSE3(d->second) * pose).Normalized();
  }
}

}  // namespace cmap::consensus
