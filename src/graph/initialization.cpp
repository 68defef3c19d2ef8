#include "graph/initialization.h"

#include <Eigen/SparseCholesky>
#include <deque>
#include <unordered_map>

#include "geometry/so3.h"

namespace cmap {
namespace {

// Index of every non-fixed pose that a constraint touches, for the linear
// systems (an isolated vertex would make them singular; it keeps its pose).
std::unordered_map<Key, int> FreeIndices(const PoseGraph& graph) {
  std::unordered_map<Key, int> index;
  auto add = [&](Key key) {
    if (key != kEnuBaseKey && !graph.IsFixed(key)) index.emplace(key, static_cast<int>(index.size()));
  };
  for (const auto& c : graph.constraints()) {
    add(c.from);
    add(c.to);
  }
  return index;
}

// Breadth-first expansion from `poses` over `constraints` accepted by `use`.
template <typename Predicate>
void Expand(const std::vector<PoseConstraint>& constraints, Predicate use,
            std::map<Key, Pose3>* poses) {
  std::unordered_map<Key, std::vector<const PoseConstraint*>> adjacent;
  for (const auto& c : constraints) {
    if (c.from == kEnuBaseKey || !use(c)) continue;
    adjacent[c.from].push_back(&c);
    adjacent[c.to].push_back(&c);
  }
  std::deque<Key> frontier;
  for (const auto& [key, pose] : *poses) frontier.push_back(key);
  while (!frontier.empty()) {
    const Key key = frontier.front();
    frontier.pop_front();
    const Pose3 T_world_key = poses->at(key);
    for (const PoseConstraint* c : adjacent[key]) {
      const bool forward = c->from == key;
      const Key other = forward ? c->to : c->from;
      if (poses->count(other)) continue;
      poses->emplace(other, forward ? T_world_key * c->T_from_to
                                    : T_world_key * c->T_from_to.Inverse());
      frontier.push_back(other);
    }
  }
}

double BlockWeight(const Matrix6d& information, int block, ChordalWeights weights) {
  if (weights == ChordalWeights::kUnit) return 1.0;
  return information.block<3, 3>(3 * block, 3 * block).trace() / 3.0;
}

using Triplets = std::vector<Eigen::Triplet<double>>;

void AddBlock(Triplets* t, int row, int col, const Eigen::Matrix3d& m) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (m(r, c) != 0.0) t->emplace_back(3 * row + r, 3 * col + c, m(r, c));
}

// Linear rotation relaxation. Row k of R_j - R_i R_ij = 0 reads, with x = row
// k of R transposed, x_j - R_ij^T x_i = 0: three independent problems sharing
// one normal matrix, so one factorisation solves all three rows.
Status SolveRotations(PoseGraph* graph, ChordalWeights weights,
                      const std::unordered_map<Key, int>& index) {
  const int n = static_cast<int>(index.size());
  Triplets triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(3 * n, 3);  // column k: row k of R
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (const auto& c : graph->constraints()) {
    const double w = BlockWeight(c.information, 1, weights);
    const Eigen::Matrix3d Rij = c.T_from_to.R();
    const bool base = c.from == kEnuBaseKey;
    const auto fi = base ? index.end() : index.find(c.from);
    const auto fj = index.find(c.to);
    const Eigen::Matrix3d Ri = base ? I : graph->pose(c.from).R();
    const Eigen::Matrix3d Rj = graph->pose(c.to).R();
    const bool free_i = fi != index.end(), free_j = fj != index.end();
    // Residual x_j - Rij^T x_i; normal equations accumulate A^T A and A^T b.
    if (free_i) AddBlock(&triplets, fi->second, fi->second, w * Rij * Rij.transpose());
    if (free_j) AddBlock(&triplets, fj->second, fj->second, w * I);
    if (free_i && free_j) {
      AddBlock(&triplets, fi->second, fj->second, -w * Rij);
      AddBlock(&triplets, fj->second, fi->second, -w * Rij.transpose());
    } else if (free_j) {  // x_j = Rij^T x_i with x_i known
      rhs.block<3, 3>(3 * fj->second, 0) += w * Rij.transpose() * Ri.transpose();
    } else if (free_i) {  // Rij^T x_i = x_j with x_j known
      rhs.block<3, 3>(3 * fi->second, 0) += w * Rij * Rj.transpose();
    }
  }
  Eigen::SparseMatrix<double> H(3 * n, 3 * n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) {
    return FailedPrecondition("chordal rotation system is singular (is every vertex anchored?)");
  }
  const Eigen::MatrixXd x = solver.solve(rhs);
  for (const auto& [key, i] : index) {
    const Eigen::Matrix3d R = x.block<3, 3>(3 * i, 0).transpose();
    if (!R.allFinite()) return FailedPrecondition("chordal rotation solve produced NaN");
    CMAP_RETURN_IF_ERROR(
        graph->SetPose(key, Pose3(Eigen::Matrix3d(ProjectToSO3(R)), graph->pose(key).translation)));
  }
  return Status::Ok();
}

// Translations at fixed rotations: t_j - t_i = R_i t_ij, a weighted
// Laplacian system, separable in x, y and z.
Status SolveTranslations(PoseGraph* graph, ChordalWeights weights,
                         const std::unordered_map<Key, int>& index) {
  const int n = static_cast<int>(index.size());
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
  for (const auto& c : graph->constraints()) {
    const double w = BlockWeight(c.information, 0, weights);
    const bool base = c.from == kEnuBaseKey;
    const Pose3 Ti = base ? Pose3() : graph->pose(c.from);
    const Eigen::Vector3d d = Ti.rotation * c.T_from_to.translation;  // t_j - t_i
    const auto fi = base ? index.end() : index.find(c.from);
    const auto fj = index.find(c.to);
    const bool free_i = fi != index.end(), free_j = fj != index.end();
    const Eigen::Vector3d tj = graph->pose(c.to).translation;
    if (free_i) {
      triplets.emplace_back(fi->second, fi->second, w);
      rhs.row(fi->second) -= w * d.transpose();
    }
    if (free_j) {
      triplets.emplace_back(fj->second, fj->second, w);
      rhs.row(fj->second) += w * d.transpose();
    }
    if (free_i && free_j) {
      triplets.emplace_back(fi->second, fj->second, -w);
      triplets.emplace_back(fj->second, fi->second, -w);
    } else if (free_j) {
      rhs.row(fj->second) += w * Ti.translation.transpose();
    } else if (free_i) {
      rhs.row(fi->second) += w * tj.transpose();
    }
  }
  Eigen::SparseMatrix<double> H(n, n);
  H.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
  if (solver.info() != Eigen::Success) {
    return FailedPrecondition("chordal translation system is singular");
  }
  const Eigen::MatrixXd t = solver.solve(rhs);
  for (const auto& [key, i] : index) {
    if (!t.row(i).allFinite()) return FailedPrecondition("chordal translation produced NaN");
    CMAP_RETURN_IF_ERROR(
        graph->SetPose(key, Pose3(graph->pose(key).rotation, Eigen::Vector3d(t.row(i).transpose()))));
  }
  return Status::Ok();
}

}  // namespace

std::map<Key, Pose3> ChainPoses(const std::map<Key, Pose3>& known,
                                const std::vector<PoseConstraint>& constraints) {
  std::map<Key, Pose3> poses = known;
  for (const auto& c : constraints) {
    if (c.from == kEnuBaseKey && !poses.count(c.to)) poses.emplace(c.to, c.T_from_to);
  }
  Expand(constraints, [](const PoseConstraint& c) { return c.kind == ConstraintKind::kOdometry; },
         &poses);
  Expand(constraints, [](const PoseConstraint&) { return true; }, &poses);
  return poses;
}

std::vector<Key> AnchorComponents(PoseGraph* graph) {
  std::unordered_map<Key, std::vector<Key>> adjacent;
  std::set<Key> anchored(graph->fixed().begin(), graph->fixed().end());
  for (const auto& c : graph->constraints()) {
    if (c.from == kEnuBaseKey) {
      anchored.insert(c.to);
      continue;
    }
    adjacent[c.from].push_back(c.to);
    adjacent[c.to].push_back(c.from);
  }
  std::set<Key> seen;
  std::vector<Key> fixed_now;
  for (const auto& [start, pose] : graph->poses()) {
    if (seen.count(start) || !adjacent.count(start)) continue;
    std::vector<Key> component{start};
    seen.insert(start);
    bool has_anchor = false;
    for (size_t i = 0; i < component.size(); ++i) {
      has_anchor |= anchored.count(component[i]) > 0;
      for (Key next : adjacent[component[i]])
        if (seen.insert(next).second) component.push_back(next);
    }
    if (!has_anchor) {
      (void)graph->SetGaugeAnchor(start);  // start is the component's lowest key
      fixed_now.push_back(start);
    }
  }
  return fixed_now;
}

Status InitializeByOdometry(PoseGraph* graph) {
  std::map<Key, Pose3> known;
  for (Key k : graph->fixed()) known.emplace(k, graph->pose(k));
  const std::map<Key, Pose3> chained = ChainPoses(known, graph->constraints());
  for (const auto& [key, pose] : chained) {
    if (!graph->IsFixed(key)) CMAP_RETURN_IF_ERROR(graph->SetPose(key, pose));
  }
  return Status::Ok();
}

Status InitializeChordal(PoseGraph* graph, ChordalWeights weights) {
  const auto index = FreeIndices(*graph);
  if (index.empty()) return Status::Ok();
  CMAP_RETURN_IF_ERROR(SolveRotations(graph, weights, index));
  return SolveTranslations(graph, weights, index);
}

}  // namespace cmap
