#include "consensus/agent.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "consensus/agent_state.h"

namespace cmap::consensus {
bool AgentOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(gamma > 0.0 && gamma < 2.0)) return fail("gamma must be in (0, 2)");
  if (!(refine_gamma > 0.0 && refine_gamma < 2.0)) return fail("refine_gamma must be in (0, 2)");
  if (!(rotation_change_tolerance > 0 && pose_change_tolerance > 0)) {
    return fail("change tolerances must be > 0");
  }
  if (!(refine_relative_decrease >= 0 && refine_step_m >= 0)) return fail("refine tolerances must be >= 0");
  if (max_sweeps_per_phase < 1 || full_mode_initialisation_sweeps < 1) return fail("sweep caps must be >= 1");
  if (coarse_interval < 0 || coarse_interval == 1) return fail("coarse_interval must be 0 (off) or >= 2");
  if (coarse_chunk_poses < 0) return fail("coarse_chunk_poses must be >= 0");
  if (refine_local_iterations < 1) return fail("refine_local_iterations must be >= 1");
  if (gnc_sweeps_per_level < 1) return fail("gnc_sweeps_per_level must be >= 1");
  if (!(resend_interval_s > 0 && silence_timeout_s > 0)) return fail("intervals must be > 0");
  return local_solver.IsValid(why);
}

const char* TerminationName(Termination t) {
  switch (t) {
    case Termination::kRunning: return "RUNNING";
    case Termination::kConverged: return "CONVERGED";
    case Termination::kNoConvergence: return "NO_CONVERGENCE";
    case Termination::kPeerLost: return "PEER_LOST";
    case Termination::kFailure: return "FAILURE";
  }
  return "UNKNOWN";
}

Status CheckSeparator(const RobotSubgraph& problem, const PoseConstraint& c) {
  const bool from_own = problem.inner.HasPose(c.from), to_own = problem.inner.HasPose(c.to);
  const std::string name = KeyToString(c.from) + "->" + KeyToString(c.to);
  if (from_own == to_own) {
    return InvalidArgument(fmt::format("separator {} must join one vertex of robot {} to another "
                                       "robot's vertex", name, problem.robot));
  }
  const Key far = from_own ? c.to : c.from;
  const auto far_robot = KeyRobot(far);
  if (!far_robot || *far_robot == problem.robot) {
    return InvalidArgument(fmt::format("separator {} names unknown robot (vertex {})", name, KeyToString(far)));
  }
  if (Status st = ValidatePose(c.T_from_to); !st.ok()) {
    return InvalidArgument(fmt::format("separator {}: {}", name, st.message()));
  }
  PoseGraph check;  // the graph's information check, without touching the problem
  CMAP_RETURN_IF_ERROR(check.AddPose(c.from, Pose3()));
  CMAP_RETURN_IF_ERROR(check.AddPose(c.to, Pose3()));
  if (Status st = check.AddConstraint(c); !st.ok()) {
    return InvalidArgument(fmt::format("separator {}: {}", name, st.message()));
  }
  return Status::Ok();
}

void Agent::State::IndexSeparators() {
  shared_with.clear();
  adjacency.clear();
  neighbour_keys.clear();
  for (const auto& c : problem.separators) {
    const bool from_own = problem.inner.HasPose(c.from);
    const Key far = from_own ? c.to : c.from;
    const RobotId far_robot = *KeyRobot(far);
    shared_with[far_robot].insert(from_own ? c.from : c.to);
    adjacency[far_robot] += 1;
    neighbour_keys.insert(far);
  }
}

StatusOr<std::unique_ptr<Agent>> Agent::Create(RobotSubgraph problem, AgentOptions options,
                                               Transport* transport, std::uint32_t incarnation) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument("agent options: " + why);
  if (transport == nullptr) return InvalidArgument("agent needs a transport");
  for (const auto& c : problem.separators) CMAP_RETURN_IF_ERROR(CheckSeparator(problem, c));
  auto state = std::make_unique<State>();
  state->problem = std::move(problem);
  state->IndexSeparators();
  state->options = std::move(options);
  state->options.local_solver.max_iterations = state->options.refine_local_iterations;
  state->transport = transport;
  state->incarnation = incarnation;
  for (const auto& [key, pose] : state->problem.inner.poses()) {
    state->poses[key] = pose;
    state->relaxed[key] = pose.R();
  }
  return std::unique_ptr<Agent>(new Agent(std::move(state)));
}

Agent::Agent(std::unique_ptr<State> state) : state_(std::move(state)) {}
Agent::~Agent() = default;
RobotId Agent::robot() const { return state_->problem.robot; }
const std::map<Key, Pose3>& Agent::estimate() const { return state_->poses; }
const RobotSubgraph& Agent::problem() const { return state_->problem; }

}  // namespace cmap::consensus
