// RunTeam: a whole team of Agents in one process over an InProcessBus, on
// simulated time, until every live agent has finished its round. For tests
// and benchmarks; the peers run one Agent each over DDS instead.
//
// Each tick steps every live agent once, all at the same bus state: what an
// agent sends in a tick is delivered from the next tick on (InProcessBus::
// HoldSends), so the agents of a tick are independent and, given a pool,
// step side by side. The result does not depend on the pool or its size.
#pragma once

#include <map>
#include <set>
#include <vector>

#include "consensus/agent.h"
#include "consensus/in_process_bus.h"
#include "consensus/task_pool.h"

namespace cmap::consensus {

struct TeamOptions {
  AgentOptions agent;
  BusFaults faults;
  double tick_s = 1e-3;                 // simulated time per round of Step() calls
  double max_time_s = 1e5;              // simulated-time cap
  std::map<RobotId, double> kill_at_s;  // robots that die at a simulated time
  // Steps the agents of a tick on this pool (not owned; must outlive the
  // call). Null: one after the other on the calling thread. Same result.
  TaskPool* pool = nullptr;
};

struct TeamResult {
  bool converged = false;  // every surviving agent ended CONVERGED (or PEER_LOST after a kill)
  std::vector<AgentSummary> agents;  // by robot id
  std::vector<bool> alive;
  PoseGraph estimate;  // the merged graph at the agents' final estimates
  int sweeps_rotation = 0;
  int sweeps_pose = 0;
  int sweeps_refine = 0;
  int sweeps_coarse = 0;
  std::uint64_t bytes_total = 0;
  std::uint64_t bytes_max_robot = 0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
};

// The team's graph in one: every robot's vertices, fixed vertices and inner
// constraints, and each separator once, as the robot that owns its `from`
// vertex holds it (or the other robot, when that one is not in the team).
// Unlike MergeSubgraphs it keeps parallel separators, several constraints
// between one pair of vertices (cubicle has them). Fails like MergeSubgraphs
// on duplicate vertices.
StatusOr<PoseGraph> MergeTeam(const std::vector<RobotSubgraph>& team);

// The graph the survivors of a kill can still use, to compare their
// estimate with its centralised optimum: MergeTeam of the robots not in
// `dead`, without the separators to dead robots' vertices, except those to
// a vertex in `held`, which joins the graph as a fixed pose at that value.
// An Agent keeps a silent neighbour's last estimates of its separator
// vertices and goes on using them (agent.h), so `held` is what the
// survivors last received; a vertex they never received a pose of is not
// used, and its separators are dropped. With `held` empty the graph has no
// fixed pose of its own: compare chi2 only (gauge-free). With `held`, the
// held poses and the survivors' gauge anchor (the lowest live robot's
// lowest vertex, which the Agents fix) both pin the frame, so fix that
// anchor at the survivors' value before solving for the reference. Fails
// like MergeTeam, or on a constraint PoseGraph refuses.
StatusOr<PoseGraph> SurvivorsGraph(const std::vector<RobotSubgraph>& team,
                                   const std::set<RobotId>& dead,
                                   const std::map<Key, Pose3>& held = {});

// Fails for an inconsistent team (see Agent::Create) or when the simulated
// time cap is hit before the agents finish.
StatusOr<TeamResult> RunTeam(const std::vector<RobotSubgraph>& team, const TeamOptions& options);

}  // namespace cmap::consensus
