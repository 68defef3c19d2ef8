// Internal: the state an Agent keeps, shared by its implementation files.
// Not part of the consensus interface.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <vector>

#include "consensus/agent.h"
#include "consensus/ordering.h"

namespace cmap::consensus {

// What one robot reported for one sweep.
struct SweepReport {
  double change = 0.0;
  double cost = 0.0;
};

inline Phase NextPhase(Phase p, Mode mode) {
  if (p == Phase::kRotation) return Phase::kPose;
  if (p == Phase::kPose) return mode == Mode::kFull ? Phase::kRefine : Phase::kDone;
  return Phase::kDone;
}

// Everything an agent knows. Estimates of neighbours are per phase, newest
// sweep only: the schedule guarantees nobody is ever more than one sweep
// ahead of a neighbour it depends on.
struct Agent::State {
  RobotSubgraph problem;
  AgentOptions options;
  Transport* transport = nullptr;
  std::uint32_t incarnation = 1;

  std::map<RobotId, std::set<Key>> shared_with;  // my vertices each neighbour's separators touch
  std::map<RobotId, int> adjacency;              // my separator count per neighbour
  std::set<Key> neighbour_keys;

  std::map<Key, Eigen::Matrix3d> relaxed;  // stage 1, own
  std::map<Key, Eigen::Matrix3d> R_star;   // stage-1 rotations projected, own + neighbours
  std::map<Key, Vector6d> updates;         // stage 2, own
  std::map<Key, Pose3> poses;              // own estimate, the output

  struct NeighbourView {
    std::uint32_t incarnation = 0;
    std::map<Phase, std::uint32_t> sweep;  // newest sweep per phase in this round
    std::map<Key, Eigen::Matrix3d> rotations;
    std::map<Key, Vector6d> updates;
    std::map<Key, Pose3> poses;
  };
  std::map<RobotId, NeighbourView> views;

  struct PeerView {
    std::uint32_t incarnation = 0;
    double heard_at_s = 0.0;
    std::map<RobotId, int> adjacency;
    std::map<std::pair<Phase, std::uint32_t>, SweepReport> reports;  // this round
    bool in_round = false;  // has said anything in the current round
    bool warm = false;      // its latest status said so
    std::map<std::uint32_t, CoarseContribution> coarse;  // by refine sweep, this round
  };
  std::map<RobotId, PeerView> peers;

  std::uint32_t round = 1;
  Phase phase = Phase::kRotation;
  std::uint32_t sweep = 0;
  bool decided = true;  // whether `sweep` has been judged not final
  bool scheduled = false;
  Schedule schedule;
  std::set<RobotId> lost;
  double last_activity_s = -1e300;
  double now_s = 0.0;
  std::map<Phase, std::vector<std::pair<RobotId, Message>>> last_estimates;
  // The statuses of the two newest sweeps of each phase: a peer that lost
  // the older one may still be deciding it (nobody gets more than one sweep
  // past a sweep another robot has not decided), so a resend must cover both.
  std::map<Phase, std::map<std::uint32_t, PeerStatus>> recent_status;
  std::map<std::pair<Phase, std::uint32_t>, SweepReport> own_reports;  // this round
  // Own coarse contribution, for the refine sweep `coarse_sent` (0: none
  // this round); kept for resending until every peer has used it.
  std::uint32_t coarse_sent = 0;
  CoarseContribution own_coarse;
  bool started = false;
  double start_s = 0.0;
  bool announced = false;
  bool no_convergence = false;
  // Set when a refinement ends: the neighbour robots the refined estimate
  // was solved with (warm while the adjacency has no robot beyond them).
  std::optional<std::set<RobotId>> refined_with;
};


// The one check of a separator, for Agent::Create and AddSeparator alike: it joins exactly
// one vertex of `problem`'s robot to a vertex of another robot (a robot key, graph/key.h),
// its pose is finite with a unit quaternion, and its information is symmetric positive
// definite (graph/information.h). Returns the other robot, or INVALID_ARGUMENT naming the
// separator and the defect.
StatusOr<RobotId> CheckSeparator(const RobotSubgraph& problem, const PoseConstraint& separator);

}  // namespace cmap::consensus
