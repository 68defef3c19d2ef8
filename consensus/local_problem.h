// The three local solves an agent makes, as pure functions of its subgraph
// and what it currently knows of its neighbours. No messaging here.
//
// Attitude priors (pose_graph.h) are unary, so each agent holds its own
// vertices' and no message carries them. Stages 2 and 3 and the local cost
// include them; stage 1 does not (the chordal relaxation solves all three
// rotation columns with one system, which a term on one column would break),
// so the relaxed rotations are levelled by stage 2.
//
// Conventions: an agent's `own` vertices are those of its RobotSubgraph's
// inner graph; `neighbour` vertices are the other ends of its separators.
// Separators to neighbours missing from the given maps are ignored (flagged
// initialisation, or a neighbour not heard from yet).
#pragma once

#include <map>
#include <set>

#include "common/status.h"
#include "graph/initialization.h"
#include "graph/pose_graph_solver.h"
#include "graph/robot_subgraph.h"

namespace cmap::consensus {

// Vertices whose estimates are held fixed in the local solves: the gauge
// anchor (when this agent holds it) and the graph's own fixed vertices.
struct LocalAnchors {
  std::set<Key> fixed;  // subset of own vertices
  // The gauge anchor among `fixed`, if this agent holds the gauge: stage 3
  // keeps its tilt free when the graph has attitude priors (PoseGraph::SetGaugeAnchor).
  std::set<Key> gauge;
};

// Stage 1: the chordal relaxation of the local subgraph, solved exactly with
// neighbours' relaxed rotations fixed. Returns the new relaxed (not
// orthogonal) rotation of every own vertex; fixed vertices keep `current`.
// A vertex no constraint ties to anything known keeps its current value (a
// 1e-9-weighted prior to `current` keeps the system regular).
StatusOr<std::map<Key, Eigen::Matrix3d>> SolveLocalRotations(
    const RobotSubgraph& problem, const LocalAnchors& anchors, ChordalWeights weights,
    const std::map<Key, Eigen::Matrix3d>& current,
    const std::map<Key, Eigen::Matrix3d>& neighbours);

// Stage 2: one Gauss-Newton step of the chordal pose problem linearised at
// rotations `R` (projected stage-1 results, own and neighbours') and zero
// translation, with neighbours' corrections fixed. A correction is
// [delta_t; delta_omega] with T = (R Exp(delta_omega), delta_t). For a fixed
// vertex the correction is [t_fixed; 0].
StatusOr<std::map<Key, Vector6d>> SolveLocalPoseUpdates(
    const RobotSubgraph& problem, const LocalAnchors& anchors, ChordalWeights weights,
    const std::map<Key, Eigen::Matrix3d>& R, const std::map<Key, Pose3>& fixed_poses,
    const std::map<Key, Vector6d>& neighbour_updates);

// The pose a stage-2 correction stands for.
Pose3 RetractUpdate(const Eigen::Matrix3d& R, const Vector6d& update);

// Stage 3: a nonlinear solve of the local subgraph with Ceres, own poses
// starting at `current`, neighbours' poses fixed. Returns the new own poses.
struct LocalRefineResult {
  std::map<Key, Pose3> poses;
  double max_step_m = 0.0;
  int iterations = 0;
};
StatusOr<LocalRefineResult> SolveLocalRefinement(const RobotSubgraph& problem,
                                                 const LocalAnchors& anchors,
                                                 const SolverOptions& options,
                                                 const std::map<Key, Pose3>& current,
                                                 const std::map<Key, Pose3>& neighbours);

// chi2 (g2o convention) of the inner constraints and attitude priors plus half of each separator
// whose neighbour pose is known: summed over agents, each separator counts
// once.
double LocalCost(const RobotSubgraph& problem, const std::map<Key, Pose3>& own,
                 const std::map<Key, Pose3>& neighbours);

// distributed-mapper's cost: 1/2 sum of squared chordal residuals with unit
// weights, ||R_i R_ij - R_j||_F^2 + ||t_j - t_i - R_i t_ij||^2, on the same
// split (inner + half of each known separator).
double LocalChordalCost(const RobotSubgraph& problem, const std::map<Key, Pose3>& own,
                        const std::map<Key, Pose3>& neighbours);

// The same on a whole graph.
double ChordalCost(const PoseGraph& graph);

}  // namespace cmap::consensus
