// The coarse correction of stage 3: one Gauss-Newton step of the team's
// problem restricted to a rigid motion per chunk of each robot's vertices,
// T_world_i <- Exp(delta_c) * T_world_i for every vertex i of chunk c
// (delta_c in se(3), world frame, [translation; rotation] as
// geometry/pose3.h). A chunk is `chunk_poses` consecutive key indices of one
// robot (0: the whole robot), so any agent can name the chunk of any vertex,
// its neighbours' included, without knowing their graphs.
//
// Why: block Gauss-Seidel (one robot's subgraph at a time, neighbours
// fixed) removes errors inside a robot quickly but moves a robot against its
// neighbours only through the few separators between them, so a soft
// deformation spread over the whole team decays over hundreds of sweeps. A
// rigid motion of a chunk leaves the relative constraints inside it
// unchanged, so the coarse problem involves only separators, absolute
// constraints, attitude priors (a rigid motion tilts a chunk) and inner constraints between chunks: a 6 x 6 block per chunk
// and per pair of linked chunks, which every agent can assemble from its
// peers' broadcast contributions and solve itself (the two-level /
// coarse-space idea of domain decomposition).
//
// Pure functions, no messaging: the protocol is in agent_protocol.cpp.
#pragma once

#include <map>
#include <set>

#include "common/status.h"
#include "consensus/messages.h"
#include "graph/pose_graph_solver.h"
#include "graph/robot_subgraph.h"

namespace cmap::consensus {

// d e / d xi of g2o's EdgeSE3 error (graph/se3_error.h) at the constraint's
// current error, for the robots' motions applied as T_from <- Exp(xi_from) *
// T_from and T_to <- Exp(xi_to) * T_to: to first order the error moves by
// J * (xi_to - xi_from). For an absolute constraint pass the identity as
// T_world_from. Exact derivative at xi = 0 (tests/consensus/coarse_test.cpp
// checks it against central differences).
Matrix6d CoarseJacobian(const PoseConstraint& c, const Pose3& T_world_from, const Pose3& T_world_to);

// The coarse variable of vertex `key`: the key of its chunk's first index.
Key CoarseVariable(Key key, std::uint64_t chunk_poses);

// This agent's share of the coarse normal equations: its absolute
// constraints and inner constraints between its chunks in full, and half of
// each separator whose far vertex is in `neighbours` (the other half comes
// from the neighbour, as LocalCost splits the cost). A separator to a robot
// in `silent` counts in full: that robot sends no share, its poses stay
// where the agent last heard them (SolveCoarse pins robots outside the live
// team), and the local solves weigh the whole separator, so with half the
// coarse step aims at another optimum than theirs and the two never settle.
// The chunks of `fixed` (own fixed vertices and the gauge anchor) are
// pinned: zero for everyone.
CoarseContribution ComputeCoarseContribution(const RobotSubgraph& problem,
                                             const std::set<Key>& fixed, std::uint64_t chunk_poses,
                                             const SolverOptions& losses,
                                             const std::map<Key, Pose3>& own,
                                             const std::map<Key, Pose3>& neighbours,
                                             const std::set<RobotId>& silent = {});

// Sums `contributions` (one per robot of the live team, in robot order, so
// every agent gets bit-identical sums), drops pinned variables and those of
// robots outside `live`, and solves H delta = -g (sparse LDLT; a ridge of
// 1e-9 times each chunk's own diagonal block keeps chunks nothing ties to a
// pinned one regular without damping soft modes, whatever the units or the
// distance from the world origin). Returns delta for every
// free variable of a live robot (absent: zero); fails when the solve is not
// finite.
StatusOr<std::map<Key, Vector6d>> SolveCoarse(
    const std::map<RobotId, CoarseContribution>& contributions, const std::set<RobotId>& live);

// Exp(delta of its chunk) * T for every pose of `poses` whose chunk has one.
void ApplyCoarseCorrection(const std::map<Key, Vector6d>& delta, std::uint64_t chunk_poses,
                           std::map<Key, Pose3>* poses);

}  // namespace cmap::consensus
