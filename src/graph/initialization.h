// Initial guesses for pose-graph optimisation.
//
// Least squares from a poor guess falls into local minima on sphere- and
// torus-like graphs, so the solver offers, besides the file's own guess:
//   - odometry chaining: compose measurements along a spanning tree that
//     prefers odometry edges, outward from the anchored poses;
//   - the chordal initialisation of Carlone et al. (ICRA 2015): a linear
//     relaxation of the rotation problem (rotations as free 3x3 matrices),
//     projection to SO(3), then the linear translation problem at those
//     rotations.
#pragma once

#include <map>
#include <set>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"

namespace cmap {

// Poses for every vertex that `constraints` reach from `known`, composing
// measurements along a breadth-first spanning tree: first over odometry
// edges only, then over all edges for what odometry alone does not reach.
// Absolute constraints place their vertex directly. Returned poses include
// `known` unchanged. Vertices unreachable from `known` are absent.
std::map<Key, Pose3> ChainPoses(const std::map<Key, Pose3>& known,
                                const std::vector<PoseConstraint>& constraints);

// Re-initialises every non-fixed pose of `graph` by odometry chaining from
// its fixed poses (or absolute constraints). Requires at least one fixed pose
// or absolute constraint per connected component (see AnchorComponents).
Status InitializeByOdometry(PoseGraph* graph);

// How the chordal relaxation weighs each constraint.
enum class ChordalWeights {
  kInformation,  // trace of each diagonal block of the information / 3
  kUnit,         // every constraint weighs 1 (distributed-mapper's convention)
};

// Re-initialises every non-fixed pose of `graph` with the chordal
// initialisation. Same anchoring requirement as InitializeByOdometry.
// Fails when the linear systems are singular.
Status InitializeChordal(PoseGraph* graph, ChordalWeights weights = ChordalWeights::kInformation);

// Fixes the lowest-key pose of every connected component that has neither a
// fixed pose nor an absolute constraint, so each has a gauge. Returns the
// keys it fixed.
std::vector<Key> AnchorComponents(PoseGraph* graph);

}  // namespace cmap
